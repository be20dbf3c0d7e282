"""Fit the calibrated answer-or-ask decision of the embedded grounder, cross-validated across authors.

Every new request of the labelled sets (`intent_requests.jsonl`, repeats of earlier sets
left out) is grounded once by the decision rules; `pipeline.intent.calibration.features`
of its evidence, scores and rule decision, and whether the rules' best guess is right
(object, human region and hand of an unambiguous request; an ambiguous request has no
right answer), make one row. A logistic regression (scikit-learn) gives the probability
that the best guess is right; the grounder answers at or above a threshold and asks
below it.

Sets are grouped by author: `main` and `heldout2`..`heldout6` were written by one author,
`heldout7`..`heldout26` and `dev1`..`dev4` by another (a different voice per set). The
figures are out-of-fold: each author's requests are predicted by a model fitted on the
other author's only, at a threshold chosen on that other author's sets alone (inner
cross-validation by set). With two authors that is two folds, so the same is repeated
leaving out one set at a time (30 folds) and reported too. The operating point keeps
confidently wrong answers rarest: the threshold that answers most requests while its
wrong answers stay at or below `--max-wrong` (0.5 % of unambiguous requests) in the
inner folds.

The shipped model is fitted on every set, its threshold chosen by the same rule on the
author-grouped out-of-fold predictions. `--write` saves it into package data
(`protocols/objects/language/calibration.json`); the curve (correct answers, needless
questions, wrong answers as the threshold moves) goes to `results/intent_calibration.json`
and `.png`.

    python benchmarks/calibrate_intent.py [--write] [--max-wrong 0.005]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("HF_HUB_OFFLINE", "1")
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

#: The rules whose decisions the model re-judges: those that rest on the similarity
#: scores. A name, a description, an absent object keep the rules' decision.
SCOPE = ("vessel_for_inside", "nothing_fits_clearly", "workpiece", "close_call", "verb_doubt", "leader")
AUTHOR_1 = {"main", "heldout2", "heldout3", "heldout4", "heldout5", "heldout6"}
THRESHOLDS = np.round(np.linspace(0.0, 1.0, 201), 4)


def author_of(split: str) -> str:
    return "author1" if split in AUTHOR_1 else "author2"


def right(row: dict, it) -> bool:
    """Whether answering with the best guess would be right."""
    return (not row["ambiguous"] and it.object == row["object"] and it.human_region == row["human_region"]
            and (row.get("hand") is None or it.hand == row["hand"]))


def outcome(y: np.ndarray, amb: np.ndarray, answer: np.ndarray) -> dict:
    """Counts of one decision per request: answered right, asked needlessly, answered wrong."""
    un = ~amb
    return {
        "unambiguous_n": int(un.sum()), "ambiguous_n": int(amb.sum()),
        "correct": int((answer & y & un).sum()),
        "needless_questions": int((~answer & un).sum()),
        "wrong_answers": int((answer & ~y & un).sum()),
        "ambiguous_flagged": int((~answer & amb).sum()),
    }


def rates(o: dict) -> dict:
    n, a = max(1, o["unambiguous_n"]), max(1, o["ambiguous_n"])
    return {"correct_share": o["correct"] / n, "needless_share": o["needless_questions"] / n,
            "wrong_share": o["wrong_answers"] / n, "ambiguous_flagged_share": o["ambiguous_flagged"] / a}


def fit(X: np.ndarray, y: np.ndarray, C: float):
    from sklearn.linear_model import LogisticRegression

    mean = X.mean(axis=0)
    scale = X.std(axis=0)
    scale[scale < 1e-9] = 1.0
    m = LogisticRegression(C=C, max_iter=2000)
    m.fit((X - mean) / scale, y)
    return mean, scale, m.coef_[0].copy(), float(m.intercept_[0])


def predict(params, X: np.ndarray) -> np.ndarray:
    mean, scale, coef, b = params
    z = ((X - mean) / scale) @ coef + b
    return 1.0 / (1.0 + np.exp(-np.clip(z, -700, 700)))


def cost(ans: np.ndarray, y: np.ndarray, amb: np.ndarray, wrong_cost: float) -> float:
    """Needless questions plus `wrong_cost` times the answers that are wrong (a clear
    request answered wrongly, or an ambiguous one answered at all)."""
    needless = (~ans & ~amb).sum()
    wrong = (ans & ~y & ~amb).sum() + (ans & amb).sum()
    return float(needless + wrong_cost * wrong)


def pick_threshold(p: np.ndarray, y: np.ndarray, amb: np.ndarray, wrong_cost: float) -> float:
    """The threshold of least `cost` (ties: the higher, which answers less)."""
    costs = [cost(p >= t, y, amb, wrong_cost) for t in THRESHOLDS]
    best = min(costs)
    return float(max(t for t, c in zip(THRESHOLDS, costs) if c == best))


def oof(X, y, amb, rules_answer, scope, groups, inner_groups, C, wrong_cost):
    """Out-of-fold probabilities and decisions: for each group, a model fitted on the
    others' in-scope rows and a threshold chosen by inner cross-validation over their
    `inner_groups`; out of scope the rules' decision stands."""
    p = np.full(len(y), np.nan)
    answer = rules_answer.copy()
    chosen = {}
    for g in sorted(set(groups)):
        test = (groups == g) & scope
        train = (groups != g) & scope
        params = fit(X[train], y[train], C)
        p[test] = predict(params, X[test])
        inner = np.zeros(train.sum())
        ig = inner_groups[train]
        for h in sorted(set(ig)):
            t_in = ig == h
            inner[t_in] = predict(fit(X[train][~t_in], y[train][~t_in], C), X[train][t_in])
        t = pick_threshold(inner, y[train], amb[train], wrong_cost)
        chosen[g] = t
        answer[test] = p[test] >= t
    return p, answer, chosen


