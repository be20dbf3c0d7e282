"""Rule nothing_open: every object on the table was ruled out."""
from _intent_rules import Scores, evidence, rule


def test_everything_ruled_out_gives_no_object():
    ev = evidence("not the knife, not the mug", ["knife", "mug"])
    d = rule("nothing_open").decide(ev, Scores.fixed({}))
    assert d is not None and d.object is None and "ruled out" in d.reason


def test_passes_while_something_is_left():
    ev = evidence("not the knife", ["knife", "mug"])
    assert rule("nothing_open").decide(ev, Scores.fixed({"mug": 0.3})) is None
