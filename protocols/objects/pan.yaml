# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: pan
name: Frying pan
synonyms: [pan, frying pan, kitchen pan, skillet, frypan, saucepan, fry pan, frying-pan, cooking pan, non-stick pan, griddle pan, crepe pan, omelette pan, cast iron pan, tefal, saute pan, nonstick pan, non-stick frying pan, egg pan, pancake pan, cast iron skillet, scanpan]
parts:
  - name: handle
    description: the long handle
  - name: body
    description: the round pan with its rim, sides and bottom
uses:
  - verb: cook
    phrases: [cook eggs in it, cook something in it]
    human_part: handle
  - verb: toss
    phrases: [toss the vegetables, toss the pancake in the pan, saute the onions, toss the pasta in the sauce, saute the mushrooms]
    human_part: handle
  - verb: serve
    phrases: [put the food on the plate, pour the sauce out, tip it onto the plate]
    human_part: handle
  - verb: heat
    phrases: [heat some oil, heat up some food, put it on the hob, cook on the stove, melt the butter, simmer the sauce, reheat the leftovers, put it on the gas, warm the tortillas]
    human_part: handle
  - verb: toast
    phrases: [toast some nuts, toast the spices, dry roast the peanuts, temper the spices]
    human_part: handle
  - verb: sear
    phrases: [sear the steak, brown the meat, brown the mince, brown the chicken, seal the meat]
    human_part: handle
vessel: true
looks: [metal, steel, aluminium, iron, nonstick, round, flat, heavy, shallow, wide]
mesh:
  recipe:
    - {part: body, shape: tube, radius: 0.11, inner_radius: 0.106, length: 0.045, at: [0, 0, 0.0225]}
    - {part: body, shape: cylinder, radius: 0.11, length: 0.005, at: [0, 0, 0.0025]}
    - {part: handle, shape: box, size: [0.17, 0.03, 0.014], at: [0.19, 0, 0.035]}
