# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: hairbrush
name: Hairbrush
synonyms: [hairbrush, hair brush, brush, paddle brush, detangling brush, tangle teezer, denman, mason pearson, bristle hairbrush, round brush, radial brush, styling brush, vent brush, wet brush, boar bristle brush, cushion brush, paddle hairbrush, brush for hair, detangler]
parts:
  - name: handle
    description: the grip
  - name: head
    description: the paddle with bristles or pins on a cushion, with vents
uses:
  - verb: brush
    phrases: [brush my hair, comb my hair, untangle my hair, do my hair, get the knots out of my hair, tidy my hair, my hair is a mess, brush out the tangles, brush the knots out, sort my hair out, fix my hair, neaten my hair, tame my frizzy hair]
    situations: [i've woken up with terrible bed head, my hair is all matted at the back, the wind made my hair a bird's nest, i look like i've been dragged through a hedge, my daughter's hair is full of knots, my hair tangled up after swimming, my hair is sticking up everywhere, run something through my hair, give my hair a once over, my hair is full of static and flyaways, get the snarls out of my curls, brush the little one's hair for school]
    human_part: handle
  - verb: style
    phrases: [style my hair, blow dry my hair, smooth my hair, put my hair up, put my hair in a ponytail, give my hair some volume]
    situations: [i want a bouncy blow out, my hair needs lift at the roots, i want it sleek and straight for tonight, curl the ends under while i dry it, my hair dries flat and lifeless, smooth out the bumps before tying it back, get a glossy salon finish]
    human_part: handle
  - verb: clean
    phrases: [clean the hair out of the brush, pull the hair out of it]
    situations: [the bristles are clogged with loose hair, there's a matted clump of hair in the bristles, it's full of fluff and old hair, pick the hair out of the pins]
    human_part: handle
looks: [plastic, wooden, bristly, spiky, paddle, oval]
mesh:
  recipe:
    - {part: handle, shape: capsule, radius: 0.012, length: 0.13, axis: x, at: [-0.07, 0, 0]}
    - {part: head, shape: ellipsoid, size: [0.05, 0.035, 0.012], at: [0.04, 0, 0]}
    - {part: head, shape: box, size: [0.065, 0.045, 0.02], at: [0.04, 0, 0.014]}
