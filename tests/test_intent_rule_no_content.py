"""Rule no_content: nothing said besides the carrier and exclusions."""
from _intent_rules import Scores, evidence, rule


def test_the_one_object_left_is_taken():
    ev = evidence("not the knife", ["knife", "mug"])
    d = rule("no_content").decide(ev, Scores.fixed({"mug": 0.0}))
    assert d.object == "mug" and not d.ambiguous


def test_several_left_asks_and_says_why():
    ev = evidence("not the knife", ["knife", "mug", "pan"])
    d = rule("no_content").decide(ev, Scores.fixed({"mug": 0.0, "pan": 0.0}))
    assert d.ambiguous and d.reason == "the request only rules objects out"
    d = rule("no_content").decide(evidence("pass me", ["mug", "pan"]), Scores.fixed({"mug": 0.0, "pan": 0.0}))
    assert d.ambiguous and d.reason == "the request does not say which object"


def test_passes_when_something_is_said():
    assert rule("no_content").decide(evidence("I'm thirsty", ["mug", "pan"]), Scores.fixed({"mug": 0.6})) is None
