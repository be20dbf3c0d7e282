# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: spatula
name: Spatula
synonyms: [spatula, kitchen spatula, turner, flipper, fish slice, pancake turner, egg flipper, fish turner, egg slice, slotted turner, egg lifter, burger flipper, slotted spatula, egg turner, pancake flipper, fish spatula, cooking spatula, bbq spatula, barbecue spatula, hamburger turner, burger turner, griddle spatula, frying spatula, egg flip]
parts:
  - name: handle
    description: the long grip
  - name: blade
    description: the flat, often slotted turner at the end, with its slots and edge
uses:
  - verb: flip
    phrases: [flip pancakes, flip the burger, flip the omelette, flip the egg, flip the fish, slide it under the eggs, get under the pancake, get under the fried egg, loosen the stuck pancake, flip the patties, flip the tortilla, flip the toastie]
    situations: [the pancake is golden underneath, the pancake batter is bubbling on top, the burgers are done on one side, the underside of the omelette has set, i like my eggs over easy, the hash brown is crispy on the bottom]
    human_part: handle
  - verb: lift
    phrases: [lift the pancake, lift the fried egg out, lift the fish out of the pan, lift the fried bread out, lift out the burger]
    situations: [the fried egg is ready to come out, the fish keeps falling apart when i move it, the biscuits are stuck to the baking sheet, the burger needs moving onto the bun, get the quesadilla out in one piece]
    human_part: handle
  - verb: stir
    phrases: [stir the vegetables, move the food around, stir the mince, break up the mince]
    situations: [the onions are catching on the bottom, the minced beef is still one big lump, keep the veg moving so they don't burn]
    human_part: handle
  - verb: scrape
    phrases: [scrape the pan, lift the cookies off the tray, serve the lasagna, scrape off the burnt bits, scrape the griddle, dish out the lasagna]
    situations: [the egg is stuck to the bottom, there's burnt cheese welded to the tray, serve up the cottage pie, the barbecue grill plate is covered in gunk]
    human_part: handle
  - verb: turn
    phrases: [turn the eggs, turn the pancake over, turn the sausages, turn the bacon, it's burning on one side, turn it before it burns, it needs turning over]
    situations: [the bacon is crispy on one side, the sausages are pale underneath, the fish fillet is ready to go over, the toastie needs doing on the other side, the halloumi is golden underneath]
    human_part: handle
looks: [plastic, silicone, metal, steel, wooden, flat, slotted, thin, wide]
mesh:
  recipe:
    - {part: handle, shape: cylinder, radius: 0.011, length: 0.17, axis: x, at: [-0.085, 0, 0]}
    - {part: blade, shape: box, size: [0.05, 0.015, 0.004], at: [0.02, 0, 0]}
    - {part: blade, shape: box, size: [0.10, 0.075, 0.003], at: [0.095, 0, 0]}
