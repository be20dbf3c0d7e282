# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: screwdriver
name: Screwdriver
synonyms: [screwdriver, screw driver, flathead, phillips screwdriver, driver, flat-head screwdriver, flathead screwdriver, phillips, turnscrew, phillips head, flat head, flat head screwdriver, torx driver, precision screwdriver, manual screwdriver, hand screwdriver]
parts:
  - name: handle
    description: the thick grip
  - name: shaft
    description: the thin steel shaft and its cross-shaped or flat tip
uses:
  - verb: tighten
    phrases: [tighten screws by hand, tighten the screws on my glasses]
    human_part: handle
  - verb: turn
    phrases: [turn the screw, turn screws by hand]
    human_part: handle
  - verb: pry
    phrases: [pry open the lid, open the paint can, lever this open, open the battery cover]
    human_part: handle
mesh:
  recipe:
    - {part: handle, shape: cylinder, radius: 0.016, length: 0.10, at: [0, 0, -0.05]}
    - {part: shaft, shape: cylinder, radius: 0.003, length: 0.11, at: [0, 0, 0.055]}
