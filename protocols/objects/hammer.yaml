# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: hammer
name: Hammer
synonyms: [hammer, claw hammer, mallet, carpenter's hammer, nail hammer, framing hammer, ball peen hammer, ball pein hammer, club hammer, lump hammer, estwing, joiner's hammer, sledgehammer, sledge hammer]
parts:
  - name: handle
    description: the long shaft held in the hand
  - name: head
    description: the steel or iron head with striking face, peen and split claw for nails
uses:
  - verb: hammer
    phrases: [hammer a nail, drive a nail, hang a picture, hit the nail, put up a picture frame, whack this, hit things, hammer in a tack, tap the nail in, put a nail in the wall, hang a mirror, put up a hook, hammer the nails in]
    situations: [there's a nail poking out of the fence panel, this nail keeps snagging my jumper, a nail head is sticking up from the floorboard, the picture hook won't go into the wall, give it a good whack, give it some welly]
    human_part: handle
  - verb: pound
    phrases: [pound the nail in, pound the stake into the ground, pound it flat]
    situations: [the ground is too hard for the tent pegs, the fence post needs driving in deeper, the tomato stake keeps falling over, the sign post won't stay upright in the lawn]
    human_part: handle
  - verb: knock
    phrases: [knock it out, knock it in, knock this into place]
    situations: [the wedge needs driving under the door, this peg is stuck and won't budge]
    human_part: handle
  - verb: tap
    phrases: [tap it in gently, tap the picture hook in, tap the tacks in]
    situations: [the paving slab is rocking when i step on it, there's a tack sticking up in the stair runner]
    human_part: handle
  - verb: whack
    phrases: [whack it in, whack this out, whack the nail]
    human_part: handle
  - verb: bang
    phrases: [bang the nail in, bang it into place, strike the chisel]
    situations: [the chisel won't cut without a few blows, belt it in]
    human_part: handle
  - verb: pull
    phrases: [pull out a nail, remove the nail, get the nail out with the claw, take the nails out, yank out the old nails]
    situations: [the old nails are rusted into the plank, these pallet boards are full of old nails]
    human_part: handle
  - verb: break
    phrases: [break this, smash the tile, tap it into place]
    situations: [the old tiles need chipping off the wall, break up the old concrete slab]
    human_part: handle
  - verb: fix
    phrases: [fix the fence, fix the gate]
    situations: [the fence paling has come loose in the wind, the slat on the garden gate is hanging off]
    human_part: handle
  - verb: nail
    phrases: [nail the boards together, nail this down, bang in a nail, knock this in, bash them down, knock in the tent pegs, nail down the loose floorboard, nail the sign up, tack down the carpet]
    situations: [the carpet gripper is coming up at the edge, the roofing felt is flapping on the shed, the lid of the wooden crate keeps lifting, this floorboard squeaks every time i step on it]
    human_part: handle
  - verb: flatten
    phrases: [flatten this bit of metal, knock it back into shape]
    situations: [the dent in this metal panel needs beating out, the copper sheet needs beating into shape]
    human_part: handle
looks: [metal, steel, iron, wooden, heavy, solid]
mesh:
  recipe:
    - {part: handle, shape: cylinder, radius: 0.015, length: 0.28, at: [0, 0, -0.14]}
    - {part: head, shape: box, size: [0.11, 0.028, 0.03], at: [0, 0, 0]}
    - {part: head, shape: cylinder, radius: 0.014, length: 0.02, axis: x, at: [0.064, 0, 0]}
