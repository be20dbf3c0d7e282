"""Rule nothing_specific: closer to phrases that name nothing than to any object's."""
from _intent_rules import Scores, evidence, rule


def test_asks_when_the_generic_phrases_fit_best():
    ev = evidence("give me that thing over there", ["mug", "pan", "knife"])
    d = rule("nothing_specific").decide(ev, Scores.fixed({"mug": 0.3, "pan": 0.2, "knife": 0.1}, generic=0.6))
    assert d.ambiguous and d.reason == "the request names nothing specific"


def test_takes_the_one_object_left_after_exclusions():
    ev = evidence("not the hammer or the pliers, the other one", ["hammer", "pliers", "wrench"])
    d = rule("nothing_specific").decide(ev, Scores.fixed({"wrench": 0.3}, generic=0.8))
    assert d.object == "wrench" and not d.ambiguous


def test_passes_when_an_object_fits_better():
    ev = evidence("I want to cut paper", ["scissors", "knife"])
    assert rule("nothing_specific").decide(ev, Scores.fixed({"scissors": 0.8, "knife": 0.5}, generic=0.3)) is None
