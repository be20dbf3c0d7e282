# Names of everyday things that are NOT catalogue objects (handover.objects.v1 other things).
# A request that only names one of them ("a pencil", "the glass please") asks for
# something that is not on the table: the robot must ask, not hand the nearest catalogue
# object (a marker for a pencil). Catalogue names and synonyms always take precedence,
# so adding an object to the catalogue needs no change here. Singular forms; plurals in
# -s/-es are matched too.
other_things: [
  spoon, teaspoon, fork, ladle, whisk, tongs, peeler, grater, bowl, plate, dish, glass, wine glass,
  jar, jug, kettle, teapot, pot, tray, napkin, towel, tea towel, sponge, soap, straw, lid,
  tape, sellotape, glue, stapler, staple, ruler, pencil, crayon, eraser, rubber, notebook, paper,
  book, envelope, phone, tablet, laptop, keyboard, mouse, charger, cable, battery, plug,
  nail, screw, bolt, nut, washer, saw, chisel, level, tape measure, allen key, hex key, file,
  sandpaper, clamp, box cutter, utility knife, glasses, razor, toothpaste, floss, mirror,
  hairdryer, hair dryer, candle, lighter, match, key, wallet, ball, umbrella, hat, bag, box,
]
