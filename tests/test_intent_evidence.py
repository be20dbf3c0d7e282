"""The model-free analysis stages of a request, each on plain text (catalogue lexicon, no sentence model)."""
import pytest

from pipeline.intent.evidence import (
    analyse,
    clean_stage,
    content_stage,
    correction_stage,
    description_stage,
    exclusion_stage,
    hand_stage,
    held_part_stage,
    mention_stage,
    verb_stage,
)
from pipeline.intent.lexicon import lexicon_for


@pytest.fixture(scope="module")
def lex():
    return lexicon_for()


@pytest.mark.parametrize(
    "said, positive, corrected",
    [
        ("the hammer, no wait, the wrench", "the wrench", ("the hammer",)),
        ("the knife no the scissors", "the scissors", ("the knife",)),
        # corrected to a name, then went on talking: the name is wanted with the rest
        ("the scissors, no, the knife, sorry, I'm cutting cheese", "the knife i'm cutting cheese", ("the scissors",)),
        # only the part held was corrected: the name stands
        ("the wrench by the handle, or, um, actually I'll take it by the head", "wrench i'll take it by the head", ()),
        ("pass me the mug", "pass me the mug", ()),
    ],
)
def test_correction_stage(lex, said, positive, corrected):
    c = correction_stage(clean_stage(said), lex)
    assert (c.positive, c.corrected) == (positive, corrected)


@pytest.mark.parametrize(
    "said, hand, stated",
    [
        ("the mug to my left hand", "left", True),
        ("in my right hand please, the drill", "right", True),
        ("the drill right now", "right", False),  # a bare 'right' is not a hand
        ("pass me the pan", "right", False),
    ],
)
def test_hand_stage(said, hand, stated):
    assert hand_stage(clean_stage(said), "right") == (hand, stated)


def test_hand_stage_default_is_the_callers():
    assert hand_stage(clean_stage("pass me the pan"), "left") == ("left", False)


@pytest.mark.parametrize(
    "said, scene, excluded",
    [
        ("not the knife, the scissors", ["knife", "scissors", "mug"], ("knife",)),
        ("not the hammer or the pliers, the other one", ["hammer", "pliers", "wrench"], ("hammer", "pliers")),
        ("the cup, sorry, the mug", ["mug", "bottle", "pan"], ()),  # a name said again is not ruled out
        ("the one that isn't sharp", ["knife", "scissors", "mug"], ("knife", "scissors")),  # by the parts' words
        ("the pliers won't do, something else", ["pliers", "wrench", "hammer"], ("pliers",)),
        ("not the drill", ["knife", "scissors", "mug"], ()),  # not on the table: nothing to rule out
    ],
)
def test_exclusion_stage(lex, said, scene, excluded):
    assert exclusion_stage(clean_stage(said), scene, lex) == excluded


def test_exclusion_stage_asks_the_judge_only_for_descriptions_the_lexicon_cannot_settle(lex):
    asked = []

    def judge(text, objects):
        asked.append((text, tuple(objects)))
        return ["mug"]

    scene = ["hammer", "pliers", "mug"]
    # the parts' words settle "nails" (the hammer's head): no judge asked
    assert exclusion_stage(clean_stage("not the one you bang nails in with"), scene, lex, judge) == ("hammer",)
    assert asked == []
    assert exclusion_stage(clean_stage("not the one for drinking coffee"), scene, lex, judge) == ("mug",)
    assert asked == [("drinking coffee", ("hammer", "pliers", "mug"))]
    assert exclusion_stage(clean_stage("not the one for drinking coffee"), scene, lex) == ()  # no judge: nothing


@pytest.mark.parametrize(
    "said, scene, named, direct, absent",
    [
        ("pass me the spanner", ["wrench", "pliers", "hammer"], ("wrench",), {"wrench"}, ()),
        ("stir the onions in the pan", ["spatula", "pan", "knife"], (), set(), ()),  # a place, not a request
        ("I've got the pan, pass the spatula", ["spatula", "pan", "knife"], ("spatula",), {"spatula"}, ()),
        # "brush" is the hairbrush's synonym and the head noun of "tooth brush"
        ("the brush", ["toothbrush", "hairbrush", "mug"], ("hairbrush", "toothbrush"), {"hairbrush"}, ()),
        ("the drill please", ["knife", "mug", "pan"], (), {"drill"}, ("drill",)),
        ("I need to drill a hole", ["drill", "mug", "pan"], (), set(), ()),  # a verb, not the name
    ],
)
def test_mention_stage(lex, said, scene, named, direct, absent):
    m = mention_stage(clean_stage(said), lex, scene, scene)
    assert (m.named, set(m.direct), m.absent) == (named, direct, absent)


