"""Rule named_absent: a catalogue object named that is not on the table."""
from _intent_rules import Scores, evidence, rule


def test_no_object_and_the_reason_names_it():
    ev = evidence("pass me the drill", ["knife", "mug", "pan"])
    d = rule("named_absent").decide(ev, Scores.fixed({"knife": 0.6, "mug": 0.2, "pan": 0.2}))
    assert d.object is None and d.ambiguous and d.reason == "not on the table: drill"


def test_passes_when_it_is_on_the_table():
    ev = evidence("pass me the knife", ["knife", "mug", "pan"])
    assert rule("named_absent").decide(ev, Scores.fixed({"knife": 1.0})) is None
