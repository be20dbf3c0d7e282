# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: bottle
name: Water bottle
synonyms: [bottle, water bottle, drink bottle, plastic bottle, flask, sports bottle, drinks bottle, bottle of water, canteen, thermos, nalgene, hydro flask, camelbak, contigo, reusable bottle, squeeze bottle, water flask, vacuum flask, thermos flask, insulated bottle, gym bottle, cycling bottle, bidon, sipper, sipper bottle, klean kanteen, hydration bottle, drinking bottle, drinks flask]
parts:
  - name: body
    description: the wide part holding the liquid, with its label
  - name: neck
    description: the narrow top with the screw-on cap or lid, spout, mouthpiece or flip top
uses:
  - verb: drink
    phrases: [drink from the bottle, take a swig from the bottle, have a sip from the bottle, drink straight from the bottle, have a swig]
    situations: [have a glug, take a gulp between sets, squirt some into my mouth mid ride]
    human_part: body
  - verb: pour
    phrases: [pour a glass, fill my glass]
    situations: [my glass is empty, top up everyone's glasses, the glasses on the table need filling]
    human_part: body
  - verb: open
    phrases: [open the bottle, take the cap off, carry the bottle by the neck, unscrew the cap, twist the cap off, unscrew the lid, open the spout, open the flip top]
    situations: [the top is screwed on too tight, the cap won't budge, flip up the mouthpiece, pop the sports cap open, the seal on the top hasn't been broken, crack the top open, pull up the nozzle]
    human_part: neck
  - verb: carry
    phrases: [refill the bottle, take water on a hike, keep water with me, stay hydrated, fill up the bottle, go for a run, take it to the gym, fill it up to take with me, take it on a bushwalk, take water to work, pack some water in my bag, take it on the bike ride, refill it at the tap, take some water to school, seal it and put it in my bag, chuck it in my backpack]
    situations: [i'm heading out on a long hike tomorrow, it's a scorcher and i'm walking the dog, packing for a day at the beach, the kids need water for the school trip, i've got football practice after work, the marathon starts in an hour, i'm going camping in the outback, a long road trip with no services for miles, top it up at the drinking fountain, i'm off to my spin class, i'll be sweating on the treadmill, water for the trail, i forgot my water for the gym, nothing to keep water in for the walk, water to take on the hike]
    human_part: body
vessel: true
looks: [plastic, metal, steel, aluminium, glass, clear, transparent, reusable, round, cylindrical, tall]
mesh:
  recipe:
    - {part: body, shape: cylinder, radius: 0.033, length: 0.16, at: [0, 0, -0.03]}
    - {part: body, shape: cone, radius: 0.033, length: 0.04, at: [0, 0, 0.05]}
    - {part: neck, shape: cylinder, radius: 0.013, length: 0.05, at: [0, 0, 0.085]}
    - {part: neck, shape: cylinder, radius: 0.015, length: 0.02, at: [0, 0, 0.115]}
