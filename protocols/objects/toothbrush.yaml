# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: toothbrush
name: Toothbrush
synonyms: [toothbrush, tooth brush, brush for teeth, electric toothbrush, tooth-brush, oral-b, oral b, sonicare, teeth brush, manual toothbrush, sonic toothbrush, philips sonicare, electric tooth brush, travel toothbrush, dental brush, denture brush, toothy brush, tooth cleaner, teeth cleaner, toothie, toothy]
parts:
  - name: handle
    description: the long grip
  - name: head
    description: the bristle head with its tufts of bristles
uses:
  - verb: brush
    phrases: [brush my teeth, clean my teeth, brush teeth before bed, freshen my breath, do my teeth, brush the kids' teeth, brush my tongue, clean my dentures, brush my false teeth, scrub my teeth, my breath smells, get rid of bad breath, my breath smells of garlic, my mouth tastes awful, freshen up my mouth, coffee breath, garlic breath, my teeth feel furry]
    situations: [there's spinach stuck in my teeth, i woke up with morning breath, the kids haven't done their teeth yet, i had a sugary sweet and my teeth feel sticky, give my pearly whites a scrub, i need to do my gnashers, there's plaque building up on my molars, the dentist said to clean along my gumline, i've got a hot date and my breath stinks, my retainer is all cloudy and gross, my teeth are stained from red wine, my tongue has a white coating, my mouth feels grotty after the flight, i haven't done my teeth since yesterday]
    human_part: handle
  - verb: clean
    phrases: [clean the grout, scrub the tiles, clean this small gap]
    situations: [the grout in the shower has gone black, there's black mould in the shower joints, there's grime in the tiny crevices, my ring has dirt caught in the setting, the white soles of my trainers are grubby, the window tracks are full of grime, scrub the muck out of the little grooves, clean the gunk from the shower head holes]
    human_part: handle
  - verb: paste
    phrases: [put toothpaste on it, squeeze toothpaste onto the brush]
    situations: [squeeze on a pea sized blob, the toothpaste tube is open and ready, put a pea sized dollop of paste on]
    human_part: handle
looks: [plastic, thin, bristly]
mesh:
  recipe:
    - {part: handle, shape: capsule, radius: 0.006, length: 0.15, axis: x, at: [-0.07, 0, 0]}
    - {part: head, shape: box, size: [0.03, 0.012, 0.006], at: [0.015, 0, 0]}
    - {part: head, shape: box, size: [0.026, 0.01, 0.011], at: [0.015, 0, 0.0085]}
