"""Rule bare_activity: only an activity that several scene objects serve."""
from _intent_rules import Scores, evidence, rule


def test_cook_beside_a_pan_and_a_spatula_asks_whatever_the_scores():
    ev = evidence("I want to cook", ["pan", "spatula", "mug"])
    d = rule("bare_activity").decide(ev, Scores.fixed({"pan": 0.9, "spatula": 0.3, "mug": 0.1}))
    assert d.ambiguous and d.candidates == ("pan", "spatula") and "activity (cook)" in d.reason


def test_passes_when_one_object_serves_it_or_a_workpiece_is_said():
    r = rule("bare_activity")
    assert r.decide(evidence("I want to cook", ["pan", "mug", "knife"]), Scores.fixed({"pan": 0.9, "mug": 0.1})) is None
    assert r.decide(evidence("I want to cook an omelette", ["pan", "spatula"]),
                    Scores.fixed({"pan": 0.9, "spatula": 0.3})) is None


def test_switched_off_by_the_activity_test():
    from pipeline.intent.evidence import analyse
    from pipeline.intent.lexicon import lexicon_for

    ev = analyse("I want to cook", ["pan", "spatula", "mug"], lexicon_for(), activity_test=False)
    assert rule("bare_activity").decide(ev, Scores.fixed({"pan": 0.9, "spatula": 0.3})) is None
