# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: knife
name: Kitchen knife
synonyms: [knife, kitchen knife, chef's knife, bread knife, cutting knife, cook's knife, paring knife, carving knife, vegetable knife, chopping knife, santoku, cleaver, steak knife, butter knife, utility kitchen knife, chef knife, chefs knife, serrated knife, boning knife, fillet knife, filleting knife, slicing knife, tomato knife, nakiri, carver, sabatier, wusthof, global knife, table knife, victorinox]
parts:
  - name: handle
    description: the grip behind the blade, with its rivets
  - name: blade
    description: the sharp steel blade, plain or serrated, with its edge, point and spine
uses:
  - verb: cut
    phrases: [cut bread, cut vegetables, cut the tomato, cut some cheese, cut the cake, cut the fruit, cut a steak, fillet the fish, make a sandwich, make a salad, cut the meat, cut up the chicken, cut a lemon, cut the sandwich in half, cut a slice of cake, halve the avocado, cut up the mango, prep the vegetables]
    situations: [the watermelon is still in one piece, the butternut squash is whole and rock hard, the bagel needs splitting open, the chicken breasts are too thick and need butterflying, the birthday cake needs dividing up for the guests, the kids can't manage the steak in one piece, the toddler's dinner needs cutting up small, the toddler's toast needs cutting into soldiers, the fruit is too big for the little one to bite into]
    human_part: handle
  - verb: spread
    phrases: [spread butter, spread jam, butter my toast, spread the peanut butter, put butter on the bread, spread the mayo, butter the bread]
    situations: [the toast is dry and plain, the crackers need some cream cheese on them, the scones are waiting for their clotted cream, get some nutella on this crumpet]
    human_part: handle
  - verb: peel
    phrases: [peel a potato, peel the fruit, trim the fat, peel an apple, peel the ginger, core the apple]
    situations: [the potatoes still have their skins on, the pineapple still has its spiky skin, there's a bruised bit on this apple, the chilli needs its seeds taking out, the mango skin won't come off]
    human_part: handle
  - verb: chop
    phrases: [chop onions, chop the carrots, chop the herbs, chop up the garlic, chop the veg, julienne the carrots]
    situations: [the garlic cloves are still whole, the carrots are too chunky for the stew, the parsley needs to go in finely, give the onion a rough chop]
    human_part: handle
  - verb: dice
    phrases: [dice the onion, dice the potatoes, dice the chicken, cube the cheese]
    human_part: handle
  - verb: mince
    phrases: [mince the garlic, finely chop the shallots]
    human_part: handle
  - verb: slice
    phrases: [slice an apple, slice the bread, slice the tomatoes, slice the cheese, slice the cucumber, slice a lime]
    situations: [the loaf hasn't been started yet, the cucumber for the salad is still whole, the salami needs thin rounds, i want thin rounds of tomato for the burger]
    human_part: handle
  - verb: carve
    phrases: [carve the meat, carve the roast, carve the chicken, carve the turkey, carve the pumpkin]
    situations: [the sunday joint is ready to serve, the roast chicken has finished resting, the ham needs cutting for the guests, the jack o lantern still needs a face]
    human_part: handle
looks: [metal, steel, stainless, sharp, pointy, pointed, serrated, flat, thin]
mesh:
  recipe:
    - {part: handle, shape: box, size: [0.10, 0.022, 0.016], at: [-0.05, 0, 0]}
    - {part: blade, shape: box, size: [0.13, 0.026, 0.002], at: [0.065, 0.002, 0]}
