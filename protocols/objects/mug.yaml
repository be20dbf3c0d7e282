# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
# The first part is the one the human usually holds, the second the one the robot takes.
id: mug
name: Mug
synonyms: [mug, cup, coffee mug, coffee cup, tea cup, teacup, mug of coffee, tea mug, travel mug, beaker, keepcup, keep cup, camping mug, mug of tea, soup mug, thermal mug, espresso cup, cappuccino cup]
parts:
  - name: handle
    description: the loop or ear on the side of the mug
  - name: body
    description: the ceramic cylindrical wall and bottom that hold the drink, with its rim
uses:
  - verb: drink
    phrases: [drink coffee, drink tea, have some coffee, drink from the mug, have a hot drink, drink hot chocolate, have a cuppa, have my morning coffee, drink some chai, have a brew, drink a cup of coffee, drink a latte]
    human_part: handle
  - verb: pour
    phrases: [pour milk, pour coffee into it, fill the cup, pour a coffee, pour a cup of tea]
    human_part: handle
  - verb: warm
    phrases: [warm my hands, hold it with both hands, wrap my hands around it, cup it in my hands, my fingers are freezing, my hands are like ice, warm my fingers up]
    human_part: body
  - verb: brew
    phrases: [make a cup of tea, make some coffee, make a cuppa, make a brew, make instant coffee, make a hot chocolate]
    human_part: handle
  - verb: sip
    phrases: [sip my tea, sip some coffee]
    human_part: handle
  - verb: dunk
    phrases: [dunk my biscuit, dunk a cookie in my tea]
    human_part: handle
vessel: true
looks: [ceramic, china, porcelain, pottery, round, cylindrical, hollow]
mesh:
  recipe:
    - {part: body, shape: tube, radius: 0.041, inner_radius: 0.0365, length: 0.095, at: [0, 0, 0]}
    - {part: body, shape: cylinder, radius: 0.041, length: 0.006, at: [0, 0, -0.0445]}
    - {part: handle, shape: torus, major_radius: 0.022, minor_radius: 0.006, axis: y, at: [0.066, 0, 0]}
