# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: drill
name: Cordless drill
synonyms: [drill, power drill, cordless drill, electric drill, drill driver, drill gun, battery drill, power tool, dewalt, makita, bosch drill, black and decker, ryobi, milwaukee, hammer drill, impact driver, drill/driver, power driver, combi drill, drill machine, drilling machine, screw gun, driver drill, hilti, festool, metabo, cordless, sds drill, sds, hammer action drill, boring machine, drill-driver, drilling tool, combi, impact]
parts:
  - name: handle
    description: the pistol grip with the trigger, the reverse switch and the battery pack at its foot
  - name: head
    description: the noisy, whirring motor housing, chuck and bit
uses:
  - verb: drill
    phrases: [drill a hole, drill into the wall, make a hole, drill through the wood, spin the drill bit, put a hole in it, drill a pilot hole, drill into the brick wall, drill into the tiles, drill into concrete, drill holes for the wall plugs, drill some holes]
    situations: [the plant pot has no drainage hole, the birdhouse needs a round entrance hole, the plaster needs holes for the rawlplugs, the dowels need holes to sit in, there's no hole in the brickwork yet, the concrete floor needs anchor holes, the bathroom tile needs a neat hole through it, run a hole through the stud, pop a couple of holes in the plasterboard, the mortar needs a few holes in it, the steel plate needs a hole through it, the wheelie bin needs drainage holes in the bottom, the hole for the wall anchor isn't deep enough]
    human_part: handle
  - verb: change
    phrases: [change the bit, swap the drill bit, tighten the chuck, put a new bit in, fit a masonry bit, take the bit out, loosen the chuck, fit a driver bit, change the drill bit]
    situations: [this bit has gone blunt, it's got the wood bit in and i need masonry, the bit is stuck in the jaws, need a smaller bit for this hole, the bit keeps slipping when it spins]
    human_part: head
  - verb: bore
    phrases: [bore a hole, bore through this board, bore a hole through the wall, bore out the hole]
    situations: [this hole is too narrow, the hole needs widening a little, open the hole up a bit more, countersink the hole, the vent needs a big round hole through the wall, enlarge this hole]
    human_part: handle
  - verb: charge
    phrases: [charge the drill battery, swap the battery pack, put a fresh battery on the drill]
    situations: [the battery pack died halfway through the job, it stopped whirring and the pack is flat]
    human_part: handle
looks: [plastic, heavy, cordless, electric, powered, motorised, noisy, chunky]
mesh:
  recipe:
    - {part: handle, shape: capsule, radius: 0.019, length: 0.13, at: [0, 0, -0.055]}
    - {part: handle, shape: box, size: [0.075, 0.06, 0.035], at: [0, 0, -0.135]}
    - {part: head, shape: cylinder, radius: 0.03, length: 0.16, axis: x, at: [0.02, 0, 0.02]}
    - {part: head, shape: cylinder, radius: 0.016, length: 0.045, axis: x, at: [0.12, 0, 0.02]}
    - {part: head, shape: cylinder, radius: 0.004, length: 0.05, axis: x, at: [0.165, 0, 0.02]}
