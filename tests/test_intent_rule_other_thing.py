"""Rule other_thing: a thing outside the catalogue is asked for."""
from _intent_rules import Scores, evidence, rule


def test_a_pencil_is_not_the_marker():
    ev = evidence("can I have a pencil", ["marker", "mug", "knife"])
    d = rule("other_thing").decide(ev, Scores.fixed({"marker": 0.7, "mug": 0.1, "knife": 0.1}))
    assert d.object is None and "pencil" in d.reason


def test_passes_on_a_catalogue_use():
    ev = evidence("I want to write a note", ["marker", "mug", "knife"])
    assert rule("other_thing").decide(ev, Scores.fixed({"marker": 0.7})) is None
