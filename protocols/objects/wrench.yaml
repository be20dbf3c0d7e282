# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: wrench
name: Wrench
synonyms: [wrench, spanner, open-end wrench, adjustable wrench, adjustable spanner, monkey wrench, box wrench, combination wrench, ring spanner, crescent wrench, shifter, bahco, pipe wrench, socket wrench, open end spanner, open-ended spanner, combination spanner, stillson, stillsons, plumber's wrench, crescent spanner, spanner wrench, shifting spanner, adjustable, english key, english spanner, monkey spanner, open spanner, ring wrench, stilson, stilsons]
parts:
  - name: handle
    description: the flat shank
  - name: head
    description: the jaw end or ring end that fits the nut, with the little wheel (thumbwheel, adjusting knob) that opens an adjustable one
uses:
  - verb: tighten
    phrases: [tighten the bolt, tighten this nut, tighten the pipe, do up the nut, do up this bolt, tighten the nuts]
    situations: [the washing machine hose connection is leaking, the shower head is dribbling at the joint, the toilet cistern connection is dripping, the garden hose fitting on the outside tap leaks, the bolts on the trailer hitch are loose, the car battery terminal is loose, the swing set bolts have worked loose, nip up the nut, snug the nut up]
    human_part: handle
  - verb: loosen
    phrases: [loosen the nut, loosen the bolt, undo this bolt, undo the nut, take the nut off, loosen the wheel nuts]
    situations: [the wheel nuts are seized on, the car has a puncture and the spare needs fitting, the oil drain plug needs undoing, the regulator on the gas cylinder needs undoing, crack the nut loose]
    human_part: handle
  - verb: fix
    phrases: [repair the faucet, fix the sink, take apart the bike, adjust the bike seat, fix a flat tyre, fix the leaking pipe, fix the tap, fix the plumbing, work on the car, fix the dripping tap, the pipe is leaking, tighten the compression fitting, the joint is weeping, adjust the handlebars, adjust the saddle]
    situations: [there's a puddle under the kitchen sink, the radiator valve is weeping, water is spraying out of the pipe joint, the washer in the tap needs changing, the waste trap under the basin is leaking]
    human_part: handle
  - verb: turn
    phrases: [turn the nut, turn a hex nut, fit it over the nut, turn the bolt, fit it over the bolt]
    situations: [the washing machine feet need levelling, the hex head won't budge with my fingers, give the nut a quarter turn, the isolation valve under the sink won't shut off, it takes a fifteen mil, it's a ten mil nut, what size spanner does it take]
    human_part: handle
looks: [metal, steel, chrome, heavy, adjustable]
mesh:
  recipe:
    - {part: handle, shape: box, size: [0.15, 0.018, 0.007], at: [-0.075, 0, 0]}
    - {part: head, shape: cylinder, radius: 0.02, length: 0.009, at: [0.015, 0, 0]}
