"""Run (or resume) one participant's session over the design, logging every step before the next.

The runner reads the participant's log, replays it (`study.session.state`), marks an
attempt that a crash cut short as interrupted, and continues at the first unfinished
step. A finished or withdrawn session says so and changes nothing.
"""
from __future__ import annotations

import logging
import random
import zlib
from dataclasses import dataclass, field
from typing import Any, Callable

from pipeline.handover import Handover, TrialResult, TrialSpec
from pipeline.jsonable import to_jsonable
from study.folder import StudyFolder, sha256_file
from study.session.actors import (
    DOES_NOT_FIT, WITHDRAW, Experimenter, FormFiller, Outcome, Participant, TrialContext,
)
from study.session.plan import Step, session_steps
from study.session.state import SessionState, replay
from study.session.record import record_answers, record_consent, record_demographics, record_questionnaire_started
from study.store import EventLog

logger = logging.getLogger(__name__)


class SessionWithdrawn(Exception):
    """The participant withdrew; the session stops with its data kept and marked."""


@dataclass(frozen=True)
class SessionSummary:
    participant: str
    status: str  # finished | withdrawn | already_finished | already_withdrawn | declined
    trials_run: int
    events_written: int
    resumed: bool
    interrupted_marked: int


def trial_seed(participant: str, block: int, trial: int, attempt: int) -> int:
    """A stable seed per attempt (the same after a resume, different for a rerun)."""
    return zlib.crc32(f"{participant}:{block}:{trial}:{attempt}".encode()) & 0x7FFFFFFF


def item_order(participant: str, block: int, questionnaire: str, items: list[str], shuffled: bool) -> tuple[list[str], int]:
    """The administration order of a questionnaire's items (seeded per participant and block)."""
    seed = zlib.crc32(f"items:{participant}:{block}:{questionnaire}".encode()) & 0x7FFFFFFF
    order = list(items)
    if shuffled:
        random.Random(seed).shuffle(order)
    return order, seed


