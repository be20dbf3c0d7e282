"""`handover benchmark`: every object x sampled static receiver x method, on the simulated UR5e.

Each trial runs through the one chain (`Handover.run` with the method by name, the
object's default usage region as the intent, the static receiver's hand pose as the
delivery) and is scored by its objective checks (`TrialResult.metrics`). Trials are
spread over spawned worker processes, one (object, receiver) pair per task with every
method on it (paired: the same seed and receiver for each method). Output, written
into DIR at the end (each file moved into place whole): trials.json and trials.csv
(one record per trial), table.md / table.json (Table I in the companion's layout
with the published rows beside ours), figure.png, summary.json (timings, counts).
"""
from __future__ import annotations

import json
import logging
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

logger = logging.getLogger(__name__)

BENCHMARK_SCHEMA = "handover.benchmark.v1"
SLOT = "centre"
TRIAL_FIELDS: tuple[str, ...] = (
    "method", "object", "receiver", "side", "seed", "success", "first_failure", "stability", "plan", "reach",
    "affordance", "safe", "min_clearance_m", "min_gripper_hand_clearance_m", "min_arm_hand_clearance_m",
    "width_m", "finger_usage_share", "reach_gap_m", "plan_s", "exec_s", "reasoning_s", "wall_s", "grasp_id",
    "pipeline_failure_stage", "reasons",
)


class BenchmarkError(ValueError):
    """A benchmark that cannot run as asked (the message says why)."""


@dataclass(frozen=True)
class BenchmarkResult:
    out: Path
    trials: int
    wall_s: float
    errors: tuple[str, ...]
    table: object  # pandas DataFrame (Table I)


def trial_seed(seed: int, object_index: int, receiver_index: int) -> int:
    """The seed of every method's trial on one (object, receiver) pair."""
    return (seed * 1_000_003 + object_index * 10_007 + receiver_index) % (2**31 - 1)


# ---------------------------------------------------------------------- one worker process
_WORKER: dict = {}


def _worker_init(seed: int, receivers: tuple) -> None:
    import threadpoolctl

    threadpoolctl.threadpool_limits(1)
    from pipeline.backends import make_executor
    from pipeline.handover import Handover
    from pipeline.lab import load_lab
    from pipeline.objects import load_catalogue

    lab, catalogue = load_lab(), load_catalogue()
    chain = Handover(lab, None, None, make_executor("sim", lab), catalogue, check_receiver=False)
    _WORKER.update(lab=lab, catalogue=catalogue, chain=chain, receivers=receivers, seed=seed)


def _num(v):
    """A finite float to 6 significant digits (micrometres, microseconds), else None."""
    if v is None:
        return None
    v = float(v)
    return float(f"{v:.6g}") if v == v and abs(v) != float("inf") else None


def run_pair(object_id: str, object_index: int, receiver_index: int, methods: tuple[str, ...], progress=None
             ) -> list[dict]:
    """Every method's trial on one object and one receiver (in a worker)."""
    from pipeline.backends import object_intent
    from pipeline.evaluation.receivers import StaticReceiverSource, delivery_pose
    from pipeline.handover import TrialSpec
    from pipeline.records import Constraints

    w = _WORKER
    lab, catalogue, chain = w["lab"], w["catalogue"], w["chain"]
    r = w["receivers"][receiver_index]
    robot = tuple(lab.T_world_base()[:3, 3])
    spec_o = catalogue[object_id]
    seed = trial_seed(w["seed"], object_index, receiver_index)
    out = []
    for m in methods:
        spec = TrialSpec((object_id,), (SLOT,), m, Constraints.for_condition("FS"), seed=seed, default_hand=r.side,
                         method=m)
        t0 = time.perf_counter()
        res = chain.run(spec, intent=object_intent(spec_o, r.side), receiver=StaticReceiverSource(r, robot),
                        delivery=delivery_pose(r, robot))
        wall = time.perf_counter() - t0
        out.append(trial_record(res, m, r, seed, wall))
        if progress is not None:
            progress.put(1)
    return out


