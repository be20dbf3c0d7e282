"""`handover session run` (one participant's session, resumable) and `handover simulate` (the main job)."""
from __future__ import annotations

import os
from enum import Enum
from pathlib import Path
from typing import Optional

import typer

from study.console import err_console as err
from study.console import fail

session_app = typer.Typer(name="session", help="Run a participant's session (resumable after any stop).",
                          no_args_is_help=True)


class RobotOpt(str, Enum):
    sim = "sim"
    ur5e = "ur5e"


class SpeechOpt(str, Enum):
    typed = "typed"
    pocketsphinx = "pocketsphinx"
    whisper = "whisper"


class FormsOpt(str, Enum):
    terminal = "terminal"
    web = "web"


class ReceiverOpt(str, Enum):
    simulated = "simulated"
    camera = "camera"
    replay = "replay"


def _build_handover(folder, robot: str, speech: str, receiver: str, grounder: str, skeleton: Path | None,
                    whisper_model: Path | None, seed: int):
    """The chain with the backends the protocol (or the command line) names, built by the shared factories."""
    from pipeline.backends import make_executor, make_intent_stage, make_receiver
    from pipeline.handover import Handover

    lab = folder.loaded.lab
    rec = make_receiver(receiver, lab, seed=seed, skeleton=skeleton)
    executor = make_executor(robot, lab, lab_source=str(folder.loaded.lab_path))
    stage = make_intent_stage(speech, grounder, whisper_model=whisper_model)
    return Handover(lab, stage, rec, executor, folder.loaded.catalogue)


@session_app.command("run")
def run(
    study: Path = typer.Option(..., "--study", help="Study folder (from 'handover study init' and 'handover design')."),
    participant: str = typer.Option(..., "--participant", help="Participant ID of the design, e.g. P07."),
    robot: Optional[RobotOpt] = typer.Option(None, "--robot", help="Robot backend (default: the protocol's)."),
    speech: Optional[SpeechOpt] = typer.Option(None, "--speech", help="How requests are heard (default: the protocol's)."),
    receiver: Optional[ReceiverOpt] = typer.Option(None, "--receiver", help="Receiver keypoints (default: the protocol's)."),
    skeleton: Optional[Path] = typer.Option(None, "--skeleton", help="Keypoint file for --receiver replay."),
    whisper_model: Optional[Path] = typer.Option(None, "--whisper-model", help="Local faster-whisper model folder."),
    record: bool = typer.Option(False, "--record", help="Keep a rerun recording (.rrd) of every trial next to the log."),
    simulated_participant: bool = typer.Option(
        False, "--simulated-participant", help="An unattended run: a simulated participant and experimenter."),
    seed: int = typer.Option(1, "--seed", help="Seed of the simulated participant (with --simulated-participant)."),
    forms: FormsOpt = typer.Option(FormsOpt.terminal, "--forms", help="Where the participant answers consent, "
                                   "demographics and questionnaires: at the terminal, or on the tablet page (web)."),
    form_host: str = typer.Option("127.0.0.1", "--form-host", help="With --forms web: address the page listens on "
                                  "(0.0.0.0 for a tablet on the lab's network)."),
    form_port: int = typer.Option(0, "--form-port", help="With --forms web: port (0 picks a free one; a fixed one "
                                  "keeps the tablet's address across a restart)."),
) -> None:
    """Run, or resume, one participant's session: consent, demographics, the blocks of the design
    (placement, trials, outcome), the questionnaires after each block.

    Killed at any point and started again with the same command, it resumes at the first
    unfinished step; a finished session says so and changes nothing.
    """
    from pipeline.errors import PipelineError
    from protocols.loading import ProtocolError
    from study.design import DesignError
    from study.folder import StudyFolderError, open_study
    from study.ids import check_participant_id
    from study.session.runner import SessionRunner
    from study.store import LogDamaged, LogLocked

    try:
        check_participant_id(participant)
        folder = open_study(study)
        if not folder.has_design:
            fail(f"{study}: no design yet; run 'handover design --study {study} --participants N --seed S' first")
        from study.design_io import read_design

        if participant not in read_design(folder.root).scheduled_participants():
            fail(f"--participant: {participant} is not in the design of {study}")
        b = folder.protocol.backends
        chosen = {"robot": (robot.value if robot else b.robot), "speech": (speech.value if speech else b.speech),
                  "receiver": (receiver.value if receiver else b.receiver), "grounder": b.grounder}
        if simulated_participant and forms == FormsOpt.web:
            fail("--forms web is for a real participant; a simulated one answers in code")
        if simulated_participant and chosen["speech"] != "typed":
            fail("--simulated-participant speaks in text: use --speech typed")
        err.print(f"loading the pipeline ({', '.join(f'{k} {v}' for k, v in chosen.items())}) ...")
        handover = _build_handover(folder, chosen["robot"], chosen["speech"], chosen["receiver"], chosen["grounder"],
                                   skeleton, whisper_model, seed)
        record_fn = None
        if record:
            from study.recording import record_trial as record_fn
        if simulated_participant:
            from study.simulated.participant import SimulatedParticipant, UnattendedExperimenter, participant_seed

            p = SimulatedParticipant(participant, participant_seed(seed, participant), folder.loaded.lab,
                                     folder.loaded.catalogue)
            runner = SessionRunner(folder, participant, handover, p, UnattendedExperimenter(err.print),
                                   backends=chosen, receiver_for=p.receiver if chosen["receiver"] == "simulated" else None,
                                   record_trial=record_fn, simulated=True)
        else:
            from study.session.terminal import TerminalExperimenter, TerminalParticipant

            mode = "typed" if chosen["speech"] == "typed" else "microphone"
            person = TerminalParticipant(folder.loaded, speech=mode)
            if forms == FormsOpt.web:
                from study.forms.participant import WebParticipant

                person = WebParticipant(person, host=form_host, port=form_port)
                try:
                    person.start()  # the address is taken now, not in the middle of the session
                except OSError as e:
                    fail(f"--form-port: {e}")
            runner = SessionRunner(folder, participant, handover, person,
                                   TerminalExperimenter(folder.loaded), backends=chosen, record_trial=record_fn)
        try:
            summary = runner.run()
        finally:
            if hasattr(runner.participant, "close"):
                runner.participant.close()
    except (ProtocolError, StudyFolderError, DesignError, LogDamaged, LogLocked, PipelineError, ValueError) as e:
        fail(str(e))
    words = {"finished": "session finished", "withdrawn": "withdrew (the data are kept and marked)",
             "declined": "declined consent", "already_finished": "already finished, nothing changed",
             "already_withdrawn": "withdrew earlier, nothing changed"}
    err.print(f"{summary.participant}: {words.get(summary.status, summary.status)}; {summary.trials_run} trial(s) run, "
              f"{summary.events_written} event(s) logged"
              + (f", {summary.interrupted_marked} interrupted attempt(s) rerun" if summary.interrupted_marked else ""))
    typer.echo(str(folder.root / f"sub-{participant}" / "events.jsonl"))


