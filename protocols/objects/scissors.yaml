# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: scissors
name: Scissors
synonyms: [scissors, pair of scissors, shears, paper scissors, kitchen scissors, pair of shears, scissor, safety scissors, craft scissors, sewing scissors, fabric scissors, dressmaking scissors, hairdressing scissors, hair scissors, barber scissors, kitchen shears, fiskars, school scissors, snippers, cutting scissors]
parts:
  - name: handles
    description: the two finger loops (finger holes, thumb hole)
  - name: blades
    description: the two sharp crossed blades, their points and the pivot
uses:
  - verb: cut
    phrases: [cut paper, cut a ribbon, cut this out, cut out a coupon, cut some fabric, give a haircut, cut my hair, cut the flowers, cut the wrapping paper, cut out shapes, cut the thread, cut pictures out of a magazine, make my fringe shorter, cut out the pattern, cut a piece of paper, cut the photo to size, give the kids a haircut, cut the paper in half]
    situations: [this photo is too big for the frame, clip the recipe out of the newspaper, my fringe is in my eyes, my hair is getting too long at the back, the flower stems are too long for the vase, the sewing pattern is still on the big sheet, the curtain fabric is too long for the window, the ends of my hair are all split, there's chewing gum stuck in her hair, gum stuck in my hair, the tag on the new school jumper is scratchy, the kids' craft sheet needs cutting out]
    human_part: handles
  - verb: trim
    phrases: [trim, trim the thread, trim the edges, snip the tag off, cut the label off my shirt, trim my beard, trim my moustache]
    situations: [there's a loose thread hanging off my sleeve, the price tag is still on the new jumper, the tag in my collar is scratching my neck, my beard is looking scraggly, my eyebrows are getting a bit wild, give me a quick snip round the ears]
    human_part: handles
  - verb: wrap
    phrases: [wrap a present, wrap the birthday gift]
    situations: [this sheet is far too big for the gift, the ribbon on the present needs curling, the christmas presents aren't done up yet]
    human_part: handles
  - verb: craft
    phrases: [make a collage, make paper snowflakes]
    situations: [the kids want to make paper chains, the scrapbook pages still need pictures, cut out stars for the classroom display, the kids' worksheet has shapes to cut out, make a paper crown for the party, the felt needs shapes for the puppet]
    human_part: handles
looks: [metal, steel, plastic, sharp, pointy, pointed]
mesh:
  recipe:
    - {part: blades, shape: box, size: [0.10, 0.018, 0.004], at: [0.045, 0, 0]}
    - {part: blades, shape: cylinder, radius: 0.006, length: 0.007, at: [0, 0, 0]}
    - {part: handles, shape: box, size: [0.022, 0.008, 0.004], at: [-0.014, 0.008, 0]}
    - {part: handles, shape: box, size: [0.022, 0.008, 0.004], at: [-0.014, -0.008, 0]}
    - {part: handles, shape: torus, major_radius: 0.013, minor_radius: 0.004, axis: z, at: [-0.038, 0.017, 0]}
    - {part: handles, shape: torus, major_radius: 0.013, minor_radius: 0.004, axis: z, at: [-0.038, -0.017, 0]}
