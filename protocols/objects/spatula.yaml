# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: spatula
name: Spatula
synonyms: [spatula, kitchen spatula, turner, flipper, fish slice, pancake turner, egg flipper, fish turner, egg slice, slotted turner, egg lifter, burger flipper, slotted spatula, egg turner, pancake flipper, fish spatula, cooking spatula, bbq spatula, barbecue spatula, hamburger turner, burger turner, griddle spatula]
parts:
  - name: handle
    description: the long grip
  - name: blade
    description: the flat, often slotted turner at the end, with its slots and edge
uses:
  - verb: flip
    phrases: [flip pancakes, flip the burger, flip the omelette, flip the egg, flip the fish, slide it under the eggs, get under the pancake, get under the fried egg, loosen the stuck pancake, flip the patties, flip the tortilla, flip the toastie]
    human_part: handle
  - verb: lift
    phrases: [lift the pancake, lift the fried egg out, lift the fish out of the pan, lift the fried bread out, lift out the burger]
    human_part: handle
  - verb: stir
    phrases: [stir the vegetables, move the food around, stir the mince, break up the mince]
    human_part: handle
  - verb: scrape
    phrases: [scrape the pan, lift the cookies off the tray, serve the lasagna, scrape off the burnt bits, scrape the griddle, dish out the lasagna]
    human_part: handle
  - verb: turn
    phrases: [turn the eggs, turn the pancake over, turn the sausages, turn the bacon, it's burning on one side, turn it before it burns, it needs turning over]
    human_part: handle
looks: [plastic, silicone, metal, steel, wooden, flat, slotted, thin, wide]
mesh:
  recipe:
    - {part: handle, shape: cylinder, radius: 0.011, length: 0.17, axis: x, at: [-0.085, 0, 0]}
    - {part: blade, shape: box, size: [0.05, 0.015, 0.004], at: [0.02, 0, 0]}
    - {part: blade, shape: box, size: [0.10, 0.075, 0.003], at: [0.095, 0, 0]}
