# The Intent-Handover user study (Sec. IV-V of the paper) as the harness runs it.
# `handover study init DIR` copies this file into a study folder with its SHA-256;
# the design and every session read that copy, never this one. Copy and edit it for a
# study of your own: a typo is refused with the file and field named.
schema: handover.study.v1
name: intent-handover
title: Intent-aware robot-to-human handover (within-subjects ablation study)

# The four conditions of Table I: which grasp-selection criteria are on, and what the
# grasp stage picks among the remaining candidates once avoidance is off (`policy`:
# quality = the sampler's ranking, random = seeded, first = input order).
# `hand_prior`: the part the receiving hand is predicted on. Without usage-region
# awareness the hand predictor is not told the usage either (the paper's Text2HOI is
# conditioned on the intent's usage clause), so it predicts the hand on a seeded part
# of the object (`object`); with it, on the part the intent names (`intent`).
conditions:
  - {name: FS, label: Full strategy, region_awareness: true, collision_avoidance: true, policy: quality, hand_prior: intent}
  - {name: A1, label: Without usage-region awareness, region_awareness: false, collision_avoidance: true, policy: quality, hand_prior: object}
  - {name: A2, label: Without hand-gripper collision avoidance, region_awareness: true, collision_avoidance: false, policy: quality, hand_prior: intent}
  - {name: A3, label: Without either, region_awareness: false, collision_avoidance: false, policy: quality, hand_prior: object}

trials_per_condition: 5          # five handovers per block, one block per condition
objects: all                     # every object of the catalogue (protocols/objects/), or a list of ids
objects_per_scene: 3             # three objects on the table at a time
slots: [left, centre, right]     # object slots of the lab file the objects stand in
lab: lab.yaml                    # relative to this file, or absolute

# Condition order: a Williams balanced Latin square dealt by enrolment in shuffled
# blocks (`williams`), or a random order per participant (`random`, what the paper did).
ordering: williams

# Pairs that a request can confuse; scenes put the target's partner on the table in
# about `confusable_share` of its trials, so that clarifications happen.
confusable_pairs:
  - [knife, scissors]
  - [mug, bottle]
  - [screwdriver, wrench]
  - [hairbrush, toothbrush]
  - [pan, spatula]
confusable_share: 0.5

# After each block, in this order (files in protocols/questionnaires/, or paths).
questionnaires:
  after_each_block: [mdmt_v2, perceived_safety, interaction_comfort]
  item_order: shuffled         # shuffled (seeded per participant and block, logged) or fixed

consent:
  text: |
    You are invited to take part in a study of how a robot arm hands objects to people.
    A UR5e robot with a two-finger gripper will hand you 20 everyday objects, one at a
    time, after you ask for them. After every five handovers you will answer short
    questionnaires about the robot. The session takes about 45 minutes. The robot moves
    slowly and stops if anything comes too close; the experimenter can stop it at any
    time. You may stop at any time without giving a reason, and you may ask for your data
    to be withdrawn. Your answers are stored under a pseudonymous ID; your demographic
    answers are stored apart from the trial data.
  statements:
    - I have read and understood the information above.
    - I agree to take part and to the recording of my requests and answers.

demographics:
  - {id: age, label: Age in years, type: integer, min: 18, max: 99}
  - {id: gender, label: Gender, type: choice, choices: [female, male, non-binary, prefer not to say]}
  - {id: handedness, label: Dominant hand, type: choice, choices: [left, right, ambidextrous]}
  - {id: robot_experience, label: "How often have you worked with robots?", type: choice,
     choices: [never, a few times, monthly, weekly or more]}

analysis:
  plan: plans/paper.yaml         # relative to the shipped protocols/ folder, or a path

# Backends a session uses unless the command line says otherwise.
backends:
  robot: sim                     # sim | ur5e
  speech: typed                  # typed | pocketsphinx | whisper
  receiver: simulated            # simulated | camera | replay
  grounder: embedded             # embedded | llm