def register(app: typer.Typer) -> None:
    """Add this capability's commands to the application."""
    app.add_typer(session_app)

    @app.command("simulate")
    def simulate(
        participants: int = typer.Option(30, "--participants", help="Number of simulated participants."),
        seed: int = typer.Option(1, "--seed", help="Seed of the design and of the simulated participants."),
        out: Path = typer.Option(Path("results/simulated"), "--out", help="Study folder to create (or resume)."),
        workers: Optional[int] = typer.Option(None, "--workers", help="Worker processes (default: one per core)."),
        record: bool = typer.Option(False, "--record", help="Keep a rerun recording (.rrd) of every trial."),
        protocol: Optional[Path] = typer.Option(None, "--protocol", help="Study protocol (default: the paper's study)."),
    ) -> None:
        """The main job: a whole simulated study, on this machine, with no hardware and no network.

        Design -> unattended sessions (simulated participants, the simulated UR5e, simulated
        receivers, the real pipeline with each condition's constraints) -> export of the logs
        -> the paper's analysis (Table I, Table II, Fig. 4, report.md) in OUT/analysis/.
        Started again on the same folder it resumes where it stopped.
        """
        import time

        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        from protocols.loading import ProtocolError
        from study.design import DesignError
        from study.folder import StudyFolderError
        from study.simulate import SimulationError, simulate_study

        if participants < 1:
            fail("--participants must be at least 1")
        if workers is not None and workers < 1:
            fail("--workers must be at least 1")
        t0 = time.perf_counter()
        n_workers = workers or os.cpu_count() or 1
        err.print(f"simulating {participants} participants (seed {seed}) on {min(n_workers, participants)} "
                  f"worker process(es) into {out}")
        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                      console=err, transient=False) as progress:
            task = progress.add_task("handovers", total=None)
            try:
                res = simulate_study(out, participants, seed, workers=workers, record=record, protocol=protocol,
                                     on_trial=lambda n: progress.advance(task, n),
                                     on_total=lambda n: progress.update(task, total=n))
            except (ProtocolError, StudyFolderError, DesignError, SimulationError) as e:
                fail(str(e))
        finished = sum(1 for s in res.sessions if s.status in ("finished", "already_finished"))
        err.print(f"{finished} of {res.participants} sessions finished, {res.trials} trials, "
                  f"{time.perf_counter() - t0:.0f} s")
        for label, p in (("study", res.study), ("tables", res.derivatives), ("analysis", res.analysis)):
            if p is not None:
                typer.echo(f"{label}: {p}")
        if res.analysis is not None:
            typer.echo(f"report: {res.analysis / 'report.md'}")
        if res.errors:
            for pid, why in res.errors:
                err.print(f"[bold red]error:[/] {pid}: the session stopped: {why}")
            err.print(f"the logs keep everything recorded; run the same command again to resume {len(res.errors)} "
                      "session(s)")
            raise typer.Exit(1)
