# Names of everyday things that are NOT catalogue objects (handover.objects.v1 other things).
# A request that only names one of them ("a pencil", "the glass please", "do you have a
# spoon") asks for something that is not on the table: the robot must ask, not hand the
# nearest catalogue object (a marker for a pencil). Catalogue names and synonyms always
# take precedence, so adding an object to the catalogue needs no change here. Singular
# forms; plurals in -s/-es are matched too. Drinks are left out on purpose: "some
# coffee" asks for the mug it is in.
other_things: [
  # kitchen and table
  spoon, teaspoon, tablespoon, fork, ladle, whisk, tongs, peeler, grater, bowl, plate, dish, saucer,
  glass, wine glass, tumbler, jar, jug, pitcher, kettle, teapot, pot, lid, tray, napkin, tea towel,
  oven glove, apron, cutting board, chopping board, rolling pin, colander, sieve, blender, toaster,
  can opener, tin opener, bottle opener, corkscrew, straw, salt, pepper, sugar, ketchup, sauce, oil,
  bread, apple, banana, orange, fruit, sandwich, snack, cookie, biscuit, cereal, egg,
  # office and school
  pencil, crayon, eraser, rubber, ruler, stapler, staple, paperclip, paper clip, clip, folder,
  envelope, notebook, notepad, sticky note, post-it, calculator, book, magazine, newspaper, paper,
  tape, sellotape, scotch tape, duct tape, glue, glue stick,
  # workshop
  nail, screw, bolt, nut, washer, saw, hacksaw, chisel, level, spirit level, tape measure,
  measuring tape, allen key, hex key, socket, ratchet, file, sandpaper, clamp, vice, box cutter,
  utility knife, tweezers, magnifying glass, glue gun, soldering iron, multimeter, zip tie,
  cable tie, rope, string, wire, cable, battery, plug, charger, extension cord, paint, roller,
  # bathroom and personal
  comb, razor, shaver, toothpaste, floss, mouthwash, soap, shampoo, lotion, deodorant, perfume,
  lipstick, makeup, mirror, hairdryer, hair dryer, straightener, hair tie, towel, tissue, sponge,
  glasses, sunglasses, watch, ring, wallet, purse, card, coin, money, ticket, key, phone,
  tablet, laptop, keyboard, mouse, headphones, earbuds, speaker, camera,
  # names that contain a catalogue word but are something else
  tv remote, remote control, television remote, drill bit, bottle opener, measuring cup, paint brush, paintbrush,
  nail brush, toilet brush, pizza cutter, stanley knife, pocket knife, penknife, swiss army knife, wooden spoon,
  # around the house
  candle, lighter, match, umbrella, hat, scarf, glove, jacket, shoe, sock, bag, backpack, box,
  basket, blanket, pillow, cushion, toy, ball, dice, puzzle, plant, flower, vase, broom, mop,
  bucket, cloth, rag,
  # cookware, appliances and kitchen supplies
  wok, kadai, karahi, tawa, baking tray, baking sheet, sheet pan, baking pan, cake pan, cake tin,
  roasting pan, roasting tin, muffin tin, casserole dish, dutch oven, stockpot, stock pot,
  pressure cooker, slow cooker, rice cooker, air fryer, microwave, oven, stove, fridge, freezer,
  slotted spoon, serving spoon, potato masher, masher, pastry brush, basting brush, pizza wheel,
  garlic press, knife sharpener, knife block, cake server, chopstick, skewer, egg cup, paper cup,
  sippy cup, coffee machine, coffee maker, coffee pot, cafetiere, french press, tea bag, teabag,
  coaster, placemat, tablecloth, lunchbox, lunch box, tupperware, container, cling film,
  plastic wrap, tin foil, foil, kitchen roll, paper towel, dishcloth, dish cloth, scourer,
  dish brush, washing up brush, washing up liquid, dish soap, bin, bin bag, trash can,
  hot water bottle, baby bottle, spray bottle, wine bottle, beer bottle, bottle brush, hip flask,
  ice pack, meat mallet, meat tenderiser, pan lid,
  # pens, stationery and office
  biro, ballpoint, ballpoint pen, ball pen, fountain pen, gel pen, ink pen, pen drive, usb stick,
  flash drive, pencil sharpener, sharpener, whiteboard eraser, board duster, duster, whiteboard,
  hole punch, sticky tape, masking tape, packing tape, tape dispenser, drawing pin, thumbtack,
  push pin, rubber band, elastic band, binder clip, bulldog clip, staple remover, letter opener,
  label maker, printer,
  # tools, hardware, lights and garden
  screwdriver bit, driver bit, drill press, nail gun, staple gun, sledgehammer, sledge hammer,
  crowbar, pry bar, putty knife, palette knife, craft knife, scraper, paint scraper, wire stripper,
  crimper, tin snips, bolt cutter, allen wrench, lug wrench, wheel brace, tyre iron, tire iron,
  pipe cutter, stud finder, jigsaw, circular saw, angle grinder, sander, heat gun, caulking gun,
  ladder, stepladder, toolbox, tool box, tool belt, wood glue, superglue, wall plug, multitool,
  multi-tool, leatherman, head torch, headlamp, head lamp, lantern, blowtorch, blow torch,
  light bulb, bulb, desk lamp, table lamp, floor lamp, bedside lamp, lampshade, night light,
  fairy light, light switch, tea light, glow stick, extension lead, power strip, power bank,
  adapter, fuse, safety glasses, goggles, ear defenders, dust mask, hedge shears, garden shears,
  pruning shears, secateurs, hedge trimmer, pen knife,
  # hair, grooming, health and personal care
  hair clip, hair band, headband, scrunchie, bobby pin, hair pin, hair gel, hairspray, hair spray,
  curling iron, curling tongs, hair straightener, flat iron, hair clipper, beard trimmer,
  nail clipper, nail file, nail polish, cotton bud, cotton swab, cotton wool, toothpick,
  dental floss, floss pick, interdental brush, tongue scraper, water flosser, toothbrush holder,
  makeup brush, shaving brush, shaving cream, scrubbing brush, scrub brush, wire brush, shoe brush,
  clothes brush, dog brush, lint roller, plaster, band-aid, bandage, pill, medicine, inhaler,
  thermometer, hearing aid, walking stick, spectacles, reading glasses, contact lens, lip balm,
  sunscreen, hand cream, flannel, face cloth, loofah, shower gel, needle, sewing kit,
  # games, electronics and lamps
  games console, game console, console, nintendo switch, headset, gaming headset, charging cable,
  usb cable, vr headset, mouse pad, reading light, ring light,
]
