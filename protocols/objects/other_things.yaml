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
]
