"""Benchmark: how often the full strategy (FS, reachability on) finds a grasp the arm can execute.

Every catalogue object x `--receivers` simulated participants (seeded bodies as the study
draws them, receiving hand alternating, a fresh posture per trial, the object on the
slots in turn) runs through the chain on the simulated UR5e (`deliver_object`, condition
FS). Reported: the success share, the plan-failure share (no reachable grasp among the
checked candidates, or a motion plan that fails), every failure's stage and reason, the
reasons of the candidates dropped as unreachable, and the reasoning time per trial (hand
prediction + selection + reachability: the chain's `grasp` timing, with the per-object caches
a running study has warm: candidates, and per slot the grasps no receiver can make pickable,
whose one-off cost is reported; one BLAS thread). Writes benchmarks/results/reach.json (or `--out`).

    nice -n 5 python benchmarks/bench_reach.py [--receivers 6] [--objects pan,mug] [--out FILE]
"""
from __future__ import annotations

import argparse
import collections
import json
import os
import platform
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

SLOTS = ("centre", "left", "right")


def _reason_kind(text: str) -> str:
    """The stage a dropped candidate's first reason names ("pick", "pre-grasp", "delivery", ...;
    "unpickable" for one ruled out for every receiver without a check)."""
    from pipeline.robot.reach import UNPICKABLE_REASON

    if text == UNPICKABLE_REASON:
        return "unpickable"
    return text.split(";")[0].split(":")[0].replace("flipped ", "").strip()


def main() -> None:
    import threadpoolctl

    threadpoolctl.threadpool_limits(1)
    from pipeline.backends import deliver_object
    from pipeline.grasp import object_candidates
    from pipeline.lab import load_lab
    from pipeline.objects import build_object_mesh, load_catalogue
    from pipeline.robot.execution import resting_pose
    from pipeline.robot.reach import pickable
    from pipeline.robot.simulated_trial import make_scene, surface_height
    from study.simulated import draw_body

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--receivers", type=int, default=6)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--objects", default=None, help="comma-separated object ids (default: the catalogue)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "reach.json"))
    a = ap.parse_args()
    lab, cat = load_lab(), load_catalogue()
    objects = a.objects.split(",") if a.objects else list(cat.ids)
    t_warm = time.perf_counter()
    for oid in objects:  # warm: candidate caches, as a running study has them
        object_candidates(cat[oid])
    candidates_s = time.perf_counter() - t_warm
    t_warm = time.perf_counter()
    scene = make_scene(lab)
    for oid in objects:  # and the per object and slot mask of grasps no receiver can make pickable
        om = build_object_mesh(cat[oid])
        V, F = np.asarray(om.mesh.vertices, float), np.asarray(om.mesh.faces)
        for name in SLOTS:
            s = lab.slot(name)
            pickable(lab, scene, resting_pose(V, F, s.xy, np.radians(s.yaw_deg), surface_height(lab, s)),
                     object_candidates(cat[oid]).grasps.T)
    pickable_s = time.perf_counter() - t_warm
    rows = []
    t_all = time.perf_counter()
    for r in range(a.receivers):
        body = draw_body(a.seed * 1000 + r, receiving_hand=("right", "left")[r % 2])
        for k, oid in enumerate(objects):
            ts = body.trial_seed(k)
            kp = body.keypoints(lab, ts)
            slot = SLOTS[(k + r) % len(SLOTS)]
            t0 = time.perf_counter()
            trial, _ = deliver_object(lab, cat, oid, kp, "FS", seed=ts % 2**31, slot=slot)
            wall = time.perf_counter() - t0
            g = trial.grasp
            rows.append({
                "object": oid, "receiver": r, "side": kp.side, "slot": slot, "success": bool(trial.success),
                "failure_stage": trial.failure_stage, "failure": (trial.failure or "")[:160] or None,
                "reach_checks": None if g is None else g.reach_checks,
                "dropped": dict(collections.Counter(_reason_kind(w) for _, w in g.unreachable)) if g else {},
                "reasoning_s": trial.timings_s.get("grasp"), "wall_s": wall,
                "roll_deg": None if g is None else round(float(np.degrees(g.delivery_roll_rad)), 1),
                "lift_away": None if trial.execution is None or trial.execution.key_poses is None
                else trial.execution.key_poses.lift_world_m is not None,
            })
            print(f"{r} {oid:11s} {slot:6s} {'ok ' if trial.success else 'FAIL'} checks={rows[-1]['reach_checks']} "
                  f"{1e3 * (rows[-1]['reasoning_s'] or 0):.0f} ms {rows[-1]['failure'] or ''}", flush=True)
    total = time.perf_counter() - t_all
    n = len(rows)
    reasoning = [x["reasoning_s"] for x in rows if x["reasoning_s"] is not None]
    dropped = collections.Counter()
    for x in rows:
        dropped.update(x["dropped"])
    per_object = {o: sum(x["success"] for x in rows if x["object"] == o) / sum(x["object"] == o for x in rows)
                  for o in objects}
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                            cwd=Path(__file__).parent).stdout.strip()
    summary = {
        "trials": n,
        "success_share": sum(x["success"] for x in rows) / n,
        "plan_failure_share": sum(x["failure_stage"] == "plan" for x in rows) / n,
        "failure_stages": dict(collections.Counter(x["failure_stage"] for x in rows if not x["success"])),
        "dropped_candidate_reasons": dict(dropped),
        "reach_checks_median": statistics.median(x["reach_checks"] or 0 for x in rows),
        "reach_checks_max": max(x["reach_checks"] or 0 for x in rows),
        "reasoning_ms_median": 1e3 * statistics.median(reasoning),
        "reasoning_ms_mean": 1e3 * statistics.fmean(reasoning),
        "reasoning_ms_p95": 1e3 * float(np.percentile(reasoning, 95)),
        "reasoning_ms_max": 1e3 * max(reasoning),
        "trials_delivered_at_a_turn": sum(bool(x["roll_deg"]) for x in rows),
        "trials_lifted_away_from_the_hand": sum(bool(x["lift_away"]) for x in rows),
        "per_object_success": per_object,
    }
    out = {
        "command": f"python benchmarks/bench_reach.py --receivers {a.receivers} --seed {a.seed}"
                   + (f" --objects {a.objects}" if a.objects else ""),
        "commit": commit,
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count(), "platform": platform.platform(),
                    "load_average_1min": os.getloadavg()[0]},
        "total_s": total,
        "warm_up_s": {"candidates": candidates_s, "pickable_per_object_and_slot": pickable_s / (len(objects) * len(SLOTS))},
        "summary": summary,
        "trials": rows,
    }
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(a.out).with_suffix(".tmp")
    tmp.write_text(json.dumps(out, indent=1) + "\n")
    tmp.replace(a.out)
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
