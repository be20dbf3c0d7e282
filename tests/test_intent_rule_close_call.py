"""Rule close_call: the top objects within the margin and no cue settles it."""
from _intent_rules import Scores, evidence, rule


def test_asks_between_the_close_objects():
    ev = evidence("I need to sort this out", ["wrench", "pliers", "mug"])
    d = rule("close_call").decide(ev, Scores.fixed({"wrench": 0.55, "pliers": 0.5, "mug": 0.1}))
    assert d.ambiguous and d.candidates == ("wrench", "pliers")


def test_lexical_cues_that_all_point_at_the_leader_settle_it():
    # "hair": a word of the hairbrush's phrases, not the toothbrush's
    ev = evidence("I need to brush my hair", ["hairbrush", "toothbrush", "mug"])
    sc = Scores.fixed({"hairbrush": 0.60, "toothbrush": 0.55, "mug": 0.1})
    assert rule("close_call").decide(ev, sc) is None
    assert rule("close_call", cue_agreement=False).decide(ev, sc).ambiguous


def test_passes_on_a_clear_lead():
    ev = evidence("I need to sort this out", ["wrench", "pliers"])
    assert rule("close_call").decide(ev, Scores.fixed({"wrench": 0.7, "pliers": 0.5})) is None
