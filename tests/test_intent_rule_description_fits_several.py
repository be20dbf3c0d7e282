"""Rule description_fits_several: nothing but a description, fitting several objects."""
from _intent_rules import Scores, evidence, rule


def test_asks_between_the_objects_described():
    ev = evidence("the one with the cap", ["bottle", "marker", "knife"])
    d = rule("description_fits_several").decide(ev, Scores.fixed({"bottle": 0.3, "marker": 0.35}))
    assert d.ambiguous and d.candidates == ("marker", "bottle")


def test_passes_when_a_use_is_said_besides():
    ev = evidence("I want to cut paper", ["scissors", "knife"])
    assert rule("description_fits_several").decide(ev, Scores.fixed({"scissors": 0.8, "knife": 0.5})) is None
