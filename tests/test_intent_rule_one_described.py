"""Rule one_described: a description by parts fits one object."""
from _intent_rules import Scores, evidence, rule


def test_a_description_that_fits_one_object_decides():
    ev = evidence("the one with finger loops", ["scissors", "knife", "mug"])
    d = rule("one_described").decide(ev, Scores.fixed({"scissors": 0.2}))
    assert d.object == "scissors" and not d.ambiguous


def test_passes_when_it_fits_several():
    ev = evidence("the one with the cap", ["bottle", "marker", "knife"])
    assert rule("one_described").decide(ev, Scores.fixed({"bottle": 0.3, "marker": 0.3})) is None
