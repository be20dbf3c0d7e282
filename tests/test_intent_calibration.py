"""The calibrated answer-or-ask decision: features, the file it is read from, and how it overrules the rules."""
import json

import numpy as np
import pytest
from _intent_rules import Scores, evidence

from pipeline.intent.calibration import FEATURES, SCHEMA, Calibration, calibration_from_json, features, load_calibration
from pipeline.intent.grounding import calibrated_decision
from pipeline.intent.rules import Decision
from protocols.loading import ProtocolError


def _cal(weights: dict[str, float], intercept: float = 0.0, threshold: float = 0.5) -> Calibration:
    n = len(FEATURES)
    coef = np.zeros(n)
    for k, w in weights.items():
        coef[FEATURES.index(k)] = w
    return Calibration(FEATURES, np.zeros(n), np.ones(n), coef, intercept, threshold)


def test_features_of_a_close_call():
    ev = evidence("I need to sort this out", ["wrench", "pliers", "mug"])
    sc = Scores.fixed({"wrench": 0.62, "pliers": 0.6, "mug": 0.1})
    d = Decision("wrench", ambiguous=True, candidates=("wrench", "pliers"), rule="close_call")
    x = dict(zip(FEATURES, features(ev, sc, d)))
    assert x["rule:close_call"] == 1.0 and sum(v for k, v in x.items() if k.startswith("rule:")) == 1.0
    assert x["rules_ask"] == 1.0 and x["top"] == pytest.approx(0.62) and x["margin"] == pytest.approx(0.02)
    assert x["n_open"] == 3 and x["n_named"] == 0


def test_a_confident_model_answers_a_close_call_and_an_unsure_one_asks_about_a_clear_one():
    ev = evidence("I need to sort this out", ["wrench", "pliers", "mug"])
    sc = Scores.fixed({"wrench": 0.62, "pliers": 0.6, "mug": 0.1})
    asked = Decision("wrench", ambiguous=True, candidates=("wrench", "pliers"), reason="close", rule="close_call")
    d = calibrated_decision(_cal({"top": 10.0}), ev, sc, asked, 0.1)  # p = sigmoid(6.2)
    assert not d.ambiguous and d.object == "wrench" and d.rule == "calibrated" and d.confidence > 0.99
    answered = Decision("wrench", confidence=0.6, rule="leader")
    d = calibrated_decision(_cal({"top": -10.0}), ev, sc, answered, 0.1)
    assert d.ambiguous and d.candidates == ("wrench", "pliers") and "not sure enough" in d.reason
    d = calibrated_decision(_cal({"top": 10.0}), ev, sc, answered, 0.1)  # agrees: the rule's name stays
    assert not d.ambiguous and d.rule == "leader" and "calibrated p=" in d.note


def test_no_object_stays_no_object():
    ev = evidence("pass me the drill", ["knife", "mug", "pan"])
    d = Decision(None, ambiguous=True, reason="not on the table: drill", rule="named_absent")
    assert calibrated_decision(_cal({}, intercept=50.0), ev, Scores.fixed({"knife": 0.5}), d, 0.1) == d


def _good() -> dict:
    n = len(FEATURES)
    return {"schema": SCHEMA, "features": list(FEATURES), "mean": [0.0] * n, "scale": [1.0] * n,
            "coef": [0.0] * n, "intercept": 0.0, "threshold": 0.8}


@pytest.mark.parametrize(
    "change, message",
    [
        ({"schema": "v0"}, r"schema: expected"),
        ({"features": ["top"]}, r"features: fitted for other features"),
        ({"coef": [0.0]}, r"coef: expected \d+ finite numbers"),
        ({"scale": [0.0] * len(FEATURES)}, r"scale: every entry must be positive"),
        ({"threshold": 1.5}, r"threshold: 1.5 is not a probability"),
        ({"intercept": "x"}, r"intercept: expected a number"),
    ],
)
def test_a_bad_calibration_file_names_the_field(change, message):
    with pytest.raises(ProtocolError, match=rf"cal.json: {message}"):
        calibration_from_json({**_good(), **change}, "cal.json")


def test_a_file_round_trips(tmp_path):
    p = tmp_path / "cal.json"
    p.write_text(json.dumps(_good()))
    cal = load_calibration(p)
    assert cal.threshold == 0.8 and cal.to_json()["features"] == list(FEATURES)
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ProtocolError, match=r"bad.json: line 1, column 2: invalid JSON"):
        load_calibration(tmp_path / "bad.json")


def test_a_rule_the_model_was_not_fitted_for_stands():
    ev = evidence("pass me the spanner", ["wrench", "pliers", "hammer"])
    d = Decision("wrench", confidence=0.97, rule="one_named")
    n = len(FEATURES)
    cal = Calibration(FEATURES, np.zeros(n), np.ones(n), np.zeros(n), -50.0, 0.5, rules=("leader", "close_call"))
    assert calibrated_decision(cal, ev, Scores.fixed({"wrench": 1.0}), d, 0.1) == d
    with pytest.raises(ProtocolError, match=r"cal.json: rules: unknown rule\(s\) guess"):
        calibration_from_json({**_good(), "rules": ["leader", "guess"]}, "cal.json")