def trial_record(res, method: str, receiver, seed: int, wall_s: float) -> dict:
    """One benchmark row from a TrialResult and its metrics (metres, seconds)."""
    mt = res.metrics
    rec = {"method": method, "object": res.object_id, "receiver": receiver.id, "side": receiver.side, "seed": seed,
           "wall_s": _num(wall_s), "reasoning_s": _num(res.timings_s.get("grasp")),
           "grasp_id": None if res.grasp is None else res.grasp.selected_id,
           "pipeline_failure_stage": res.failure_stage}
    if mt is None:
        rec.update(success=False, first_failure=None, stability=None, plan=None, reach=None, affordance=None,
                   safe=None, min_clearance_m=None, min_gripper_hand_clearance_m=None, min_arm_hand_clearance_m=None,
                   width_m=None, finger_usage_share=None, reach_gap_m=None, plan_s=None, exec_s=None,
                   reasons={"trial": res.failure or ""})
    else:
        rec.update(success=mt.success, first_failure=mt.first_failure, **mt.flags,
                   min_clearance_m=_num(mt.min_clearance_m),
                   min_gripper_hand_clearance_m=_num(mt.min_gripper_hand_clearance_m),
                   min_arm_hand_clearance_m=_num(mt.min_arm_hand_clearance_m), width_m=_num(mt.width_m),
                   finger_usage_share=_num(mt.finger_usage_share), reach_gap_m=_num(mt.reach_gap_m),
                   plan_s=_num(mt.plan_s), exec_s=_num(mt.exec_s), reasons=dict(mt.reasons))
    return {k: rec[k] for k in TRIAL_FIELDS}


# ---------------------------------------------------------------------- the whole benchmark
def run_benchmark(
    out: Path,
    receivers: int = 50,
    seed: int = 1,
    *,
    methods: tuple[str, ...] | None = None,
    objects: tuple[str, ...] | None = None,
    workers: int | None = None,
    on_trial: Callable[[int], None] | None = None,
    on_total: Callable[[int], None] | None = None,
) -> BenchmarkResult:
    """Run the benchmark into `out` (see the module docstring)."""
    from pipeline.methods import METHOD_NAMES
    from pipeline.objects import load_catalogue

    if receivers < 1:
        raise BenchmarkError("--receivers must be at least 1")
    methods = tuple(methods or METHOD_NAMES)
    unknown = [m for m in methods if m not in METHOD_NAMES]
    if unknown:
        raise BenchmarkError(f"--method: unknown {', '.join(unknown)}; methods are {', '.join(METHOD_NAMES)}")
    catalogue = load_catalogue()
    all_objects = tuple(o.id for o in catalogue)
    objects = tuple(objects or all_objects)
    bad = [o for o in objects if o not in all_objects]
    if bad:
        raise BenchmarkError(f"--object: unknown {', '.join(bad)}; objects are {', '.join(all_objects)}")
    out = Path(out)
    total = len(objects) * receivers * len(methods)
    if on_total is not None:
        on_total(total)
    pairs = [(o, all_objects.index(o), r) for r in range(receivers) for o in objects]
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(pairs)))
    t0 = time.perf_counter()
    from pipeline.evaluation.receivers import draw_receivers
    from study.workers import run_spawned

    sample = draw_receivers(receivers, seed)
    done, failed = run_spawned([((o, r), (o, i, r, methods)) for o, i, r in pairs], run_pair, workers=n_workers,
                               initializer=_worker_init, initargs=(seed, sample.receivers), on_tick=on_trial,
                               poll_s=0.1)
    records: list[dict] = [rec for _, recs in done for rec in recs]
    errors = [f"{o} receiver {r}: {why}" for (o, r), why in failed]
    wall = time.perf_counter() - t0
    order = {(o, r): k for k, (o, _, r) in enumerate(pairs)}
    mindex = {m: k for k, m in enumerate(methods)}
    records.sort(key=lambda d: (order[(d["object"], int(d["receiver"][1:4]))], mindex[d["method"]]))
    table = write_outputs(out, records, dict(receivers=receivers, seed=seed, methods=list(methods),
                                             objects=list(objects), workers=n_workers, wall_s=wall,
                                             errors=errors, require_reference_ik=sample.require_reference_ik,
                                             receiver_draws=sample.draws, receivers_rejected=sample.rejected))
    return BenchmarkResult(out, len(records), wall, tuple(errors), table)


