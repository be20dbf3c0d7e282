# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: marker
name: Marker pen
synonyms: [marker, marker pen, felt pen, felt-tip pen, sharpie, highlighter, pen, magic marker, permanent marker, felt tip, whiteboard marker, texta, expo marker, stabilo, posca, crayola marker, dry-erase marker, dry erase marker, whiteboard pen, felt-tipped pen, felt tip pen, vivid, sketch pen, dry wipe marker, dry wipe pen, board marker, paint marker, marking pen, highlighter pen, permanent pen, fibre tip pen, fiber tip pen, edding, felt tips, colouring pen, coloring pen, marker pens, koki]
parts:
  - name: barrel
    description: the body of the pen with the felt tip or nib
  - name: cap
    description: the cap or lid with its pocket clip
uses:
  - verb: write
    phrases: [write a note, write on the whiteboard, take notes, jot something down, write my name on it, make a sign, write on the board, write a shopping list, write down a phone number, leave a note, write a list]
    situations: [the meeting room board is blank, let me get that address down quickly, the banner needs big bold letters, the lost cat poster needs words on it, scribble it down before i forget, scribble a note on the box, nothing to write with, write on the cardboard]
    human_part: barrel
  - verb: draw
    phrases: [draw a picture, draw a line, sketch something, colour this in, doodle, draw a diagram, draw on the whiteboard, colour in the picture, draw a map, trace the outline]
    situations: [the colouring book is still blank, draw up the plan for the team, draw a moustache on the balloon, nothing to draw with]
    human_part: barrel
  - verb: label
    phrases: [label the box, mark this spot, highlight the text, mark which is which, label the jars, label the folders, put my name on my lunchbox, label the freezer bags]
    situations: [the moving boxes all look the same, i can't tell the spice tins apart, write names in the school jumpers, the leftovers in the freezer are a mystery, the seedlings all look identical, the football needs my initials on it]
    human_part: barrel
  - verb: mark
    phrases: [mark the spot, mark where to drill, mark the wood, mark the measurement, mark a line on the wall]
    situations: [put a little cross on the wall]
    human_part: barrel
  - verb: sign
    phrases: [sign this, sign the form, sign my name, sign the card]
    situations: [the fan wants an autograph, everyone wants to sign my plaster cast]
    human_part: barrel
  - verb: highlight
    phrases: [highlight my notes, highlight the key points]
    situations: [the revision notes are a wall of text, the important bits of the contract need to stand out, pick out the key dates in the timetable]
    human_part: barrel
  - verb: tick
    phrases: [tick the boxes, tick things off the list, circle the date on the calendar]
    situations: [cross off what we've done, mark off the bingo numbers, circle the answers on the quiz sheet]
    human_part: barrel
looks: [plastic, thin, cylindrical, felt, permanent]
mesh:
  recipe:
    - {part: barrel, shape: cylinder, radius: 0.009, length: 0.10, at: [0, 0, -0.05]}
    - {part: cap, shape: cylinder, radius: 0.0105, length: 0.045, at: [0, 0, 0.02]}
    - {part: cap, shape: box, size: [0.004, 0.004, 0.03], at: [0.0125, 0, 0.022]}