@pytest.mark.parametrize(
    "said, content",
    [
        ("can you pass me the thing I cut paper with", "the thing i cut paper with"),
        ("I want to hold the mug by the body", "hold the mug"),
        ("stir the onions in the pan", "stir the onions in"),
        ("please could you give me the drill", "the drill"),
    ],
)
def test_content_stage(lex, said, content):
    c = clean_stage(said)
    assert content_stage(c, mention_stage(c, lex, ["mug", "pan", "drill"], ["mug", "pan", "drill"])) == content


@pytest.mark.parametrize(
    "content, scene, described, only, unverifiable, other",
    [
        ("the one with the cap", ["bottle", "marker", "knife"], ("bottle", "marker"), True, False, None),
        ("the one with finger loops", ["scissors", "knife", "mug"], ("scissors",), True, False, None),
        ("the plastic one", ["knife", "hammer", "pan"], (), True, True, None),
        ("a pencil", ["marker", "mug", "knife"], (), False, False, "pencil"),
        ("cut paper", ["scissors", "knife", "mug"], (), False, False, None),
    ],
)
def test_description_stage(lex, content, scene, described, only, unverifiable, other):
    c = clean_stage(content)
    d = description_stage(content, scene, lex, mention_stage(c, lex, scene, scene))
    assert (d.described, d.only_described, d.unverifiable, d.other_thing) == (described, only, unverifiable, other)


@pytest.mark.parametrize(
    "content, scene, core, verb, workpiece, bare, serving",
    [
        ("cut paper", ["scissors", "knife", "mug"], "cut paper", "cut", "paper", None, ("scissors", "knife")),
        ("cook", ["pan", "spatula", "mug"], "cook", "cook", "", "cook", ("pan", "spatula")),
        ("something to fix this with", ["wrench", "screwdriver", "mug"], "fix this with", "fix", "", "fix", None),
        ("the thing i cut paper with", ["scissors", "knife", "mug"], "cut paper with", "cut", "paper with", None,
         ("scissors", "knife")),
        ("loosen this for me", ["wrench", "mug", "pan"], "loosen this for me", "loosen", "", "loosen", None),
    ],
)
def test_verb_stage(lex, content, scene, core, verb, workpiece, bare, serving):
    from pipeline.intent.evidence import Description

    v = verb_stage(content, Description(), scene, lex)
    assert (v.core, v.verb, v.workpiece, v.bare) == (core, verb, workpiece, bare)
    if serving is not None:
        assert v.serving == serving
    assert set(v.use_verb) <= set(v.serving)


def test_verb_stage_switches(lex):
    from pipeline.intent.evidence import Description

    v = verb_stage("cook", Description(), ["pan", "spatula"], lex, activity_test=False)
    assert v.bare is None
    v = verb_stage("cut paper", Description(), ["scissors", "knife"], lex, workpiece_test=False)
    assert v.workpiece == ""


@pytest.mark.parametrize(
    "said, scene, parts",
    [
        # the marker has no part called body, but its barrel is "the body of the pen"
        ("I want to hold the mug by the body", ["mug", "bottle", "marker"],
         {"mug": "body", "bottle": "body", "marker": "barrel"}),
        # a word of one part's description names that part
        ("the bulb's gone, I'll hold it by the tube with the switch on", ["flashlight", "mug"], {"flashlight": "barrel"}),
        ("give me the knife, but I take it from the blade", ["knife", "mug"], {"knife": "blade"}),
        ("the knife, I'll hold the handle", ["knife", "mug", "pan"], {"knife": "handle", "mug": "handle", "pan": "handle"}),
        ("pass me the knife", ["knife", "mug", "pan"], {}),
    ],
)
def test_held_part_stage(lex, said, scene, parts):
    assert held_part_stage(clean_stage(said), lex, scene) == parts


def test_analyse_fills_one_record(lex):
    ev = analyse("not the knife, the one with finger loops to my left hand", ("knife", "scissors", "mug"), lex)
    assert ev.excluded == ("knife",) and ev.hand == "left" and ev.hand_stated
    assert ev.described == ("scissors",) and ev.open_ids == ("scissors",) and not ev.named


