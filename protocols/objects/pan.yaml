# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: pan
name: Frying pan
synonyms: [pan, frying pan, kitchen pan, skillet, frypan, saucepan, fry pan, frying-pan, cooking pan, non-stick pan, griddle pan, crepe pan, omelette pan, cast iron pan, tefal, saute pan, nonstick pan, non-stick frying pan, egg pan, pancake pan, cast iron skillet, scanpan, fry pot, frying pot, frypot, pan for frying, flat pan]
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
    situations: [the pasta needs coating in the sauce, give the mushrooms a shake over the heat, the spinach needs wilting down, wilt the greens with some garlic]
    human_part: handle
  - verb: serve
    phrases: [put the food on the plate, pour the sauce out, tip it onto the plate]
    situations: [the sauce is ready to go on the pasta, tip the curry out into the bowls]
    human_part: handle
  - verb: heat
    phrases: [heat some oil, heat up some food, put it on the hob, cook on the stove, melt the butter, simmer the sauce, reheat the leftovers, put it on the gas, warm the tortillas]
    situations: [the leftover curry is stone cold, the soup needs warming through on the hob, the butter needs melting for the cake, the chocolate needs melting for the topping, the tortillas are cold and stiff, the gravy needs thickening on the hob, hard boil a couple of eggs, the custard needs heating up]
    human_part: handle
  - verb: toast
    phrases: [toast some nuts, toast the spices, dry roast the peanuts, temper the spices]
    situations: [the pine nuts need a bit of colour, the cumin seeds need to release their aroma, the sesame seeds for the salad are raw, the flaked almonds need browning]
    human_part: handle
  - verb: sear
    phrases: [sear the steak, brown the meat, brown the mince, brown the chicken, seal the meat]
    situations: [the steak needs a nice crust, the duck breast skin needs crisping up, the scallops need a golden crust, the beef for the stew needs browning first, get a good char on the peppers]
    human_part: handle
vessel: true
looks: [metal, steel, aluminium, iron, nonstick, round, flat, heavy, shallow, wide]
mesh:
  recipe:
    - {part: body, shape: tube, radius: 0.11, inner_radius: 0.106, length: 0.045, at: [0, 0, 0.0225]}
    - {part: body, shape: cylinder, radius: 0.11, length: 0.005, at: [0, 0, 0.0025]}
    - {part: handle, shape: box, size: [0.17, 0.03, 0.014], at: [0.19, 0, 0.035]}
