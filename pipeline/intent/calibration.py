"""A calibrated answer-or-ask decision over the evidence of a request.

The decision rules (`pipeline.intent.rules`) pick a best guess and say whether to ask.
For the decisions of the rules it is fitted for (`Calibration.rules`: those that rest
on the similarity scores), a logistic model over features of the evidence and the scores (the rule that decided,
the leader's similarity and margins, mentions, descriptions, the verb) gives the
probability that the best guess is what the participant wants; the grounder answers
when it reaches the threshold and asks otherwise. Its coefficients and threshold are
fitted by `benchmarks/calibrate_intent.py` (cross-validated across request sets grouped
by author) and shipped as `protocols/objects/language/calibration.json`; whether the
grounder uses it is `EmbeddedConfig.calibrated`.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from pipeline.intent.evidence import RequestEvidence
from pipeline.intent.rules import RULE_NAMES, Decision, Scores
from protocols import protocol_path
from protocols.loading import ProtocolError

CALIBRATION_PATH = protocol_path("objects", "language", "calibration.json")
SCHEMA = "handover.intent-calibration.v1"

#: Feature names, in the order of `features()`.
FEATURES: tuple[str, ...] = (
    *(f"rule:{r}" for r in RULE_NAMES),
    "rules_ask", "no_object", "top", "second", "margin", "doubt_margin", "generic_gap", "own_gap",
    "workpiece_margin", "besides_gap", "n_open", "n_named", "n_described", "n_excluded", "n_serving",
    "leader_serves", "leader_use_verb", "bare", "corrected", "part_said", "n_words",
)


def features(ev: RequestEvidence, sc: Scores, d: Decision) -> np.ndarray:
    """(len(FEATURES),) float: what the answer-or-ask model reads for one request."""
    x = np.zeros(len(FEATURES))
    x[RULE_NAMES.index(d.rule)] = 1.0
    k = len(RULE_NAMES)
    ranked = list(d.ranked if d.ranked is not None else sc.ranked)
    guess = d.object if d.object is not None else (ranked[0] if ranked else None)
    s = [sc.scores[o][0] for o in ranked]
    top = sc.scores[guess][0] if guess in sc.scores else (s[0] if s else 0.0)
    others = [v for o, v in zip(ranked, s) if o != guess]
    second = max(others) if others else 0.0
    db = [sc.doubt[o][0] for o in ranked if o != guess]
    d_self = sc.doubt[guess][0] if guess in sc.doubt else top
    wf = sc.workpiece_fit
    wm = 0.0
    if wf and guess in wf:
        rest = [v for o, v in wf.items() if o != guess]
        wm = wf[guess] - (max(rest) if rest else 0.0)
    bs = sorted((v[0] for v in sc.besides.values()), reverse=True)
    own = sc.own_best.get(guess) if guess else None
    v = ev.verb
    x[k:] = (
        float(d.ambiguous), float(d.object is None), top, second, top - second,
        d_self - (max(db) if db else 0.0),
        (sc.generic - top) if sc.generic is not None else 0.0,
        (own - top) if own is not None else 0.0,
        wm, (bs[0] - bs[1]) if len(bs) > 1 else 0.0,
        len(ev.open_ids), len(ev.named), len(ev.described), len(ev.excluded), len(v.serving),
        float(guess in v.serving), float(guess in v.use_verb), float(v.bare is not None),
        float(bool(ev.clean.corrected)), float(bool(ev.held_parts)), min(len(ev.content.split()), 30) / 10.0,
    )
    return x


@dataclass(frozen=True)
class Calibration:
    """A fitted logistic model: standardised features, coefficients, threshold."""

    features: tuple[str, ...]
    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: float
    threshold: float
    rules: tuple[str, ...] = RULE_NAMES  # the rules whose decisions it re-judges (others stand)
    meta: dict = field(default_factory=dict)

    def probability(self, x: np.ndarray) -> float:
        """P(the best guess is what was wanted) for one feature row."""
        z = float(((x - self.mean) / self.scale) @ self.coef + self.intercept)
        return 1.0 / (1.0 + math.exp(-z)) if z > -700 else 0.0

    def to_json(self) -> dict:
        return {"schema": SCHEMA, "features": list(self.features), "mean": self.mean.tolist(),
                "scale": self.scale.tolist(), "coef": self.coef.tolist(), "intercept": self.intercept,
                "threshold": self.threshold, "rules": list(self.rules), "meta": self.meta}


def calibration_from_json(data: object, source: str | Path) -> Calibration:
    """Check and read a calibration file's content; errors name the file and field."""
    if not isinstance(data, dict):
        raise ProtocolError(f"{source}: expected a JSON object")
    if data.get("schema") != SCHEMA:
        raise ProtocolError(f"{source}: schema: expected {SCHEMA!r}, got {data.get('schema')!r}")
    feats = tuple(data.get("features") or ())
    if feats != FEATURES:
        raise ProtocolError(f"{source}: features: fitted for other features than this grounder computes "
                            f"(refit with benchmarks/calibrate_intent.py)")
    n = len(FEATURES)
    arrays = {}
    for key in ("mean", "scale", "coef"):
        a = np.asarray(data.get(key, []), dtype=float)
        if a.shape != (n,) or not np.all(np.isfinite(a)):
            raise ProtocolError(f"{source}: {key}: expected {n} finite numbers")
        arrays[key] = a
    if np.any(arrays["scale"] <= 0):
        raise ProtocolError(f"{source}: scale: every entry must be positive")
    for key in ("intercept", "threshold"):
        if not isinstance(data.get(key), (int, float)):
            raise ProtocolError(f"{source}: {key}: expected a number")
    t = float(data["threshold"])
    if not 0.0 <= t <= 1.0:
        raise ProtocolError(f"{source}: threshold: {t} is not a probability")
    rules = tuple(data.get("rules", RULE_NAMES))
    unknown = sorted(set(rules) - set(RULE_NAMES))
    if unknown:
        raise ProtocolError(f"{source}: rules: unknown rule(s) {', '.join(unknown)}")
    return Calibration(FEATURES, arrays["mean"], arrays["scale"], arrays["coef"], float(data["intercept"]), t,
                       rules, dict(data.get("meta") or {}))


@lru_cache(maxsize=4)
def load_calibration(path: str | Path | None = None) -> Calibration:
    """The shipped (or a given) calibration file, read once."""
    p = Path(path) if path else CALIBRATION_PATH
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ProtocolError(f"{p}: file not found (fit it with benchmarks/calibrate_intent.py)") from None
    except json.JSONDecodeError as e:
        raise ProtocolError(f"{p}: line {e.lineno}, column {e.colno}: invalid JSON: {e.msg}") from None
    return calibration_from_json(data, p)
