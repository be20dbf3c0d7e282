"""Benchmark: one trial's grasp-and-delivery choice for every method of `pipeline.methods`.

For every catalogue object x both hands x `--receivers` simulated receivers (seeded draws of
the simulated receiver, as the study's participants), times `choose_for_method` for each
method on warm candidate caches, one BLAS thread (as each benchmark worker runs), and counts
what the choices are: no grasp, the usage region covered (the affordance proxy the grasp
record carries), key-pose IK checks. Writes benchmarks/results/methods.json.

    nice -n 5 python benchmarks/bench_methods.py [--receivers 5] [--methods FS+reach,fc-handover]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np


def main() -> None:
    import threadpoolctl

    threadpoolctl.threadpool_limits(1)
    from pipeline.backends import make_receiver
    from pipeline.delivery import compute_delivery_pose
    from pipeline.grasp import object_candidates
    from pipeline.lab import load_lab
    from pipeline.methods import METHOD_NAMES, choose_for_method
    from pipeline.objects import build_object_mesh, load_catalogue
    from pipeline.robot.execution import resting_pose
    from pipeline.robot.simulated_trial import make_scene, surface_height

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--receivers", type=int, default=5)
    ap.add_argument("--methods", default=",".join(METHOD_NAMES))
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "methods.json"))
    a = ap.parse_args()
    methods = a.methods.split(",")
    lab, cat = load_lab(), load_catalogue()
    base = lab.T_world_base()[:3, 3]
    slot = lab.slot("centre")
    scene = make_scene(lab)
    objects = {}
    for oid in cat.ids:  # warm: meshes and candidate caches
        om = build_object_mesh(cat[oid])
        V, F = np.asarray(om.mesh.vertices, float), np.asarray(om.mesh.faces)
        T_pick = resting_pose(V, F, slot.xy, np.radians(slot.yaw_deg), surface_height(lab, slot))
        objects[oid] = (V, F, T_pick)
        object_candidates(cat[oid])
    rows = []
    t_all = time.perf_counter()
    for r in range(a.receivers):
        receiver = make_receiver("simulated", lab, seed=r)
        for k, oid in enumerate(cat.ids):
            side = ("right", "left")[(k + r) % 2]
            pose = compute_delivery_pose(receiver.read(side), robot_position=base)
            V, F, T_pick = objects[oid]
            spec = cat[oid]
            for m in methods:
                t0 = time.perf_counter()
                mc = choose_for_method(m, lab, spec, human_region=spec.human_part, side=side, T_world_object_pick=T_pick,
                                       delivery_pose=pose, scene=scene, vertices=V, faces=F, seed=r)
                dt = time.perf_counter() - t0
                g = mc.grasp
                rows.append({"method": m, "object": oid, "receiver": r, "side": side, "choice_s": dt,
                             "selected": g.selected_id, "covered": g.usage_region_covered,
                             "reach_checks": g.reach_checks, "n_valid": g.n_valid})
    total = time.perf_counter() - t_all
    summary = {}
    for m in methods:
        rs = [x for x in rows if x["method"] == m]
        ts = [x["choice_s"] for x in rs]
        summary[m] = {
            "choices": len(rs),
            "choice_ms_median": 1e3 * statistics.median(ts),
            "choice_ms_p95": 1e3 * float(np.percentile(ts, 95)),
            "choice_ms_max": 1e3 * max(ts),
            "no_grasp": sum(x["selected"] is None for x in rs),
            "usage_region_covered": sum(bool(x["covered"]) for x in rs),
            "reach_checks_median": statistics.median(x["reach_checks"] for x in rs),
        }
    print(f"{'method':18s} {'median ms':>9s} {'p95 ms':>8s} {'max ms':>8s} {'no grasp':>9s} {'covered':>8s}")
    for m, s in summary.items():
        print(f"{m:18s} {s['choice_ms_median']:9.1f} {s['choice_ms_p95']:8.1f} {s['choice_ms_max']:8.1f} "
              f"{s['no_grasp']:5d}/{s['choices']:<3d} {s['usage_region_covered']:4d}/{s['choices']}")
    print(f"{len(rows)} choices in {total:.1f} s")
    out = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(), "platform": platform.platform(),
                       "load_average_1min": os.getloadavg()[0]},
           "receivers": a.receivers, "total_s": total, "summary": summary, "choices": rows}
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(out, indent=2))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
