# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: screwdriver
name: Screwdriver
synonyms: [screwdriver, screw driver, flathead, phillips screwdriver, driver, flat-head screwdriver, flathead screwdriver, phillips, turnscrew, phillips head, flat head, flat head screwdriver, torx driver, precision screwdriver, manual screwdriver, hand screwdriver, pozidriv, pozi screwdriver, pozidriv screwdriver, crosshead screwdriver, cross head screwdriver, star screwdriver, flat screwdriver, slotted screwdriver, terminal screwdriver, electrician's screwdriver, jeweller's screwdriver, stubby screwdriver, torx screwdriver, wera, pozi, posi, posidrive, flat blade screwdriver, flatblade, screwie, turn screw, cross screwdriver, plus screwdriver, minus screwdriver, crosshead, cross head]
parts:
  - name: handle
    description: the thick grip with ridges
  - name: shaft
    description: the thin steel shaft and its cross-shaped, star or flat tip
uses:
  - verb: tighten
    phrases: [tighten screws by hand, tighten the screws on my glasses, fix my glasses, tighten the tiny screws]
    situations: [the hinge on my specs is loose, my sunglasses arm is flopping about, the nose pad on my glasses is loose, the tiny screw on my watch strap is loose]
    human_part: handle
  - verb: turn
    phrases: [turn the screw, turn screws by hand, adjust the small screw, turn the little screw by hand]
    situations: [the trimmer on the circuit board needs adjusting, the guitar pickup height needs adjusting, the guitar intonation is out and needs adjusting]
    human_part: handle
  - verb: pry
    phrases: [pry open the lid, open the paint can, lever this open, open the battery cover, prise the lid off, lever the lid off, pop the cover off]
    situations: [the paint tin lid is stuck fast, the lid of the varnish tin won't come off, the tin of wood stain won't open, the trim panel clip won't let go, the vent cover is stuck on, jimmy the lid off, the window bead needs levering out, the back of my watch needs popping off]
    human_part: handle
  - verb: wire
    phrases: [wire a plug, wire up a new plug, put a new fuse in the plug]
    situations: [the wires in the plug have come loose, the earth wire has slipped out of the terminal, connect the wires to the terminal block, the fuse in the kettle plug has blown, the wires in the junction box are loose]
    human_part: handle
looks: [metal, steel, plastic, thin, pointy]
mesh:
  recipe:
    - {part: handle, shape: cylinder, radius: 0.016, length: 0.10, at: [0, 0, -0.05]}
    - {part: shaft, shape: cylinder, radius: 0.003, length: 0.11, at: [0, 0, 0.055]}
