"""Benchmark: the main job, `handover simulate`, end to end on this machine.

Runs the whole simulated study (design, unattended sessions over worker processes,
export, analysis) into a fresh folder, without and with `--record`, and reports the
wall time of each, the time per trial, and whether the study reproduced the paper's
decisions. Writes benchmarks/results/simulate.json.

    python benchmarks/bench_simulate.py [--participants 30] [--seed 1] [--skip-record | --record-only]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(participants: int, seed: int, record: bool) -> dict:
    out = Path(tempfile.mkdtemp(prefix="bench_simulate_")) / "study"
    cmd = [sys.executable, "-m", "study.cli", "simulate", "--participants", str(participants), "--seed", str(seed),
           "--out", str(out)] + (["--record"] if record else [])
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"simulate failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    results = json.loads((out / "analysis" / "results.json").read_text())
    decisions = []
    for measure, m in results["measures"].items():
        for c in m["contrasts"]:
            decisions.append({"measure": measure, **{k: c.get(k) for k in (
                "hypothesis", "a", "b", "mean_a", "mean_b", "t", "p", "dz", "significant", "licensed")}})
    import yaml

    paper = yaml.safe_load((ROOT / "protocols" / "paper" / "intent_handover.yaml").read_text())
    published = {(r["measure"], r["b"]): r["effect"] != "n.s." for r in paper["table1"]}
    for d in decisions:
        key = (d["measure"], d["b"])
        if key in published:
            d["paper_significant"] = published[key]
            d["same_decision_as_paper"] = bool(d["significant"]) == published[key]
    trials = sum(1 for _ in open(out / "derivatives" / "trials.csv")) - 1
    size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file())
    shutil.rmtree(out.parent, ignore_errors=True)
    return {"record": record, "wall_s": wall, "trial_rows": trials, "s_per_trial": wall / max(trials, 1),
            "study_bytes": size, "contrasts": decisions}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--participants", type=int, default=30)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--skip-record", action="store_true")
    ap.add_argument("--record-only", action="store_true",
                    help="run only the --record study and keep the other run of the existing results file")
    a = ap.parse_args()
    path = ROOT / "benchmarks" / "results" / "simulate.json"
    if a.record_only:
        old = json.loads(path.read_text()) if path.exists() else {"runs": []}
        runs = [r for r in old.get("runs", []) if not r["record"]] + [run(a.participants, a.seed, True)]
    else:
        runs = [run(a.participants, a.seed, False)]
        if not a.skip_record:
            runs.append(run(a.participants, a.seed, True))
    out = {"participants": a.participants, "seed": a.seed, "cpus": os.cpu_count(), "platform": platform.platform(),
           "runs": runs}
    for r in runs:
        same = [d for d in r["contrasts"] if "same_decision_as_paper" in d]
        print(f"{'with' if r['record'] else 'without'} --record: {r['wall_s']:.1f} s "
              f"({r['trial_rows']} trial rows, {r['s_per_trial']:.2f} s per trial, {r['study_bytes'] / 1e6:.1f} MB); "
              f"{sum(d['same_decision_as_paper'] for d in same)} of {len(same)} Table I decisions as published")
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
