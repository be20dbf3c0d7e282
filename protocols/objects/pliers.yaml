# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: pliers
name: Pliers
synonyms: [pliers, pair of pliers, pincers, needle-nose pliers, combination pliers, wire cutters, linesman pliers, side cutters, needle nose pliers, plier, knipex, vise grips, vice grips, mole grips, channellocks, locking pliers, pinchers, long nose pliers, combis, combi pliers, lineman's pliers, lineman's, linesman's pliers, slip joint pliers, groove joint pliers, tongue and groove pliers, water pump pliers, bent nose pliers, snipe nose pliers, cutting pliers, diagonal cutters, electrician's pliers, wire pliers, channel lock pliers, channellock, needle nose, long nose, multigrips, multi grips, cutting nippers, nippers, pipe grips]
parts:
  - name: handles
    description: the two insulated grips and their spring
  - name: jaws
    description: the gripping jaws, the nose, the wire cutter and the pivot
uses:
  - verb: grip
    phrases: [grip the wire, hold the nut, grab this small part, pinch it, hold this nut, pull this pin out, hold it in place, grip a small nail, grip the end of the wire, hold the pin steady, get hold of this tiny part]
    situations: [my zip has lost its pull tab, the fish hook is stuck in its mouth, the needle won't go through the thick leather, the broken key is stuck in the lock, this tiny spring won't stay in place, the fishing hook has caught in my sleeve]
    human_part: handles
  - verb: bend
    phrases: [bend the wire, bend the wire into a hook, straighten the wire, make a loop in the wire, bend the prongs back]
    situations: [the jump ring on my bracelet is open, this earring hook is bent out of shape, the coat hanger needs a hook at the end, the keyring loop is too stiff to open, close up the open chain link]
    human_part: handles
  - verb: cut
    phrases: [cut the wire, clip the wire, snip the wire, cut through the cable, trim the wire ends]
    situations: [the garden wire is too long for the trellis, the chicken wire needs cutting to size, snip through the fence wire]
    human_part: handles
  - verb: pull
    phrases: [pull the staple out, pull out a tack, remove the staple, take the staples out, pull the tacks out of the board]
    situations: [the staples in the upholstery fabric won't come out, the old carpet staples are left in the stairs, there are staples all along the back of this frame, the drawing pins are stuck fast in the corkboard]
    human_part: handles
  - verb: loosen
    phrases: [loosen a tight knot, loosen the clamp]
    situations: [this knot is stuck solid and won't undo]
    human_part: handles
  - verb: strip
    phrases: [strip the wire, crimp the wire, strip the insulation, crimp the connector]
    situations: [the rubber coating needs taking off the wire end, the connector won't stay on the end of the cable]
    human_part: handles
  - verb: twist
    phrases: [twist the wires together, twist this wire tight, twist the wire ends]
    situations: [the bare copper strands are all frayed, the fence wire has snapped and needs joining, the speaker wire ends are splaying out]
    human_part: handles
looks: [metal, steel, insulated, rubber]
mesh:
  recipe:
    - {part: handles, shape: box, size: [0.11, 0.012, 0.01], at: [-0.06, 0.014, 0], rpy_deg: [0, 0, -6]}
    - {part: handles, shape: box, size: [0.11, 0.012, 0.01], at: [-0.06, -0.014, 0], rpy_deg: [0, 0, 6]}
    - {part: jaws, shape: cylinder, radius: 0.01, length: 0.012, at: [0, 0, 0]}
    - {part: jaws, shape: box, size: [0.06, 0.018, 0.01], at: [0.035, 0, 0]}
