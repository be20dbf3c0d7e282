# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: controller
name: Game controller
synonyms: [controller, game controller, gamepad, joypad, joystick, game pad, remote, video game controller, games controller, xbox controller, playstation controller, game console controller, ps5 controller, ps4 controller, dualshock, joy-con, joycon, xbox, playstation, ps5, xbox pad, pro controller]
parts:
  - name: grips
    description: the two handles held by the palms
  - name: body
    description: the centre with the buttons, thumbsticks, triggers and sticks
uses:
  - verb: play
    phrases: [play a game, play video games, game, play with my friends, pause the game, play this level]
    human_part: grips
  - verb: control
    phrases: [steer the car in the game, control the drone, move the character]
    human_part: grips
  - verb: pair
    phrases: [pair the controller, sync the controller, connect it to the console, press the pairing button, charge the controller, replace the batteries]
    human_part: body
mesh:
  recipe:
    - {part: body, shape: box, size: [0.10, 0.05, 0.025], at: [0, 0.01, 0]}
    - {part: grips, shape: capsule, radius: 0.017, length: 0.075, axis: y, at: [0.048, -0.02, 0], rpy_deg: [0, 0, 20]}
    - {part: grips, shape: capsule, radius: 0.017, length: 0.075, axis: y, at: [-0.048, -0.02, 0], rpy_deg: [0, 0, -20]}