# ---------------------------------------------------------------- things outside the catalogue
@pytest.mark.parametrize(
    "said, scene, thing",
    [
        # in the list of other things, with a clause after the request
        ("Pass me the teapot, would you.", ["mug", "bottle", "pan"], "teapot"),
        ("Pass me the tin opener, I'm doing beans on toast.", ["knife", "scissors", "pan"], "tin opener"),
        ("Chuck us the lighter, I'm doing the birthday candles.", ["flashlight", "marker", "mug"], "lighter"),
        ("Hand me the comb, would ya?", ["hairbrush", "toothbrush", "scissors"], "comb"),
        # a word the catalogue does not know at all
        ("can you pass me the spork please", ["knife", "spatula", "mug"], "spork"),
        ("I need the big gravy boat, thanks", ["mug", "pan", "bottle"], "big gravy boat"),
    ],
)
def test_a_thing_asked_for_that_is_no_catalogue_object(lex, said, scene, thing):
    assert analyse(said, scene, lex).description.other_thing == thing


@pytest.mark.parametrize(
    "said, scene",
    [
        ("pass me the spanner, would you", ["wrench", "pliers"]),  # a synonym
        ("hand me the other one", ["wrench", "pliers"]),  # pointing, not naming
        ("give me the sharp one", ["knife", "mug"]),  # a look
        ("pass me the one on the end", ["knife", "mug"]),
        # said first, the thing is what the rest acts on, not what is asked for
        ("the bread, I want it sliced", ["knife", "mug"]),
        ("give me the handle end", ["knife", "mug"]),  # a part
    ],
)
def test_known_words_and_workpieces_are_not_unknown_things(lex, said, scene):
    assert analyse(said, scene, lex).description.other_thing is None


# ---------------------------------------------------------------- corrections and rejections
@pytest.mark.parametrize(
    "said, scene, excluded, named",
    [
        # taken back, then a reason: the object named in the reason is still ruled out
        ("Pass me the pliers, I'll just... actually no, wait, that's a big nut, the pliers will only chew up "
         "the corners, I need the proper thing that fits right over it.", ["pliers", "wrench", "screwdriver"],
         ("pliers",), ()),
        ("Give me the mug... no, wait, we're walking to school, she can't carry a mug, she needs something "
         "she can fill up.", ["mug", "bottle", "hairbrush"], ("mug",), ()),
        # named, negated, then a reason: its last mention is the negation
        ("Hand me the... hang on... the drill, no, no, not the drill, it's only a little picture hook.",
         ["drill", "hammer", "marker"], ("drill",), ()),
        # rejected after it is named
        ("I want something to undo it by hand, the drill would be total overkill for that.",
         ["screwdriver", "drill"], ("drill",), ()),
        # a correction to a name said again keeps it; so does a name said again after its negation
        ("the cup, sorry, the mug", ["mug", "bottle"], (), ("mug",)),
        ("not the small knife, the big knife", ["knife", "scissors"], (), ("knife",)),
        # the correction was only about the part held
        ("Give me my mug... hold on, let me take it round the body, not by the handle, my hands are frozen.",
         ["mug", "bottle", "wrench"], (), ("mug",)),
        # "no" between pauses, and an apology that corrects nothing
        ("Hand me the hairbrush, no, toothbrush, sorry, I'm not awake yet.", ["hairbrush", "toothbrush", "spatula"],
         ("hairbrush",), ("toothbrush",)),
        # "don't actually chuck it" is not a correction of the flathead
        ("Chuck me the flathead... well, don't actually chuck it, just pop it in my right hand.",
         ["screwdriver", "hammer", "wrench"], (), ("screwdriver",)),
    ],
)
def test_corrections_rule_out_what_is_taken_back(lex, said, scene, excluded, named):
    ev = analyse(said, scene, lex)
    assert (ev.excluded, ev.named) == (excluded, named)


def test_the_name_ruled_out_is_left_out_of_the_text_that_is_matched(lex):
    ev = analyse("the drill, no, no, not the drill, it's only a little picture hook", ["drill", "hammer"], lex)
    assert ev.content == "it's only a little picture hook"


# ---------------------------------------------------------------- the verb and late requests
@pytest.mark.parametrize(
    "said, verb",
    [("the wrench", ""), ("that's a big nut", ""), ("it's only a picture hook", ""), ("cut the bread", "cut"),
     ("I need to tighten this", "tighten")],
)
def test_a_determiner_or_a_subject_is_not_the_verb(lex, said, verb):
    assert analyse(said, ["wrench", "knife"], lex).verb.verb == verb


def test_a_description_after_the_situation_is_read_from_the_request_to_hand_over(lex):
    ev = analyse("The bulb's blown in the shed, so give me the one with the lens and the reflector at one end, "
                 "I'll hold it by the tube with the switch on.", ["flashlight", "marker", "hammer"], lex)
    assert ev.described == ("flashlight",) and ev.held_parts == {"flashlight": "barrel"}
    assert "tube" not in ev.content  # how it will be held is not what is wanted


