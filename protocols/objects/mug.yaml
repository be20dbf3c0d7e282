# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
# The first part is the one the human usually holds, the second the one the robot takes.
id: mug
name: Mug
synonyms: [mug, cup, coffee mug, coffee cup, tea cup, teacup, mug of coffee, tea mug, travel mug, beaker, keepcup, keep cup, camping mug, mug of tea, soup mug, thermal mug, espresso cup, cappuccino cup, drinking cup]
parts:
  - name: handle
    description: the loop or ear on the side of the mug
  - name: body
    description: the ceramic cylindrical wall and bottom that hold the drink, with its rim
uses:
  - verb: drink
    phrases: [drink coffee, drink tea, have some coffee, drink from the mug, have a hot drink, drink hot chocolate, have a cuppa, have my morning coffee, drink some chai, have a brew, drink a cup of coffee, drink a latte]
    situations: [i can't function without my caffeine, i'm nodding off and need a caffeine hit, i need a pick me up this morning, my throat is sore and i want honey and lemon, i fancy a hot toddy before bed, i'd love a warm milk to help me sleep, it's time for elevenses]
    human_part: handle
  - verb: pour
    phrases: [pour milk, pour coffee into it, fill the cup, pour a coffee, pour a cup of tea]
    human_part: handle
  - verb: warm
    phrases: [warm my hands, hold it with both hands, wrap my hands around it, cup it in my hands, my fingers are freezing, my hands are like ice, warm my fingers up]
    situations: [it's freezing in here and my hands ache, i've just come in from the snow, my fingertips have gone numb and white, the heating's off and my knuckles are stiff, i've got chilblains on my fingers]
    human_part: body
  - verb: brew
    phrases: [make a cup of tea, make some coffee, make a cuppa, make a brew, make instant coffee, make a hot chocolate]
    situations: [pop the kettle on, stick the kettle on, i've got a teabag and nowhere to steep it, i need somewhere to stir these coffee granules, i've got a sachet of hot cocoa, something to go under the coffee machine]
    human_part: handle
  - verb: sip
    phrases: [sip my tea, sip some coffee]
    situations: [it's scalding hot so i'll go slowly, let me blow on it and take little sips]
    human_part: handle
  - verb: dunk
    phrases: [dunk my biscuit, dunk a cookie in my tea]
    situations: [these digestives are rock hard, my rusk is too hard to bite, the ginger nuts need softening first, i like my hobnobs soggy]
    human_part: handle
vessel: true
looks: [ceramic, china, porcelain, pottery, round, cylindrical, hollow]
mesh:
  recipe:
    - {part: body, shape: tube, radius: 0.041, inner_radius: 0.0365, length: 0.095, at: [0, 0, 0]}
    - {part: body, shape: cylinder, radius: 0.041, length: 0.006, at: [0, 0, -0.0445]}
    - {part: handle, shape: torus, major_radius: 0.022, minor_radius: 0.006, axis: y, at: [0.066, 0, 0]}