def summary(records: list[dict], meta: dict) -> dict:
    """Counts and timing figures of a run (the benchmark's targets among them)."""
    import numpy as np

    by: dict[str, dict] = {}
    for m in meta["methods"]:
        rows = [r for r in records if r["method"] == m]
        reasoning = np.array([r["reasoning_s"] for r in rows if r["reasoning_s"] is not None], float)
        n = len(rows)
        by[m] = {
            "trials": n,
            "success_pct": 100.0 * sum(r["success"] for r in rows) / n if n else None,
            "first_failure_pct": {c: 100.0 * sum(r["first_failure"] == c for r in rows) / n if n else None
                                  for c in ("stability", "plan", "reach", "affordance", "safe")},
            "reasoning_s_mean": float(reasoning.mean()) if len(reasoning) else None,
            "reasoning_s_median": float(np.median(reasoning)) if len(reasoning) else None,
            "reasoning_s_p95": float(np.percentile(reasoning, 95)) if len(reasoning) else None,
            "wall_s_mean": float(np.mean([r["wall_s"] for r in rows])) if n else None,
        }
    return {"schema": BENCHMARK_SCHEMA, **meta, "trials": len(records), "methods_summary": by}


def receivers_line(meta: dict) -> str:
    """How the receivers were drawn (a paragraph of table.md), empty when the run did not say."""
    if "receiver_draws" not in meta:
        return ""
    if not meta.get("require_reference_ik"):
        return f"Receivers: {meta['receivers']} static hands (seed {meta['seed']}), every draw kept.\n\n"
    return (f"Receivers: {meta['receivers']} static hands (seed {meta['seed']}) kept of {meta['receiver_draws']:,} "
            f"draws; {meta['receivers_rejected']:,} rejected without a reference IK at the hand.\n\n")


def write_outputs(out: Path, records: list[dict], meta: dict):
    """trials.json, trials.csv, table.md, table.json, figure.png, summary.json into `out`, each moved in whole."""
    import pandas as pd

    from analysis.benchmark import figure_png, published_rows, table_markdown, table_one

    out.mkdir(parents=True, exist_ok=True)
    df = pd.DataFrame.from_records(records, columns=list(TRIAL_FIELDS))
    table = table_one(df) if len(df) else pd.DataFrame()
    published = published_rows()
    files: dict[str, bytes] = {
        "trials.json": (json.dumps(records, separators=(",", ":"), allow_nan=False) + "\n").encode(),
        "trials.csv": df.assign(reasons=df["reasons"].map(lambda d: json.dumps(d, sort_keys=True)))
                        .to_csv(index=False, lineterminator="\n").encode(),
        "summary.json": (json.dumps(summary(records, meta), indent=2, allow_nan=False) + "\n").encode(),
    }
    if len(table):
        md = ("Objective benchmark (this harness; trial -> equal object means) and the companion benchmark's "
              "published Table I (R2HandoverSim, average of its S0/S1 splits).\n\n" + receivers_line(meta)
              + table_markdown(table, published))
        files["table.md"] = md.encode()
        files["table.json"] = (json.dumps({"ours": json.loads(table.to_json(orient="index")),
                                           "published": json.loads(published.to_json(orient="index")),
                                           "published_source": "R2HandoverSim Table I (Avg rows)"},
                                          indent=2) + "\n").encode()
        files["figure.png"] = figure_png(table, published)
    for name, data in files.items():
        tmp = out / f".{name}.tmp"
        tmp.write_bytes(data)
        os.replace(tmp, out / name)
    return table
