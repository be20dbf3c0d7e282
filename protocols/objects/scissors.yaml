# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: scissors
name: Scissors
synonyms: [scissors, pair of scissors, shears, paper scissors, kitchen scissors, pair of shears]
parts:
  - name: handles
    description: the two finger loops (finger holes)
  - name: blades
    description: the two sharp crossed blades and the pivot
uses:
  - verb: cut
    phrases: [cut paper, cut a ribbon, cut this out, cut out a coupon, cut some fabric, give a haircut, cut my hair, cut the flowers, cut the wrapping paper, cut out shapes, cut the thread, cut pictures out of a magazine, make my fringe shorter]
    human_part: handles
  - verb: trim
    phrases: [trim, trim the thread, trim the edges, snip the tag off, cut the label off my shirt]
    human_part: handles
mesh:
  recipe:
    - {part: blades, shape: box, size: [0.10, 0.018, 0.004], at: [0.045, 0, 0]}
    - {part: blades, shape: cylinder, radius: 0.006, length: 0.007, at: [0, 0, 0]}
    - {part: handles, shape: box, size: [0.022, 0.008, 0.004], at: [-0.014, 0.008, 0]}
    - {part: handles, shape: box, size: [0.022, 0.008, 0.004], at: [-0.014, -0.008, 0]}
    - {part: handles, shape: torus, major_radius: 0.013, minor_radius: 0.004, axis: z, at: [-0.038, 0.017, 0]}
    - {part: handles, shape: torus, major_radius: 0.013, minor_radius: 0.004, axis: z, at: [-0.038, -0.017, 0]}
