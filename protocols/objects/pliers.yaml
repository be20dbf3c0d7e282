# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: pliers
name: Pliers
synonyms: [pliers, pair of pliers, pincers, needle-nose pliers, combination pliers, wire cutters, linesman pliers, side cutters, needle nose pliers, plier, knipex, vise grips, vice grips, mole grips, channellocks, locking pliers, pinchers, long nose pliers, combis, combi pliers, lineman's pliers, lineman's, linesman's pliers]
parts:
  - name: handles
    description: the two insulated grips
  - name: jaws
    description: the gripping jaws and the pivot
uses:
  - verb: grip
    phrases: [grip the wire, hold the nut, grab this small part, pinch it, hold this nut, pull this pin out, hold it in place, grip a small nail]
    human_part: handles
  - verb: bend
    phrases: [bend the wire, bend the wire into a hook]
    human_part: handles
  - verb: cut
    phrases: [cut the wire, clip the wire]
    human_part: handles
  - verb: pull
    phrases: [pull the staple out, pull out a tack, remove the staple]
    human_part: handles
  - verb: loosen
    phrases: [loosen a tight knot, loosen the clamp]
    human_part: handles
  - verb: strip
    phrases: [strip the wire, crimp the wire]
    human_part: handles
  - verb: twist
    phrases: [twist the wires together, twist this wire tight]
    human_part: handles
mesh:
  recipe:
    - {part: handles, shape: box, size: [0.11, 0.012, 0.01], at: [-0.06, 0.014, 0], rpy_deg: [0, 0, -6]}
    - {part: handles, shape: box, size: [0.11, 0.012, 0.01], at: [-0.06, -0.014, 0], rpy_deg: [0, 0, 6]}
    - {part: jaws, shape: cylinder, radius: 0.01, length: 0.012, at: [0, 0, 0]}
    - {part: jaws, shape: box, size: [0.06, 0.018, 0.01], at: [0.035, 0, 0]}
