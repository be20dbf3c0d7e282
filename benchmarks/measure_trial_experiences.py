"""What each condition actually does to the receiver: trial experiences from the real pipeline.

Two sources, written to `benchmarks/results/trial_experiences.json`:

- `grasp`: the grasp stage alone (`pipeline.grasp.plan_grasp`) for every catalogue object,
  every human region a simulated participant's requests ask for (weighted by how often
  they do), both receiving hands and the four conditions; clearance is the selection's
  gripper-to-palm distance.
- `execution`: full simulated handovers (`pipeline.handover.Handover.run`,
  reachability on, SimUR5e) for every object and condition with `--bodies` simulated
  receivers (alternating hands); clearance is the execution's smallest gripper-to-hand
  distance, `covered` comes from the chosen candidate's metrics.

    python benchmarks/measure_trial_experiences.py [--bodies 2] [--seed 5] [--no-execution]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
CONDITIONS = ("FS", "A1", "A2", "A3")


def region_shares(catalogue, rng: np.random.Generator, n: int = 200) -> dict[str, dict[str, float]]:
    """How often simulated requests for each object ask for each human region."""
    from study.simulated import make_request

    out = {}
    ids = catalogue.ids
    for oid in ids:
        counts: Counter[str] = Counter()
        for _ in range(n):
            others = [o for o in ids if o != oid]
            scene = (oid, *rng.choice(others, 2, replace=False))
            counts[make_request(oid, scene, rng, catalogue=catalogue).expected_human_region] += 1
        out[oid] = {r: c / n for r, c in counts.items()}
    return out


def grasp_stage(catalogue, shares) -> list[dict]:
    """Every condition's selection; where the condition's hand prior is `object`, the hand is
    predicted on each part in turn (weighted equally, the prior's uniform draw)."""
    from pipeline.grasp import plan_grasp
    from pipeline.grasp.candidates import object_candidates
    from pipeline.hand.predictor import DEFAULT_PREDICTOR
    from pipeline.hand.prior import default_hand_prior
    from pipeline.records import Constraints
    from study.simulated.experience import region_covered

    rows = []
    for oid, regions in shares.items():
        spec = catalogue[oid]
        geometry = object_candidates(spec).geometry
        for region, weight in regions.items():
            for side in ("left", "right"):
                for mode in CONDITIONS:
                    prior = default_hand_prior(Constraints.for_condition(mode).region_awareness)
                    hand_parts = (region,) if prior == "intent" else spec.parts
                    for part in hand_parts:
                        hand = None if part == region else DEFAULT_PREDICTOR.predict(geometry, (part,), side).pose
                        sel = plan_grasp(spec, human_region=region, side=side, mode=mode, hand=hand).selection
                        m = sel.selected
                        rows.append({
                            "object": oid, "region": region, "side": side, "condition": mode, "hand_region": part,
                            "weight": weight / 2 / len(hand_parts), "success": m is not None,
                            "covered": None if m is None else region_covered(m),
                            "clearance_m": None if m is None else float(m.distance_m),
                        })
    return rows


def executions(catalogue, bodies: int, seed: int) -> list[dict]:
    from pipeline.backends import SimExecutor, deliver_object
    from pipeline.lab import load_lab
    from study.simulated import draw_body

    lab = load_lab()
    rng = np.random.default_rng(seed)
    people = [draw_body(rng, receiving_hand="right" if i % 2 == 0 else "left") for i in range(bodies)]
    rows = []
    for b, body in enumerate(people):
        for oid in catalogue.ids:
            spec = catalogue[oid]
            ts = body.trial_seed(catalogue.ids.index(oid))
            kp = body.keypoints(lab, ts)
            for mode in CONDITIONS:
                t0 = time.perf_counter()
                trial, _ = deliver_object(lab, catalogue, oid, kp, mode, seed=ts % 2**31, executor=SimExecutor())
                e, g = trial.execution, trial.grasp
                rows.append({
                    "object": oid, "region": spec.human_part, "side": kp.side, "condition": mode,
                    "body": b, "weight": 1.0, "success": bool(trial.success), "failure": trial.failure,
                    "failure_stage": trial.failure_stage,
                    "covered": None if g is None else g.usage_region_covered,
                    "clearance_m": None if e is None else e.min_clearance_m,
                    "wall_s": round(time.perf_counter() - t0, 2),
                })
                print(f"{oid:12s} {mode} body {b} {rows[-1]['success']} cov={rows[-1]['covered']} "
                      f"clr={rows[-1]['clearance_m']} {rows[-1]['wall_s']} s", flush=True)
    return rows


def summary(rows: list[dict]) -> dict:
    out = {}
    for mode in CONDITIONS:
        rs = [r for r in rows if r["condition"] == mode]
        w = np.array([r["weight"] for r in rs])
        ok = np.array([r["success"] for r in rs], bool)
        cov = np.array([bool(r["covered"]) for r in rs])
        clr = np.array([np.nan if r["clearance_m"] is None else r["clearance_m"] for r in rs])
        good = ~np.isnan(clr)
        out[mode] = {
            "trials": len(rs),
            "success": float(np.sum(w * ok) / w.sum()),
            "covered": float(np.sum(w * cov) / w.sum()),
            "clearance_median_m": float(np.median(clr[good])) if good.any() else None,
            "clearance_below_5cm": float(np.sum(w[good] * (clr[good] < 0.05)) / w[good].sum()) if good.any() else None,
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bodies", type=int, default=2)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--no-execution", action="store_true")
    ap.add_argument("--out", type=Path, default=HERE / "results" / "trial_experiences.json")
    args = ap.parse_args()
    from pipeline.objects import load_catalogue

    cat = load_catalogue()
    shares = region_shares(cat, np.random.default_rng(args.seed))
    g = grasp_stage(cat, shares)
    doc = {"benchmark": "trial_experiences", "seed": args.seed, "region_shares": shares,
           "grasp": {"summary": summary(g), "rows": g}}
    if not args.no_execution:
        t0 = time.perf_counter()
        x = executions(cat, args.bodies, args.seed)
        doc["execution"] = {"bodies": args.bodies, "wall_s": round(time.perf_counter() - t0, 1),
                            "summary": summary(x), "rows": x}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    tmp.replace(args.out)
    print(json.dumps({k: v["summary"] for k, v in doc.items() if isinstance(v, dict) and "summary" in v}, indent=1))


if __name__ == "__main__":
    main()
