# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: knife
name: Kitchen knife
synonyms: [knife, kitchen knife, chef's knife, bread knife, cutting knife, cook's knife, paring knife, carving knife, vegetable knife, chopping knife, santoku, cleaver, steak knife, butter knife, utility kitchen knife]
parts:
  - name: handle
    description: the grip behind the blade
  - name: blade
    description: the sharp steel blade, plain or serrated
uses:
  - verb: cut
    phrases: [cut bread, cut vegetables, cut the tomato, cut some cheese, cut the cake, cut the fruit, cut a steak, fillet the fish, make a sandwich, make a salad]
    human_part: handle
  - verb: spread
    phrases: [spread butter, spread jam, butter my toast]
    human_part: handle
  - verb: peel
    phrases: [peel a potato, peel the fruit, trim the fat]
    human_part: handle
  - verb: chop
    phrases: [chop onions, chop the carrots, dice the onion]
    human_part: handle
  - verb: slice
    phrases: [slice an apple, slice the bread]
    human_part: handle
  - verb: carve
    phrases: [carve the meat, carve the roast]
    human_part: handle
mesh:
  recipe:
    - {part: handle, shape: box, size: [0.10, 0.022, 0.016], at: [-0.05, 0, 0]}
    - {part: blade, shape: box, size: [0.13, 0.026, 0.002], at: [0.065, 0.002, 0]}