def curve(p, y, amb, rules_answer, scope):
    out = []
    for t in THRESHOLDS:
        ans = np.where(scope, p >= t, rules_answer)
        o = outcome(y, amb, ans)
        out.append({"threshold": float(t), **o, **rates(o)})
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=Path, default=HERE / "intent_requests.jsonl")
    ap.add_argument("--out", type=Path, default=HERE / "results" / "intent_calibration.json")
    ap.add_argument("--write", action="store_true", help="save the fitted model into package data")
    ap.add_argument("--wrong-cost", type=float, default=10.0,
                    help="how many needless questions one wrong answer costs at the operating point")
    ap.add_argument("--dump", type=Path, default=None, help="also write each request's intent (JSON lines)")
    ap.add_argument("--features", type=Path, default=None,
                    help="keep the grounded features in this .npz and reuse them when it exists (refits only)")
    ap.add_argument("--scope", choices=("scores", "all"), default="scores",
                    help="re-judge only the decisions that rest on the similarity scores (default), or all")
    ap.add_argument("--C", type=float, default=1.0, help="inverse L2 regularisation of the logistic regression")
    args = ap.parse_args()

    from pipeline.intent.calibration import FEATURES

    rows = [json.loads(line) for line in args.requests.read_text().splitlines() if line.strip()]
    rows = [r for r in rows if r.get("repeat_of") is None]
    if args.features and args.features.exists():
        z = np.load(args.features)
        if list(z["features"]) != list(FEATURES) or len(z["y"]) != len(rows):
            print(f"error: {args.features}: grounded with other features or requests; delete it to reground",
                  file=sys.stderr)
            return 2
        X, y, amb, rules_answer, sets, ground_s = z["X"], z["y"], z["amb"], z["rules_answer"], z["sets"], 0.0
    else:
        X, y, amb, rules_answer, sets, ground_s = ground_all(rows, args.dump)
        if args.features:
            np.savez(args.features, X=X, y=y, amb=amb, rules_answer=rules_answer, sets=sets,
                     features=np.array(FEATURES))
    authors = np.array([author_of(s) for s in sets])
    return report_and_fit(args, rows, X, y, amb, rules_answer, sets, authors, ground_s)


