"""Rule several_named: a name several objects fit ("brush")."""
from _intent_rules import Scores, evidence, rule

SCENE = ["toothbrush", "hairbrush", "mug"]


def test_a_shared_name_with_nothing_else_said_asks():
    ev = evidence("the brush", SCENE)
    d = rule("several_named").decide(ev, Scores.fixed({"toothbrush": 0.5, "hairbrush": 0.5, "mug": 0.1}))
    assert d.ambiguous and set(d.candidates) == {"toothbrush", "hairbrush"} and "fit the name" in d.reason


def test_what_is_said_besides_the_name_decides_for_the_object_named_outright():
    ev = evidence("the brush for my hair", SCENE)
    sc = Scores.fixed({"toothbrush": 0.5, "hairbrush": 0.5, "mug": 0.1},
                      besides={"hairbrush": (0.7, -1), "toothbrush": (0.3, -1)})
    d = rule("several_named").decide(ev, sc)
    assert d.object == "hairbrush" and not d.ambiguous


def test_a_gap_below_the_margin_still_asks():
    ev = evidence("the brush for my hair", SCENE)
    sc = Scores.fixed({"toothbrush": 0.5, "hairbrush": 0.5}, besides={"hairbrush": (0.55, -1), "toothbrush": (0.5, -1)})
    assert rule("several_named").decide(ev, sc).ambiguous


def test_passes_with_one_name():
    assert rule("several_named").decide(evidence("the mug", SCENE), Scores.fixed({"mug": 1.0})) is None
