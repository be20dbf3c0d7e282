"""Rule verb_doubt: a verb that opens another object's phrases may make it ask, never decide."""
from _intent_rules import Scores, evidence, rule

EV = ("grab this small part", ["pliers", "wrench", "mug"])


def test_asks_when_the_phrase_verb_lifts_another_object_to_the_lead():
    sc = Scores.fixed({"wrench": 0.6, "pliers": 0.45, "mug": 0.1}, doubt={"wrench": 0.6, "pliers": 0.65, "mug": 0.1})
    d = rule("verb_doubt").decide(evidence(*EV), sc)
    assert d.ambiguous and d.object == "wrench" and set(d.candidates) == {"wrench", "pliers"}


def test_passes_when_the_lift_leaves_the_leader_clear():
    sc = Scores.fixed({"wrench": 0.8, "pliers": 0.45, "mug": 0.1}, doubt={"wrench": 0.8, "pliers": 0.65, "mug": 0.1})
    assert rule("verb_doubt").decide(evidence(*EV), sc) is None
    assert rule("verb_doubt").decide(evidence(*EV), Scores.fixed({"wrench": 0.6, "pliers": 0.45})) is None