def ground_all(rows: list[dict], dump_path: Path | None):
    """Ground every request once by the rules; its features, whether its best guess is right, and more."""
    from pipeline.intent.calibration import features
    from pipeline.intent.grounding import EmbeddedConfig, EmbeddedGrounder

    g = EmbeddedGrounder(config=EmbeddedConfig(calibrated=False))
    g.warm_up()
    t0 = time.perf_counter()
    X, y, amb, rules_answer, sets = [], [], [], [], []
    dump = dump_path.open("w") if dump_path else None
    for r in rows:
        it, ev, sc, d = g.ground_detailed(r["utterance"], r["scene"])
        if dump:
            dump.write(json.dumps([r["id"], r.get("split"), it.object, it.human_region, it.robot_region, it.hand,
                                   it.ambiguous, list(it.candidates), it.reason, it.confidence, it.use,
                                   list(it.excluded), it.template,
                                   [[a.object, a.human_region, a.score, a.use] for a in it.alternatives]]) + "\n")
        X.append(features(ev, sc, d))
        y.append(right(r, it))
        amb.append(bool(r["ambiguous"]))
        rules_answer.append(not it.needs_clarification)
        sets.append(r.get("split") or "main")
    return (np.array(X), np.array(y), np.array(amb), np.array(rules_answer), np.array(sets),
            time.perf_counter() - t0)


