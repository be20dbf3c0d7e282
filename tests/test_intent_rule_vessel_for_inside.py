"""Rule vessel_for_inside: no clear fit, something things go in, one vessel on the table."""
from _intent_rules import Scores, evidence, rule


def test_the_vessel_is_taken():
    ev = evidence("the thing the eggs go in", ["pan", "spatula", "knife"])
    d = rule("vessel_for_inside").decide(ev, Scores.fixed({"spatula": 0.45, "pan": 0.42, "knife": 0.2}))
    assert d.object == "pan" and not d.ambiguous and d.ranked[0] == "pan"


def test_passes_on_a_clear_fit_or_without_inside():
    r = rule("vessel_for_inside")
    ev = evidence("the thing the eggs go in", ["pan", "spatula", "knife"])
    assert r.decide(ev, Scores.fixed({"spatula": 0.8, "pan": 0.4, "knife": 0.2})) is None
    ev = evidence("flip the eggs", ["pan", "spatula", "knife"])
    assert r.decide(ev, Scores.fixed({"spatula": 0.45, "pan": 0.42, "knife": 0.2})) is None
