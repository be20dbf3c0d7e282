# Word lists of request analysis (handover.words.v1): how participants carry a request,
# correct themselves, rule things out and say the part they will hold. Read by
# pipeline/intent/words.py (pydantic; an error names this file and the field). The
# examples of each list are checked by tests/test_intent_words.py: `said` is cleaned
# and the result compared with what is given.
schema: handover.words.v1

# Said anywhere, they carry nothing: removed before anything else.
fillers: [um, umm, uh, uhh, uhm, er, erm, ehm, hmm, hm, mm, ah, eh, oh, pls, plz]
filler_phrases: [you know, kind of, sort of, or something]
# Ways of addressing the robot or anyone: said at a comma or the end, they say nothing.
vocatives: [love, dear, mate, pal, buddy, darling, sweetheart, pet, hun, honey, chief, boss, bud, bro, dude, ta, cheers, thanks,
            thx, fam, mum, mam, mom, dad, sweetie, kiddo, lad, fella]

# A clause after one of these replaces what came before (earlier mentions are ruled out).
# Longer markers first: "no wait" before "wait".
correction_markers: [no wait, sorry i mean, i mean, sorry, actually, no no, wait, oops, rather]
# The same, but only between pauses (commas, dashes, "..."): "the hammer, hang on, the
# wrench" corrects; "something to hold on to" does not.
pause_correction_markers: [no hang on, hang on, hold on, scratch that, i meant, make that, on second thought,
                           on second thoughts, change of plan, no sorry, wait no, no actually, let me think]

# Words that open a negated span ("not the knife", "don't want the mug") ...
negation_cues: ["not", "don't want", "do not want", "don't need", "do not need", "don't give me", "no",
                "instead of", "rather than", "other than", "anything but", "except", "never mind", "without",
                "isn't", "is not", "that isn't", "leave", "forget", "neither"]
# ... and words that close it and start a positive span again.
negation_end: [but, just, only, give, pass, hand, i, "i'd", "i'll", can, could, please]

# How a request opens before what is wanted ("can you pass me", "i want to"): regular
# expressions, tried in this order at the start of the request, removed repeatedly.
carriers:
  - '(?:can|could|would|will) (?:you|i|u|ya|ye) (?:please |just |maybe )?(?:pass|give|hand|get|have|bring|put|pop|stick|chuck|grab|toss|fetch|lend|find)(?: me| it| us)?'
  - '(?:would|do) you mind (?:passing|giving|handing|getting|bringing|grabbing|fetching)(?: me| us)?'
  - "(?:i'm|i am) (?:after|looking for)"
  - 'have you (?:seen|got)'
  - "i(?:'d| would) like(?: to)?"
  - 'i want(?: to)?'
  - 'i need(?: to)?'
  - 'i have to'
  - "i'm going to"
  - 'i am going to'
  - 'give me'
  - 'pass me'
  - 'hand me'
  - 'bring me'
  - 'get me'
  - 'pass'
  - 'hand'
  - 'give'
  - 'may i have'
  - 'let me'
  - "let's"
  - 'please'
  - 'just'
  - '(?:i\s+)?(?:gotta|gonna|wanna|got to|have got to|need to|want to)'
  - "i've got to"
  - "i'll have to"
  - "i'll need to"
  - 'time to'
  - '(?:(?:can|could|would) you )?help me'
  - '(?:stick|pop|put|place|drop|bung|slap) it(?: in| into| here| there)?'
  - "(?:i'm|i am|we're|we are)(?= \\w+ing\\b)"
  - '(?:grab|chuck|toss|fetch|pass|give|hand|get|bring) (?:me|us)'
  - '(?:can|could|may) i borrow'
  - 'lend me'
  - 'gimme'
  - 'lemme (?:have|get|use|borrow)'
  - "i(?:'ll| will) (?:have|take)(?= (?:the|that|this|my|your)\\b)"
  - '(?:yeet|throw|lob|sling) (?:me|us)'
# Words before a carrier that say nothing ("so", "okay", "robot"), one or several ("okay so").
carrier_openers: [so, and, ok, okay, well, hey, robot, yo, oi, right, mum, mom, mam, mummy, mommy, dad, daddy]

# Part names in "i'll hold it by the handle", "by its neck": how it will be held, not
# what is wanted. (Which part of which object is read from the catalogue's parts.)
held_part_words: [handle, handles, body, neck, grip, grips, head, barrel, blade, blades, jaws, shaft, cap]

# Said after a correction marker ("the screw... screwdriver, sorry, my English"), these
# apologise and correct nothing: the name said before the marker is the one wanted.
apologies: [my english, my bad, my mistake, silly me, i'm not awake, i'm half asleep, i'm tired, i'm muddled,
            i'm getting muddled, i get muddled, i forgot the word, wrong word, brain fog, excuse me, i'm all over the place,
            i can't think, i can't remember the word, what's it called, whatever it's called]

examples:
  corrections:
    - {said: "the hammer, no wait, the wrench", positive: "the wrench", ruled_out: ["the hammer"]}
    - {said: "the cup, sorry, the mug", positive: "the mug", ruled_out: ["the cup"]}
    - {said: "the knife no the scissors", positive: "the scissors", ruled_out: ["the knife"]}
    - {said: "the pan, actually the spatula", positive: "the spatula", ruled_out: ["the pan"]}
    - {said: "the hammer... hang on... the wrench", positive: "the wrench", ruled_out: ["the hammer"]}
    - {said: "the mug, make that the bottle", positive: "the bottle", ruled_out: ["the mug"]}
    - {said: "the hairbrush, no, toothbrush", positive: "toothbrush", ruled_out: ["the hairbrush"]}
    - {said: "don't actually throw it, pop it in my hand", positive: "don't throw it pop it in my hand", ruled_out: []}
    - {said: "something to hold on to", positive: "something to hold on to", ruled_out: []}
  negations:
    - {said: "not the knife, the scissors", positive: "the scissors", ruled_out: ["the knife"]}
    - {said: "I don't want the mug, give me the bottle", positive: "give me the bottle", ruled_out: ["the mug"]}
    - {said: "anything but the hammer", positive: "", ruled_out: ["the hammer"]}
    - {said: "the wrench instead of the pliers", positive: "the wrench", ruled_out: ["the pliers"]}
  fillers:
    - {said: "um give me the the drill", positive: "give me the drill", ruled_out: []}
    - {said: "pass me the mug, you know, the big one", positive: "pass me the mug the big one", ruled_out: []}
    - {said: "the spatula please mate", positive: "the spatula please", ruled_out: []}
  carriers:
    - {said: "can you pass me the drill", content: "the drill"}
    - {said: "okay, I'd like to cut some paper", content: "cut some paper"}
    - {said: "okay so I'd like to cut some paper", content: "cut some paper"}
    - {said: "could I borrow the scissors", content: "the scissors"}
    - {said: "I'm cooking an omelette", content: "cooking an omelette"}
    - {said: "yo gimme the controller", content: "the controller"}
    - {said: "can you chuck me the drill", content: "the drill"}
    - {said: "would you mind passing me the drill", content: "the drill"}
    - {said: "I'm after the ten mil spanner", content: "the ten mil spanner"}
    - {said: "I'm looking for the teapot", content: "the teapot"}
    - {said: "I'll take the spatula", content: "the spatula"}
    - {said: "I'll take a look at it", content: "i'll take a look at it"}
  held_parts:
    - {said: "the knife, I'll hold it by the handle", content: "the knife"}
    - {said: "pass the bottle by its neck", content: "the bottle"}
    - {said: "take the cap off the bottle", content: "take the cap off the bottle"}
