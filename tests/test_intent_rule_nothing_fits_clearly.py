"""Rule nothing_fits_clearly: the best fit is below min_score."""
from _intent_rules import Scores, evidence, rule

EV = ("I feel like doing something", ["mug", "pan", "knife"])


def test_asks_among_the_objects_within_twice_the_margin():
    d = rule("nothing_fits_clearly").decide(evidence(*EV), Scores.fixed({"mug": 0.35, "pan": 0.26, "knife": 0.1}))
    assert d.ambiguous and d.candidates == ("mug", "pan") and "fits clearly (best mug at 0.35)" in d.reason


def test_a_weak_fit_that_leads_clearly_passes():
    # lead 0.13 >= weak_fit_lead 0.12 and best 0.35 >= weak_fit_floor 0.25: not this rule's to ask
    assert rule("nothing_fits_clearly").decide(evidence(*EV), Scores.fixed({"mug": 0.35, "pan": 0.22})) is None
    # below the floor it asks, and with the weak-fit lead switched off too
    assert rule("nothing_fits_clearly").decide(evidence(*EV), Scores.fixed({"mug": 0.24, "pan": 0.05})).ambiguous
    assert rule("nothing_fits_clearly", weak_fit_lead=0.0).decide(
        evidence(*EV), Scores.fixed({"mug": 0.35, "pan": 0.22})).ambiguous


def test_passes_above_min_score():
    assert rule("nothing_fits_clearly").decide(evidence(*EV), Scores.fixed({"mug": 0.45, "pan": 0.44})) is None
