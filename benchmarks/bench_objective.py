"""Benchmark: `handover benchmark` end to end on this machine, against the issue's targets.

Runs the objective benchmark (every object x N receivers x every method, on the
simulated UR5e, over worker processes) through the command line into
benchmarks/results/objective/ (its whole output: trials.json, trials.csv, table.md,
table.json, figure.png, summary.json) and writes benchmarks/results/objective.json:
the wall time, the machine, and each target with the figure measured:

- FS+reach: success >= 95 % and plan failures <= 2 % (published for the paper's method:
  67.9 % and 15.6 %);
- the reasoning stage (hand prediction + selection + reachability: the chain's `grasp`
  stage) <= 100 ms per trial (published: 2.47 s planning);
- the full default run (16 objects x 50 receivers x 8 methods) in under 10 minutes.

    python benchmarks/bench_objective.py [--receivers 50] [--seed 1] [--workers N]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--receivers", type=int, default=50)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "objective")
    a = ap.parse_args()
    cmd = [sys.executable, "-m", "study.cli", "benchmark", "--receivers", str(a.receivers), "--seed", str(a.seed),
           "--out", str(a.out)] + (["--workers", str(a.workers)] if a.workers else [])
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"benchmark failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    summary = json.loads((a.out / "summary.json").read_text())
    fs = summary["methods_summary"].get("FS+reach", {})
    reasoning = {m: {k: s[k] for k in ("reasoning_s_mean", "reasoning_s_median", "reasoning_s_p95")}
                 for m, s in summary["methods_summary"].items()}
    trials = summary["trials"]
    full = trials == 16 * 50 * 8
    targets = {
        "fs_reach_success_pct": {"target": ">= 95", "measured": fs.get("success_pct"),
                                 "met": fs.get("success_pct") is not None and fs["success_pct"] >= 95.0},
        "fs_reach_plan_failure_pct": {"target": "<= 2", "measured": fs.get("first_failure_pct", {}).get("plan"),
                                      "met": fs.get("first_failure_pct", {}).get("plan", 100.0) <= 2.0},
        "reasoning_s_mean_fs_reach": {"target": "<= 0.100", "measured": fs.get("reasoning_s_mean"),
                                      "met": fs.get("reasoning_s_mean") is not None and fs["reasoning_s_mean"] <= 0.1},
        "full_run_wall_s": {"target": "< 600 for 6400 trials", "measured": wall, "trials": trials,
                            "met": (wall < 600.0) if full else None},
    }
    out = {"command": " ".join(["handover", *cmd[3:]]), "receivers": a.receivers, "seed": a.seed, "wall_s": wall,
           "trials": trials, "s_per_trial": wall / max(trials, 1), "workers": summary.get("workers"),
           "cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version(),
           "load_average_1min_before": load0, "load_average_1min_after": os.getloadavg()[0],
           "targets": targets, "reasoning_s": reasoning}
    path = ROOT / "benchmarks" / "results" / "objective.json"
    path.write_text(json.dumps(out, indent=2) + "\n")
    print((a.out / "table.md").read_text())
    for k, t in targets.items():
        print(f"{k}: {t['measured']} (target {t['target']}; met: {t['met']})")
    print(f"{trials} trials in {wall:.1f} s; wrote {path}")


if __name__ == "__main__":
    main()
