# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: controller
name: Game controller
synonyms: [controller, game controller, gamepad, joypad, joystick, game pad, remote, video game controller, games controller, xbox controller, playstation controller, game console controller, ps5 controller, ps4 controller, dualshock, joy-con, joycon, xbox, playstation, ps5, xbox pad, pro controller, dualsense, switch controller, nintendo switch controller, ps3 controller, xbox one controller, gaming controller, ps4 pad, ps5 pad, playstation pad, controller pad]
parts:
  - name: grips
    description: the two handles held by the palms
  - name: body
    description: the centre or middle with the buttons, thumbsticks, triggers and sticks, the d-pad, bumpers, joysticks, touchpad, charging port and batteries
uses:
  - verb: play
    phrases: [play a game, play video games, game, play with my friends, pause the game, play this level, play on the console, finish this level, beat the boss, unpause the game, play online, have a go on the game, play fifa, play minecraft, play mario kart, play a racing game]
    situations: [this dungeon has me stuck, my mates are waiting for me in the lobby, the squad needs a fourth player, we need a second player for co op, i want to grind some levels tonight, let's have a round of fortnite, the tournament starts in five minutes, fancy a quick match, let's carry on with my save file, it's my turn on the game, everyone's waiting for me to join the match]
    human_part: grips
  - verb: control
    phrases: [steer the car in the game, control the drone, move the character, fly the plane in the game, aim in the game, drive the car in the game]
    situations: [the character keeps running into walls, the kart needs steering round the track, look around in the game world, jump over the gap in the level, fly the spaceship through the asteroids, the player needs to dodge the attacks, line up the shot in the shooter]
    human_part: grips
  - verb: pair
    phrases: [pair the controller, sync the controller, connect it to the console, press the pairing button, charge the controller, turn the controller on, connect it by bluetooth, plug the controller in to charge]
    situations: [the console won't recognise it, it keeps disconnecting mid game, it's not showing up in bluetooth, the player two slot isn't connecting, it ran out of charge mid match, the rumble stopped and it's gone dead, set it up with the new console]
    human_part: body
looks: [plastic, curved, wireless, ergonomic]
mesh:
  recipe:
    - {part: body, shape: box, size: [0.10, 0.05, 0.025], at: [0, 0.01, 0]}
    - {part: grips, shape: capsule, radius: 0.017, length: 0.075, axis: y, at: [0.048, -0.02, 0], rpy_deg: [0, 0, 20]}
    - {part: grips, shape: capsule, radius: 0.017, length: 0.075, axis: y, at: [-0.048, -0.02, 0], rpy_deg: [0, 0, -20]}
