# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: wrench
name: Wrench
synonyms: [wrench, spanner, open-end wrench, adjustable wrench, adjustable spanner, monkey wrench, box wrench, combination wrench, ring spanner, crescent wrench, shifter, bahco, pipe wrench, socket wrench, open end spanner]
parts:
  - name: handle
    description: the flat shank
  - name: head
    description: the jaw end that fits the nut, with the little wheel that opens an adjustable one
uses:
  - verb: tighten
    phrases: [tighten the bolt, tighten this nut, tighten the pipe]
    human_part: handle
  - verb: loosen
    phrases: [loosen the nut, loosen the bolt, undo this bolt]
    human_part: handle
  - verb: fix
    phrases: [repair the faucet, fix the sink, take apart the bike, adjust the bike seat, fix a flat tyre, fix the leaking pipe, fix the tap]
    human_part: handle
  - verb: turn
    phrases: [turn the nut, turn a hex nut, fit it over the nut]
    human_part: handle
mesh:
  recipe:
    - {part: handle, shape: box, size: [0.15, 0.018, 0.007], at: [-0.075, 0, 0]}
    - {part: head, shape: cylinder, radius: 0.02, length: 0.009, at: [0.015, 0, 0]}
