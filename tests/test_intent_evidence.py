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
        ("I want to hold the mug by the body", ["mug", "bottle", "marker"], {"mug": "body", "bottle": "body"}),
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
