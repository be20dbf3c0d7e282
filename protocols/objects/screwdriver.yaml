# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: screwdriver
name: Screwdriver
synonyms: [screwdriver, screw driver, flathead, phillips screwdriver, driver, flat-head screwdriver, flathead screwdriver, phillips, turnscrew, phillips head, flat head, flat head screwdriver, torx driver, precision screwdriver, manual screwdriver, hand screwdriver, pozidriv, pozi screwdriver, pozidriv screwdriver, crosshead screwdriver, cross head screwdriver, star screwdriver, flat screwdriver, slotted screwdriver, terminal screwdriver, electrician's screwdriver, jeweller's screwdriver, stubby screwdriver, torx screwdriver, wera]
parts:
  - name: handle
    description: the thick grip with ridges
  - name: shaft
    description: the thin steel shaft and its cross-shaped, star or flat tip
uses:
  - verb: tighten
    phrases: [tighten screws by hand, tighten the screws on my glasses, fix my glasses, tighten the tiny screws]
    human_part: handle
  - verb: turn
    phrases: [turn the screw, turn screws by hand, adjust the small screw, turn the little screw by hand]
    human_part: handle
  - verb: pry
    phrases: [pry open the lid, open the paint can, lever this open, open the battery cover, prise the lid off, lever the lid off, pop the cover off]
    human_part: handle
  - verb: wire
    phrases: [wire a plug, wire up a new plug, put a new fuse in the plug]
    human_part: handle
looks: [metal, steel, plastic, thin, pointy]
mesh:
  recipe:
    - {part: handle, shape: cylinder, radius: 0.016, length: 0.10, at: [0, 0, -0.05]}
    - {part: shaft, shape: cylinder, radius: 0.003, length: 0.11, at: [0, 0, 0.055]}
