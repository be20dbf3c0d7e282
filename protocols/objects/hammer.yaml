# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: hammer
name: Hammer
synonyms: [hammer, claw hammer, mallet, carpenter's hammer, nail hammer, framing hammer, ball peen hammer, ball pein hammer, club hammer, lump hammer, estwing, joiner's hammer, sledgehammer, sledge hammer]
parts:
  - name: handle
    description: the long shaft held in the hand
  - name: head
    description: the steel head with striking face, peen and split claw for nails
uses:
  - verb: hammer
    phrases: [hammer a nail, drive a nail, hang a picture, hit the nail, put up a picture frame, whack this, hit things, hammer in a tack, tap the nail in, put a nail in the wall, hang a mirror, put up a hook, hammer the nails in]
    human_part: handle
  - verb: pound
    phrases: [pound the nail in, pound the stake into the ground, pound it flat]
    human_part: handle
  - verb: knock
    phrases: [knock it out, knock it in, knock this into place]
    human_part: handle
  - verb: tap
    phrases: [tap it in gently, tap the picture hook in, tap the tacks in]
    human_part: handle
  - verb: bang
    phrases: [bang the nail in, bang it into place, strike the chisel]
    human_part: handle
  - verb: pull
    phrases: [pull out a nail, remove the nail, get the nail out with the claw, take the nails out, yank out the old nails]
    human_part: handle
  - verb: break
    phrases: [break this, smash the tile, tap it into place]
    human_part: handle
  - verb: fix
    phrases: [fix the fence, fix the gate]
    human_part: handle
  - verb: nail
    phrases: [nail the boards together, nail this down, bang in a nail, knock this in, bash them down, knock in the tent pegs, nail down the loose floorboard, nail the sign up, tack down the carpet]
    human_part: handle
  - verb: flatten
    phrases: [flatten this bit of metal, knock it back into shape]
    human_part: handle
looks: [metal, steel, iron, wooden, heavy, solid]
mesh:
  recipe:
    - {part: handle, shape: cylinder, radius: 0.015, length: 0.28, at: [0, 0, -0.14]}
    - {part: head, shape: box, size: [0.11, 0.028, 0.03], at: [0, 0, 0]}
    - {part: head, shape: cylinder, radius: 0.014, length: 0.02, axis: x, at: [0.064, 0, 0]}
