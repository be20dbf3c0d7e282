"""`handover metrics` (the objective checks of one recorded trial) and `handover benchmark`
(every object x sampled receiver x method on the simulated UR5e, in the companion's Table I layout)."""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Optional

import typer

from study.console import err_console as err
from study.console import fail

#: Keys `handover deliver --json` adds to the TrialResult it prints.
DELIVER_EXTRAS = ("stage_times_s", "min_clearance_m", "planned_path")


def load_trial(path: Path):
    """A recorded trial: (kind, record). kind is `harness` (a TrialResult, as `handover deliver --json`
    prints it or as a session log's result event holds it) or `recorded` (handover.trial.v1)."""
    from pipeline.evaluation.recorded import is_recorded_trial, parse_recorded_trial
    from pipeline.handover import TrialResult
    from pipeline.jsonable import from_jsonable

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the trial ({exc.strerror or exc})") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    if is_recorded_trial(data):
        return "recorded", parse_recorded_trial(data, str(path))
    if isinstance(data, dict) and isinstance(data.get("result"), dict):
        data = data["result"]
    if not isinstance(data, dict) or "spec" not in data:
        raise ValueError(f"{path}: neither a trial of this harness (a TrialResult with 'spec') nor a "
                         "handover.trial.v1 record")
    data = {k: v for k, v in data.items() if k not in DELIVER_EXTRAS}
    try:
        return "harness", from_jsonable(TrialResult, data)
    except (TypeError, ValueError, KeyError) as exc:
        raise ValueError(f"{path}: does not load as a trial of this harness ({exc})") from None


def metrics_json(m, source: str, trial: str) -> dict:
    """What `handover metrics --json` prints: the five flags under `metrics`, then the numbers."""
    from pipeline.evaluation.records import CHECKS
    from pipeline.jsonable import to_jsonable

    numbers = {k: v for k, v in to_jsonable(m).items() if k not in (*CHECKS, "first_failure", "success", "reasons",
                                                                  "schema", "source")}
    return {"schema": m.schema, "trial": trial, "source": source, "metrics": {c: getattr(m, c) for c in CHECKS},
            "first_failure": m.first_failure, "success": m.success, "numbers": numbers, "reasons": dict(m.reasons)}


def register(app: typer.Typer) -> None:
    """Add this capability's commands to the application."""

    @app.command("metrics")
    def metrics(
        trial: Path = typer.Option(..., "--trial", help="A recorded trial: a TrialResult JSON of this harness "
                                                         "(handover deliver --json) or a handover.trial.v1 record."),
        as_json: bool = typer.Option(False, "--json", help="Print machine-readable JSON on stdout only."),
    ) -> None:
        """The objective checks of one recorded trial: stability, plan, reach, affordance, safe
        (each on its own; null where it does not apply), the first failure in that order, and the
        numbers behind them (width, clearances along the executed path, finger overlap, times)."""
        from pipeline.evaluation.recorded import evaluate_recorded
        from pipeline.evaluation.records import CHECKS

        try:
            kind, record = load_trial(trial)
            if kind == "recorded":
                m, name = evaluate_recorded(record), record.id
            else:
                from pipeline.evaluation.harness import evaluate_trial
                from pipeline.lab import load_lab
                from pipeline.objects import load_catalogue

                m = evaluate_trial(record, load_lab(), load_catalogue())
                name = trial.stem
                if m is None:
                    fail(f"{trial}: the trial stopped before a grasp was chosen ({record.failure}); "
                         "there is nothing to check")
        except ValueError as e:
            fail(str(e))
        out = metrics_json(m, "handover.trial.v1" if kind == "recorded" else "harness", name)
        if as_json:
            typer.echo(json.dumps(out, indent=2))
            return
        word = {True: "[green]pass[/]", False: "[red]fail[/]", None: "n/a"}
        for c in CHECKS:
            why = m.reasons.get(c, "")
            err.print(f"{c:<11} {word[getattr(m, c)]}" + (f"  {why}" if why else ""))
        err.print(f"first failure: {m.first_failure or 'none'}; success: {'yes' if m.success else 'no'}")
        n = out["numbers"]
        for k in ("width_m", "min_gripper_hand_clearance_m", "min_arm_hand_clearance_m", "finger_usage_share",
                  "reach_gap_m", "plan_s", "exec_s"):
            if n.get(k) is not None:
                err.print(f"  {k}: {n[k]:.4g}")

    @app.command("benchmark")
    def benchmark(
        receivers: int = typer.Option(50, "--receivers", help="Simulated static receivers (left and right alternate)."),
        seed: int = typer.Option(1, "--seed", help="Seed of the receivers and the trials."),
        out: Path = typer.Option(Path("results/benchmark"), "--out", help="Folder for trials.json, trials.csv, "
                                                                          "table.md, figure.png, summary.json."),
        method: Optional[list[str]] = typer.Option(None, "--method", help="Only these methods (repeatable; "
                                                                         "default: all)."),
        object_id: Optional[list[str]] = typer.Option(None, "--object", help="Only these objects (repeatable; "
                                                                             "default: the whole catalogue)."),
        workers: Optional[int] = typer.Option(None, "--workers", help="Worker processes (default: one per core)."),
    ) -> None:
        """Every catalogue object x N sampled static receivers x every method of the registry, on the
        simulated UR5e; each trial scored by the five objective checks. Writes the trials (JSON and CSV),
        Table I in the companion benchmark's layout with its published rows beside ours, and a figure."""
        import time

        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        from study.benchmark import BenchmarkError, run_benchmark

        if workers is not None and workers < 1:
            fail("--workers must be at least 1")
        t0 = time.perf_counter()
        n = workers or os.cpu_count() or 1
        err.print(f"benchmark: {receivers} receivers (seed {seed}) on {n} worker process(es) into {out}")
        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                      console=err, transient=False) as progress:
            task = progress.add_task("trials", total=None)
            try:
                res = run_benchmark(out, receivers, seed, methods=tuple(method) if method else None,
                                    objects=tuple(object_id) if object_id else None, workers=workers,
                                    on_trial=lambda k: progress.advance(task, k),
                                    on_total=lambda k: progress.update(task, total=k))
            except BenchmarkError as e:
                fail(str(e))
        err.print(f"{res.trials} trials in {time.perf_counter() - t0:.0f} s")
        typer.echo((out / "table.md").read_text(encoding="utf-8") if (out / "table.md").exists() else "")
        for name in ("trials.json", "trials.csv", "table.md", "figure.png", "summary.json"):
            typer.echo(f"{name}: {out / name}")
        if res.errors:
            for e in res.errors:
                err.print(f"[bold red]error:[/] {e}")
            raise typer.Exit(1)
