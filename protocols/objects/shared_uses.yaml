# Uses that several catalogue objects customarily serve (handover.objects.v1 shared uses).
# Each is written once, with every object that serves it and the part the human then
# holds (null: the object's default). Loading appends it to each of those objects' uses,
# so a request that matches it fits them all equally and the robot asks which one is
# meant. A use only one object serves belongs in that object's own file; a phrase may
# not be both. Makeshift uses (pliers for a bolt) are not shared uses (docs/intent.md,
# "How requests are labelled").
shared_uses:
  - verb: drink
    phrases: [drink, have a drink, something to drink, drink some water, quench my thirst, i am thirsty, something to drink from, i am parched, my mouth is dry, have some water, get a drink of water, swallow my tablets, wash my pills down, wash down my medicine]
    objects: {mug: handle, bottle: body}
  - verb: pour
    phrases: [pour water, pour a drink, pour something, fill it with water, water the plants, pour some juice]
    objects: {mug: handle, bottle: body}
  - verb: cook
    phrases: [cook, cook a meal, cook dinner, cook breakfast, make breakfast, make lunch, make pancakes, make an omelette, scramble some eggs, make a stir fry, make a fry-up, serve the food, make a grilled cheese, make french toast, make fried rice, make hash browns, make some dinner]
    objects: {pan: handle, spatula: handle}
  - verb: drive
    phrases: [drive a screw, put in a screw, screw this in, screw it in, tighten the screw, fasten the screw, fix the hinge, repair the cabinet door, tighten the door handle, put some screws in, screw the bracket on, screw these boards together]
    objects: {screwdriver: handle, drill: handle}
  - verb: loosen
    phrases: [loosen the screw, unscrew this, take the screw out, remove the screws, undo the screws, take apart the radio, get this screw out, back out the screw, unscrew the hinge]
    objects: {screwdriver: handle, drill: handle}
  - verb: build
    phrases: [put up a shelf, build a bookshelf, assemble the furniture, put the furniture together]
    objects: {drill: handle, screwdriver: handle, hammer: handle}
  - verb: cut
    phrases: [cut the string, cut the rope, cut the tape, cut some cardboard, cut the twine, cut the plastic packaging, cut the bubble wrap]
    objects: {knife: handle, scissors: handles}
  - verb: open
    phrases: [open the package, open this parcel, cut open the box, open this bag, open this packet, open the blister pack, unbox this]
    objects: {knife: handle, scissors: handles}
  - verb: cut
    phrases: [cut the cable tie, snip the cable tie, cut the zip tie, snip off the zip tie, cut off the tie wrap]
    objects: {knife: handle, scissors: handles, pliers: handles}
  - verb: cut
    phrases: [sharp, sharp blade, something sharp]
    objects: {knife: handle, scissors: handles}
  - verb: kitchen
    phrases: [something from the kitchen, a kitchen utensil, the kitchen thing]
    objects: {knife: handle, spatula: handle, pan: handle}
  - verb: freshen
    phrases: [freshen up, get ready in the morning, tidy myself up, get ready for work, make myself presentable]
    objects: {toothbrush: handle, hairbrush: handle}
  - verb: repair
    phrases: [fix the bike, repair my bike, fix my bicycle, repair the lawnmower]
    objects: {wrench: handle, screwdriver: handle}
  - verb: fry
    phrases: [fry an egg, fry some bacon, fry sausages, fry some fish, shallow fry, fry the onions, fry some mushrooms, fry the potatoes]
    objects: {pan: handle, spatula: handle}
  - verb: dismantle
    phrases: [take this apart, take something apart, dismantle this, take it to pieces, strip this down]
    objects: {screwdriver: handle, pliers: handles, wrench: handle, drill: handle}
  - verb: battery
    phrases: [replace the batteries, change the batteries, put new batteries in]
    objects: {controller: body, flashlight: barrel}
