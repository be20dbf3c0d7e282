"""Rule one_named: exactly one object on the table is named."""
from _intent_rules import Scores, evidence, rule


def test_the_named_object_is_taken_whatever_the_scores():
    ev = evidence("pass me the spanner", ["wrench", "pliers", "hammer"])
    d = rule("one_named").decide(ev, Scores.fixed({"wrench": 0.1, "pliers": 0.9, "hammer": 0.2}))
    assert d.object == "wrench" and not d.ambiguous and d.confidence == 0.97


def test_passes_when_nothing_or_several_are_named():
    r = rule("one_named")
    assert r.decide(evidence("I want to cut paper", ["scissors", "knife"]), Scores.fixed({"scissors": 1, "knife": 0})) is None
    assert r.decide(evidence("the brush", ["toothbrush", "hairbrush"]), Scores.fixed({"toothbrush": 1, "hairbrush": 1})) is None
