"""The main job: a whole simulated study, design -> unattended sessions -> export -> analysis.

`simulate_study` creates (or resumes) a study folder, generates the design once, runs
every participant's session with a simulated participant, the simulated UR5e and
simulated receivers, spread over worker processes (each loads the language model
once), then exports the logs and runs the paper's analysis on them. Re-running it on
the same folder resumes: finished sessions are left as they are.
"""
from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

logger = logging.getLogger(__name__)


class SimulationError(ValueError):
    """A simulation that cannot start or resume as asked (the message says why)."""


@dataclass(frozen=True)
class SimulationResult:
    study: Path
    participants: int
    trials: int
    sessions: tuple  # SessionSummary per participant
    derivatives: Path | None
    analysis: Path | None
    errors: tuple[tuple[str, str], ...] = ()  # (participant, what stopped the session) for sessions that crashed


# ---------------------------------------------------------------------- one worker process
_WORKER: dict = {}


def _worker_init(study_dir: str, seed: int, record: bool) -> None:
    """Build what every session of this process shares: the study, the pipeline, the model."""
    import threadpoolctl

    threadpoolctl.threadpool_limits(1)
    from pipeline.backends import make_executor, make_intent_stage, make_receiver
    from pipeline.handover import Handover
    from study.folder import open_study

    folder = open_study(study_dir)
    lab = folder.loaded.lab
    handover = Handover(lab, make_intent_stage("typed", "embedded"), make_receiver("simulated", lab, seed=seed),
                        make_executor("sim", lab), folder.loaded.catalogue)
    _WORKER.update(folder=folder, handover=handover, seed=seed, record=record)


def _run_one(participant_id: str, progress=None):
    from study.recording import record_trial
    from study.session.runner import SessionRunner
    from study.simulated.participant import SimulatedParticipant, UnattendedExperimenter, participant_seed

    w = _WORKER
    folder, handover = w["folder"], w["handover"]
    p = SimulatedParticipant(participant_id, participant_seed(w["seed"], participant_id), folder.loaded.lab,
                             folder.loaded.catalogue)
    experimenter = _CountingExperimenter(UnattendedExperimenter(), progress)
    runner = SessionRunner(folder, participant_id, handover, p, experimenter,
                           backends={"robot": "sim", "speech": "typed", "receiver": "simulated",
                                     "grounder": "embedded"},
                           receiver_for=p.receiver, simulated=True,
                           record_trial=record_trial if w["record"] else None)
    return runner.run()


class _CountingExperimenter:
    """The unattended experimenter, telling the parent process after each trial (progress bar)."""

    def __init__(self, inner, queue):
        self.inner, self.queue, self.name = inner, queue, inner.name

    def place(self, row):
        return self.inner.place(row)

    def confirm(self, row, attempt, result):
        if self.queue is not None:
            self.queue.put(1)
        return self.inner.confirm(row, attempt, result)

    def paused(self, reason):
        return self.inner.paused(reason)

    def notify(self, message):
        self.inner.notify(message)


# ---------------------------------------------------------------------- the whole study
def prepare_study(out: Path, participants: int, seed: int, protocol: Path | None = None):
    """Create the study folder and its design, or check that an existing one matches."""
    import json

    from study.design import make_design
    from study.design_io import write_design
    from study.folder import STUDY_FILE, harness_version, init_study, open_study

    out = Path(out)
    if (out / STUDY_FILE).exists():
        folder = open_study(out)
        if folder.has_design:
            meta = json.loads((out / "design.json").read_text(encoding="utf-8"))
            n = len(meta.get("participants", []))
            if meta.get("seed") != seed or n != participants:
                raise SimulationError(
                    f"{out}: holds a simulation with {n} participants and seed {meta.get('seed')}; "
                    f"resume it with those, or choose a new --out for {participants} participants and seed {seed}")
            return folder
    else:
        folder = init_study(out, protocol)
    design = make_design(folder.loaded.design_spec(), participants, seed)
    write_design(folder.root, design, folder.protocol_sha256, harness_version())
    return folder


def simulate_study(
    out: Path,
    participants: int = 30,
    seed: int = 1,
    *,
    workers: int | None = None,
    record: bool = False,
    protocol: Path | None = None,
    analyse: bool = True,
    on_trial: Callable[[int], None] | None = None,
    on_total: Callable[[int], None] | None = None,
) -> SimulationResult:
    """Run the whole simulated study into `out` (a study folder); see the module docstring."""
    from study.design_io import read_design

    folder = prepare_study(out, participants, seed, protocol)
    design = read_design(folder.root)
    ids = list(design.active_participants())
    total = sum(len(design.schedule(p)) for p in ids)
    if on_total is not None:
        on_total(total)
    workers = max(1, min(workers or os.cpu_count() or 1, len(ids)))
    from study.workers import run_spawned

    done, errors = run_spawned([(pid, (pid,)) for pid in ids], _run_one, workers=workers, initializer=_worker_init,
                               initargs=(str(folder.root), seed, record), on_tick=on_trial)
    summaries = [summary for _, summary in done]
    summaries.sort(key=lambda s: s.participant)
    derivatives = analysis = None
    if analyse:
        derivatives, analysis = export_and_analyse(folder.root)
    return SimulationResult(folder.root, len(ids), total, tuple(summaries), derivatives, analysis, tuple(errors))


def export_and_analyse(study_dir: Path) -> tuple[Path, Path]:
    """The tidy tables from the logs (DIR/derivatives) and the paper's analysis of them (DIR/analysis)."""
    from study.export import analyse_study

    return analyse_study(Path(study_dir), Path(study_dir) / "analysis")


__all__ = ["SimulationError", "SimulationResult", "simulate_study", "prepare_study", "export_and_analyse"]
