# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: toothbrush
name: Toothbrush
synonyms: [toothbrush, tooth brush, brush for teeth, electric toothbrush, tooth-brush, oral-b, oral b, sonicare, teeth brush, manual toothbrush, sonic toothbrush, philips sonicare, electric tooth brush, travel toothbrush]
parts:
  - name: handle
    description: the long grip
  - name: head
    description: the bristle head with its tufts of bristles
uses:
  - verb: brush
    phrases: [brush my teeth, clean my teeth, brush teeth before bed, freshen my breath, do my teeth, brush the kids' teeth, brush my tongue, clean my dentures, brush my false teeth, scrub my teeth, my breath smells, get rid of bad breath, my breath smells of garlic, my mouth tastes awful, freshen up my mouth, coffee breath, garlic breath, my teeth feel furry]
    human_part: handle
  - verb: clean
    phrases: [clean the grout, scrub the tiles, clean this small gap]
    human_part: handle
  - verb: paste
    phrases: [put toothpaste on it, squeeze toothpaste onto the brush]
    human_part: handle
looks: [plastic, thin, bristly]
mesh:
  recipe:
    - {part: handle, shape: capsule, radius: 0.006, length: 0.15, axis: x, at: [-0.07, 0, 0]}
    - {part: head, shape: box, size: [0.03, 0.012, 0.006], at: [0.015, 0, 0]}
    - {part: head, shape: box, size: [0.026, 0.01, 0.011], at: [0.015, 0, 0.0085]}