def report_and_fit(args, rows, X, y, amb, rules_answer, sets, authors, ground_s) -> int:
    from pipeline.intent.calibration import CALIBRATION_PATH, FEATURES, SCHEMA
    from pipeline.intent.rules import RULE_NAMES

    rules = outcome(y, amb, rules_answer)
    report = {"requests": len(rows), "grounding_s": round(ground_s, 1), "wrong_cost": args.wrong_cost, "C": args.C,
              "rules": {**rules, **rates(rules)}, "cv": {}}
    rule_of = np.array([RULE_NAMES[i] for i in X[:, :len(RULE_NAMES)].argmax(axis=1)])
    scope = np.isin(rule_of, SCOPE) if args.scope == "scores" else np.ones(len(y), dtype=bool)
    report["scope"] = list(SCOPE) if args.scope == "scores" else list(RULE_NAMES)
    report["in_scope"] = int(scope.sum())
    for label, groups in (("by author (2 folds)", authors), ("by set (leave one set out)", sets)):
        p, ans, chosen = oof(X, y, amb, rules_answer, scope, groups, sets, args.C, args.wrong_cost)
        o = outcome(y, amb, ans)
        per_group = {}
        for gname in sorted(set(groups)):
            m = groups == gname
            po, ro = outcome(y[m], amb[m], ans[m]), outcome(y[m], amb[m], rules_answer[m])
            per_group[gname] = {"threshold": chosen[gname], "calibrated": po, "rules": ro}
        report["cv"][label] = {"calibrated": {**o, **rates(o)}, "groups": per_group}
        if label.startswith("by author"):
            report["curve_out_of_fold"] = curve(p, y, amb, rules_answer, scope)
            p_auth = p

    params = fit(X[scope], y[scope], args.C)
    threshold = pick_threshold(p_auth[scope], y[scope], amb[scope], args.wrong_cost)
    cv = report["cv"]["by author (2 folds)"]["calibrated"]
    no_worse = (cv["wrong_answers"] + (cv["ambiguous_n"] - cv["ambiguous_flagged"])
                <= rules["wrong_answers"] + (rules["ambiguous_n"] - rules["ambiguous_flagged"])
                and cv["correct"] >= rules["correct"])
    report["shipped"] = {"threshold": threshold, "adopt_as_default": bool(no_worse)}

    print(f"{len(rows)} new requests grounded in {ground_s:.1f} s; features: {len(FEATURES)}; "
          f"{report['in_scope']} decided by the rules it re-judges ({', '.join(report['scope'])})")
    print(f"{'decision':34s} {'correct':>16s} {'needless q.':>14s} {'wrong':>12s} {'ambiguous flagged':>20s}")

    def line(name, o):
        r = rates(o)
        print(f"{name:34s} {o['correct']:>5d}/{o['unambiguous_n']:<5d}{r['correct_share']:6.1%} "
              f"{o['needless_questions']:>5d} {r['needless_share']:6.1%} {o['wrong_answers']:>4d} "
              f"{r['wrong_share']:6.2%} {o['ambiguous_flagged']:>6d}/{o['ambiguous_n']:<4d}"
              f"{r['ambiguous_flagged_share']:6.1%}")

    line("rules (in sample: tuned on these)", rules)
    for label, v in report["cv"].items():
        line(f"calibrated, out of fold {label.split(' (')[0]}", v["calibrated"])
        for gname, gv in v["groups"].items() if label.startswith("by author") else ():
            line(f"  {gname} calibrated (t={gv['threshold']:.3f})", gv["calibrated"])
            line(f"  {gname} rules", gv["rules"])
    print(f"shipped threshold {threshold:.3f}; adopt as default: {no_worse} "
          "(no more wrong answers plus missed ambiguous ones, and no fewer correct, than the rules)")

    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2))
    _plot(report, args.out.with_suffix(".png"))
    print(f"wrote {args.out} and {args.out.with_suffix('.png')}")
    if args.write:
        mean, scale, coef, b = params
        data = {"schema": SCHEMA, "features": list(FEATURES), "mean": mean.tolist(), "scale": scale.tolist(),
                "coef": coef.tolist(), "intercept": b, "threshold": threshold, "rules": report["scope"],
                "meta": {"fitted_on": f"{len(rows)} new requests of {len(set(sets))} sets ({args.requests.name})",
                         "command": "python benchmarks/calibrate_intent.py --write",
                         "wrong_cost": args.wrong_cost, "C": args.C,
                         "cv_by_author": report["cv"]["by author (2 folds)"]["calibrated"],
                         "rules_in_sample": report["rules"], "adopt_as_default": bool(no_worse)}}
        CALIBRATION_PATH.write_text(json.dumps(data, indent=1) + "\n")
        print(f"wrote {CALIBRATION_PATH}")
    return 0


def _plot(report: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = report["curve_out_of_fold"]
    t = [r["threshold"] for r in c]
    rules = report["rules"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.0))
    for ax, small in zip(axes, (False, True)):
        if not small:
            ax.plot(t, [r["correct_share"] for r in c], label="correct answers")
            ax.plot(t, [r["ambiguous_flagged_share"] for r in c], "--", label="ambiguous flagged")
        ax.plot(t, [r["needless_share"] for r in c], label="needless questions")
        ax.plot(t, [r["wrong_share"] for r in c], label="wrong answers")
        if small:
            ax.plot(t, [1 - r["ambiguous_flagged_share"] for r in c], ":", label="ambiguous answered")
            ax.axhline(rules["needless_share"], color="C0", lw=0.6, ls="--", label="rules: needless")
            ax.axhline(rules["wrong_share"], color="C1", lw=0.6, ls="--", label="rules: wrong")
            ax.set_ylim(0, 0.08)
        ax.axvline(report["shipped"]["threshold"], color="grey", lw=0.8)
        ax.set_xlabel("threshold on P(best guess right)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("share of unambiguous (ambiguous) requests")
    axes[0].set_title("Calibrated decision, out of fold by author", fontsize=10)
    axes[1].set_title("the small shares (rules' figures dashed)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