def test_a_thing_said_by_its_shape_is_described_by_its_parts(lex):
    ev = analyse("The metal tube with the glass in front and a button, give me that.",
                 ["screwdriver", "marker", "flashlight"], lex)
    assert ev.described == ("flashlight",)


@pytest.mark.parametrize(
    "said, scene, obj",
    [
        # learners' words and trade words for catalogue objects
        ("Give me the fry pot, please.", ["pan", "spatula", "bottle"], "pan"),
        ("Give me the key for the nuts, the English key.", ["wrench", "screwdriver", "drill"], "wrench"),
        ("Pass me the dental brush.", ["toothbrush", "hairbrush", "marker"], "toothbrush"),
        ("Could you pass my denture brush", ["hairbrush", "toothbrush", "spatula"], "toothbrush"),
        ("Not the pliers, they keep slipping off, give me the adjustable.", ["pliers", "wrench", "screwdriver"], "wrench"),
        ("Pass me the cordless, the battery's charged up now", ["drill", "hammer", "pliers"], "drill"),
        ("chuck us the pozi", ["screwdriver", "hammer"], "screwdriver"),
        ("pass me the needle nose", ["pliers", "scissors"], "pliers"),
    ],
)
def test_everyday_and_trade_names_name_catalogue_objects(lex, said, scene, obj):
    assert analyse(said, scene, lex).named == (obj,)


@pytest.mark.parametrize(
    "said, scene, excluded, named",
    [
        # a negated pronoun points back at the thing named before it
        ("The scissors for this wire... oh no, not those, they'll be ruined, the pliers.",
         ["scissors", "pliers", "bottle"], ("scissors",), ("pliers",)),
        ("the knife, no, not that one, the scissors", ["knife", "scissors"], ("knife",), ("scissors",)),
        # an apology after the marker corrects nothing
        ("Uh, give me the, the screw... screwdriver, sorry, my English.", ["screwdriver", "drill", "marker"],
         (), ("screwdriver",)),
        # a shared head noun in the negation ("brush") does not rule out the brush asked for
        ("The brush for the hair, not the brush for the teeth.", ["toothbrush", "hairbrush", "bottle"],
         (), ("hairbrush", "toothbrush")),
    ],
)
def test_what_a_negation_or_an_apology_refers_to(lex, said, scene, excluded, named):
    ev = analyse(said, scene, lex)
    assert (ev.excluded, ev.named) == (excluded, named)


@pytest.mark.parametrize(
    "said, scene",
    [
        ("Give me the screw puller.", ["screwdriver", "pliers", "hammer"]),  # a name made of a use word
        ("pass me the nail banger", ["hammer", "pliers"]),  # a doer of a use verb
        # statements about other things, not requests for them (plurals included)
        ("These cooking apples for the crumble still have their skins and cores in, and I need them peeled.",
         ["knife", "pan", "mug"]),
        ("The wall plugs for the curtain rail need holes in the brick first.", ["drill", "hammer", "screwdriver"]),
    ],
)
def test_made_up_names_and_statements_are_left_to_the_uses(lex, said, scene):
    assert analyse(said, scene, lex).description.other_thing is None


def test_one_of_several_things_is_not_a_description(lex):
    ev = analyse("One of the little links on my glasses chain has come open and I want to squeeze it shut.",
                 ["wrench", "pliers", "knife"], lex)
    assert ev.described == ()


@pytest.mark.parametrize(
    "text, obj, part",
    [
        ("i'm holding the nail with my left give me something", "hammer", None),  # a workpiece held, not a part
        ("i'll hold it by the tube with the switch on", "flashlight", "barrel"),
        ("hold it by the loop", "mug", "handle"),
        ("i'll hold it by the claw", "hammer", "head"),
        ("by the handle please", "hammer", "handle"),
    ],
)
def test_a_part_held_is_read_from_its_name_or_a_word_of_its_description(lex, text, obj, part):
    assert lex.part_mention(obj, text) == part


@pytest.mark.parametrize(
    "said, scene, described",
    [
        # three words of look and feel before "one"
        ("the smooth round ceramic one with a loop on the side", ["mug", "bottle", "knife"], ("mug",)),
        ("the round cast iron thing you cook on", ["pan", "knife", "mug"], ("pan",)),
        # but not a phrase that only happens to end on "thing"
        ("The bit in this thing's worn out and I need to put a new one in.", ["drill", "hammer"], ()),
    ],
)
def test_descriptions_by_several_words_of_look(lex, said, scene, described):
    assert analyse(said, scene, lex).described == described


def test_a_child_calling_a_parent_before_the_request(lex):
    assert analyse("mum can I have my sippy cup", ["mug", "bottle"], lex).description.other_thing == "sippy cup"
