# Object catalogue entry (handover.objects.v1). Units: metres, degrees for rpy_deg.
id: flashlight
name: Flashlight
synonyms: [flashlight, torch, light, lamp, pocket light, flash light, electric torch, penlight, hand torch, maglite, mag light, handheld light, torchlight, torch light, led torch, led flashlight, tactical flashlight, tactical torch, pocket torch, battery torch, ledlenser, flash lamp, pocket lamp, hand lamp, flashlamp]
parts:
  - name: barrel
    description: the tube holding the batteries, with the on/off button or switch
  - name: head
    description: the wide end with the glass lens, the bulb, reflector and beam
uses:
  - verb: light
    phrases: [see in the dark, light up the cupboard, look under the bed, shine a light, read in the dark, find my way in the dark, it is too dark to see, light this up, look inside the cupboard, the power is out, there is a power cut, the lights went out, go up into the loft, somewhere with no light, light the way, walk outside at night, find the keyhole in the dark, look in the attic, go down to the cellar, go down to the basement, it's pitch black in here, light up the stairs, find something I dropped, see behind the desk, look behind the cooker, see into the back of the cupboard]
    situations: [the shed has no light inside, i can't see a thing out here, the campsite is pitch black, walking home down the unlit lane, the back of the wardrobe is too dim, the fuse blew and everything's dark, it's dark inside the tent, the stairwell light won't come on, the kids want shadow puppets on the wall, it's gone really gloomy in here, read under the duvet after lights out, the whole street's blacked out, i can't see a thing under here, i can't see what i'm doing down here]
    human_part: barrel
  - verb: search
    phrases: [find something under the sofa, look into the engine, check the fuse box, look for my keys in the dark, look under the car, look in the back of the cupboard, look down the drain]
    situations: [my earring rolled under the radiator, have a look down my sore throat, the cat's hiding somewhere under the bed, peer into the crawl space, i dropped my contact lens somewhere on the floor, peer behind the washing machine, check the loft for a wasp nest, peek inside the wall cavity]
    human_part: barrel
  - verb: signal
    phrases: [signal someone, make a signal, flash the light, flash an sos, signal for help]
    situations: [signal the boat from the shore, let them know where we are in the dark, flash at the rescue helicopter, send morse code to my friend across the street, show the search party where we are]
    human_part: barrel
looks: [metal, aluminium, plastic, cylindrical, round, bright, electric]
mesh:
  recipe:
    - {part: barrel, shape: cylinder, radius: 0.014, length: 0.12, at: [0, 0, -0.06]}
    - {part: head, shape: cylinder, radius: 0.022, length: 0.04, at: [0, 0, 0.02]}
    - {part: head, shape: cone, radius: 0.022, length: 0.02, at: [0, 0, 0.0], rpy_deg: [180, 0, 0]}
