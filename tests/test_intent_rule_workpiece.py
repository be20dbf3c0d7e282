"""Rule workpiece: a close call on a shared verb, decided by what it acts on."""
from _intent_rules import Scores, evidence, rule

EV = ("cut my fringe", ["knife", "scissors", "mug"])


def test_the_clearly_better_workpiece_decides():
    sc = Scores.fixed({"knife": 0.62, "scissors": 0.6, "mug": 0.1},
                      workpiece_fit={"knife": 0.3, "scissors": 0.7, "mug": 0.0})
    d = rule("workpiece").decide(evidence(*EV), sc)
    assert d.object == "scissors" and not d.ambiguous


def test_passes_when_the_workpieces_do_not_separate_or_fit_too_little():
    r = rule("workpiece")
    close = {"knife": 0.62, "scissors": 0.6, "mug": 0.1}
    assert r.decide(evidence(*EV), Scores.fixed(close, workpiece_fit={"knife": 0.6, "scissors": 0.65})) is None
    assert r.decide(evidence(*EV), Scores.fixed(close, workpiece_fit={"knife": 0.1, "scissors": 0.45})) is None
    assert r.decide(evidence(*EV), Scores.fixed(close, workpiece_fit=None)) is None


def test_passes_when_not_a_close_call():
    sc = Scores.fixed({"knife": 0.8, "scissors": 0.6}, workpiece_fit={"knife": 0.3, "scissors": 0.7})
    assert rule("workpiece").decide(evidence(*EV), sc) is None