@dataclass
class SessionRunner:
    """The state machine of one session; `run()` performs every step not yet in the log."""

    folder: StudyFolder
    participant_id: str
    handover: Handover
    participant: Participant
    experimenter: Experimenter
    backends: dict[str, str] = field(default_factory=dict)
    receiver_for: Callable[[TrialContext], Any] | None = None  # a per-trial receiver (simulated bodies)
    record_trial: Callable[[EventLog, int, TrialResult, Handover], dict | None] | None = None
    simulated: bool = False

    def __post_init__(self) -> None:
        from study.design_io import read_design

        self.design = read_design(self.folder.root)
        self.schedule = self.design.schedule(self.participant_id)
        self.protocol = self.folder.protocol
        self.questionnaires = {q.name: q for q in self.folder.loaded.questionnaires}
        self.items = {name: [i.id for i in q.items] for name, q in self.questionnaires.items()}
        self.steps = session_steps(self.schedule, list(self.questionnaires))

    # ------------------------------------------------------------------ main loop
    def run(self) -> SessionSummary:
        with EventLog.open(self.folder.root, self.participant_id, repair=True) as log:
            repaired = log.torn_tail is not None
            events = log.events() if log.path.exists() else []
            state = replay(events)
            resumed = bool(events)
            if state.finished:
                self.experimenter.notify(f"{self.participant_id}: the session is finished; nothing to do")
                return SessionSummary(self.participant_id, "already_finished", 0, 0, resumed, 0)
            if state.withdrawn:
                self.experimenter.notify(f"{self.participant_id}: withdrew ({state.withdrawn}); nothing to do")
                return SessionSummary(self.participant_id, "already_withdrawn", 0, 0, resumed, 0)
            start = log.next_seq
            log.append("session_started", {
                "participant": self.participant_id, "resumed": resumed, "repaired_torn_tail": repaired,
                "protocol_sha256": self.folder.protocol_sha256,
                "design_sha256": sha256_file(self.folder.design_csv), "harness_version": self.folder.info.get(
                    "harness_version", ""), "backends": dict(self.backends), "simulated_participant": self.simulated,
            })
            if state.demographics:
                from study.store import read_demographics

                self._hand_from(read_demographics(self.folder.root, self.participant_id) or {})
            marked = 0
            for (b, t), tl in sorted(state.trials.items()):
                if tl.open_attempt is not None:
                    log.append("trial_interrupted", {"block": b, "trial": t, "attempt": tl.open_attempt})
                    tl.interrupted.append(tl.open_attempt)
                    tl.open_attempt = None
                    marked += 1
            logger.info("%s: session %s at event %d", self.participant_id, "resumed" if resumed else "started", start)
            if marked:
                self.experimenter.notify(f"{marked} trial attempt(s) cut short by the last stop will run again")
            if state.paused:
                log.append("unpause", {"reason": "session resumed"})
            trials_run = 0
            status = "finished"
            try:
                for step in self.steps:
                    if state.done(step, self.items):
                        continue
                    trials_run += self._perform(log, state, step)
                    if state.consent is False:
                        status = "declined"
                        break
            except SessionWithdrawn:
                status = "withdrawn"
            return SessionSummary(self.participant_id, status, trials_run, log.next_seq - start, resumed, marked)

    # ------------------------------------------------------------------ steps
    def _perform(self, log: EventLog, state: SessionState, step: Step) -> int:
        k = step.kind
        if k in ("consent", "demographics", "questionnaire") and isinstance(self.participant, FormFiller):
            from study.forms.steps import fill_step  # the tablet's whole forms (study.forms)

            fill_step(self, log, state, step)
            return 0
        if k == "consent":
            c = self.protocol.consent
            record_consent(log, state, c, bool(self.participant.consent(c.text, c.statements)))
            return 0
        if k == "demographics":
            fields = self.protocol.demographics
            answers = self.participant.demographics(fields)
            record_demographics(log, state, self.folder.root, self.participant_id, answers)
            self._hand_from(answers)
            return 0
        if k == "block_start":
            log.append("block_started", {"block": step.block, "condition": step.condition})
            state.blocks_started.add(step.block)
            # the condition is in the log, not on the screen the participant may read
            n_blocks = len({r.block for r in self.schedule})
            self.experimenter.notify(f"block {step.block} of {n_blocks}")
            return 0
        if k == "trial":
            return self._trial(log, state, step)
        if k == "questionnaire":
            self._questionnaire(log, state, step)
            return 0
        if k == "block_end":
            log.append("block_finished", {"block": step.block, "condition": step.condition})
            state.blocks_finished.add(step.block)
            return 0
        if k == "finish":
            failed = sum(1 for tl in state.trials.values() if tl.final_status == "failed")
            log.append("session_finished", {"trials": len(state.trials), "failed": failed})
            state.finished = True
            self.experimenter.notify(f"{self.participant_id}: session finished")
            return 0
        raise ValueError(f"unknown step {k!r}")

    def _hand_from(self, answers: dict) -> None:
        """A request that names no hand goes to the participant's dominant hand (demographics)."""
        hand = answers.get("handedness") if isinstance(answers, dict) else None
        if hand in ("left", "right") and not self.simulated:
            self.participant.receiving_hand = hand

    def _withdraw(self, log: EventLog, state: SessionState, at: str, reason: str = "participant withdrew") -> None:
        log.append("withdrawal", {"reason": reason, "at": at})
        state.withdrawn = reason
        raise SessionWithdrawn(reason)

    def _pause(self, log: EventLog, state: SessionState, at: str) -> None:
        if not self._paused_and_continued(log, at):
            self._withdraw(log, state, at)

    def _paused_and_continued(self, log: EventLog, at: str) -> bool:
        """Log the pause, wait for the experimenter; False when the participant withdraws instead."""
        log.append("pause", {"reason": f"experimenter paused at {at}"})
        if self.experimenter.paused(at) == "withdraw":
            return False
        log.append("unpause", {"reason": "experimenter continued"})
        return True

    def _trial(self, log: EventLog, state: SessionState, step: Step) -> int:
        row = step.row
        tl = state.trial(step.block, step.trial)
        runs = 0
        while tl.final_status is None:
            if not tl.placed:
                while True:
                    action = self.experimenter.place(row)
                    if action == "withdraw":
                        self._withdraw(log, state, step.label)
                    if action == "pause":
                        self._pause(log, state, step.label)
                        continue
                    break
                log.append("scene_placed", {"block": row.block, "trial": row.trial, "scene": list(row.scene),
                                            "slots": list(row.slots)})
                tl.placed = True
            attempt = tl.attempts + 1
            seed = trial_seed(self.participant_id, row.block, row.trial, attempt)
            ctx = TrialContext(row, attempt, seed)
            where = {"block": row.block, "trial": row.trial, "attempt": attempt}
            log.append("trial_started", {**where, "condition": row.condition, "target": row.target,
                                         "scene": list(row.scene), "slots": list(row.slots), "seed": seed,
                                         "rerun": bool(tl.interrupted)})
            tl.attempts, tl.open_attempt = attempt, attempt
            result = self._run_pipeline(log, ctx, where)
            extra = self.record_trial(log, log.next_seq, result, self.handover) if self.record_trial else None
            record = to_jsonable(result)
            log.append("trial_result", {**where, "result": record, "recording": extra})
            tl.results[attempt] = record
            runs += 1
            intent_correct = result.object_id == row.target
            outcome = self.experimenter.confirm(row, attempt, result)
            while outcome.status == "pause":  # the verdict waits for the pause: asked again on continuing
                if not self._paused_and_continued(log, step.label):
                    outcome = Outcome("withdraw")
                    break
                outcome = self.experimenter.confirm(row, attempt, result)
            if outcome.status == "withdraw":
                log.append("trial_outcome", {**where, "status": "failed", "reason": "participant withdrew",
                                             "intent_correct": intent_correct, "success": result.success,
                                             "confirmed_by": self.experimenter.name})
                self._withdraw(log, state, step.label)
            status = outcome.status if outcome.status in ("completed", "failed", "repeated") else (
                "completed" if result.success else "failed")
            data = {**where, "status": status, "reason": outcome.reason, "intent_correct": intent_correct,
                    "success": bool(result.success), "confirmed_by": self.experimenter.name}
            log.append("trial_outcome", data)
            logger.info("%s block %d trial %d attempt %d: %s (%s, %s)", self.participant_id, row.block, row.trial,
                        attempt, status, result.object_id, result.failure or "no failure")
            tl.outcomes[attempt], tl.outcome_data[attempt], tl.open_attempt = status, data, None
        return runs

    def _run_pipeline(self, log: EventLog, ctx: TrialContext, where: dict) -> TrialResult:
        row = ctx.row
        cond = self.protocol.condition(row.condition)
        spec = TrialSpec(scene=tuple(row.scene), slots=tuple(row.slots), condition=row.condition,
                         constraints=cond.constraints, policy=cond.policy, seed=ctx.seed,
                         default_hand=self.participant.receiving_hand, hand_prior=cond.receiving_hand_prior)
        request = self.participant.request(ctx)
        text, audio = (request, None) if isinstance(request, str) else ("", self._store_audio(log, request))
        log.append("request_heard", {**where, "text": text, "audio": audio})

        def on_event(kind: str, record: object) -> None:
            if kind == "intent":
                log.append("intent", {**where, "intent": to_jsonable(record)})
            elif kind == "clarification":
                r = to_jsonable(record)
                log.append("clarification", {**where, **r})
            elif kind in ("keypoints", "grasp", "stage"):
                log.append("trial_stage", {**where, "stage": kind, "record": to_jsonable(record)})

        receiver = self.receiver_for(ctx) if self.receiver_for is not None else None
        return self.handover.run(spec, request, lambda q, c: self.participant.answer(ctx, q, c),
                                 on_event=on_event, receiver=receiver)

    def _store_audio(self, log: EventLog, utterance) -> dict:
        from pipeline.intent.wav import to_wav_bytes

        att = log.write_attachment(log.next_seq, "request_audio", "wav", to_wav_bytes(utterance))
        return att.to_dict()

    def _questionnaire(self, log: EventLog, state: SessionState, step: Step) -> None:
        key = (step.block, step.questionnaire)
        q = self.questionnaires[step.questionnaire]
        order = state.item_orders.get(key)
        if order is None:
            order, seed = item_order(self.participant_id, step.block, q.name, self.items[q.name],
                                     self.protocol.questionnaires.item_order == "shuffled")
            record_questionnaire_started(log, state, step.block, step.condition, q.name, order, seed)
        got = state.answers.setdefault(key, {})
        todo = [i for i in order if i not in got]
        rating = self.participant.rate(step.block, q, todo, state.block_results(step.block))
        if rating.batch:
            answers = {i: _checked(q, i, rating.answer(i)) for i in todo}
            record_answers(log, state, step.block, step.condition, q.name, answers)
            return
        for i in todo:
            given = rating.answer(i)
            if given == WITHDRAW:  # answers given so far stay logged; the rest are 'withdrawn'
                self._withdraw(log, state, step.label)
            record_answers(log, state, step.block, step.condition, q.name, {i: _checked(q, i, given)})


def _checked(q, item_id: str, answer) -> int | str:
    """An answer the questionnaire allows (the actors re-ask; this guards the log)."""
    if answer == DOES_NOT_FIT and q.does_not_fit is not None:
        return DOES_NOT_FIT
    if isinstance(answer, bool) or not isinstance(answer, int) or not q.scale.min <= answer <= q.scale.max:
        raise ValueError(f"{q.name}: {item_id}: answer {answer!r} is not on the scale "
                         f"{q.scale.min}..{q.scale.max}" + (" or does not fit" if q.does_not_fit else ""))
    return int(answer)
