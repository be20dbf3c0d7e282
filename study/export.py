"""Tidy tables from a study's event logs: participants, trials, items and scores.

Everything is derived from the logs (`sub-<ID>/events.jsonl`, the types in
docs/session-events.md), checked against the frozen protocol and the design:
`export_tables` is pure (events in, `StudyExport` out); `export_study` is the edge that
reads a study folder, refuses damaged logs, and writes the files through
`study.export_files` (deterministic bytes, moved into place as a whole). Missing
questionnaire answers keep their reason (`MISSING_REASONS`) instead of one blank.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace
from datetime import datetime
from pathlib import Path
from typing import Any

import pandas as pd

from study.store_format import Event

logger = logging.getLogger(__name__)

EXPORT_SCHEMA = "handover.export.v1"
DERIVATIVES = "derivatives"
TABLES: tuple[str, ...] = ("participants", "trials", "items", "scores")

PARTICIPANT_STATUSES = ("completed", "withdrawn", "in_progress")
TRIAL_STATUSES = ("completed", "failed", "interrupted", "repeated")
FINAL_STATUSES = ("completed", "failed")
OUTCOME_STATUSES = ("completed", "failed", "repeated")
#: Why an item has no answer: the log says which (`pending`: an in-progress session has not reached it yet).
MISSING_REASONS = ("not_asked", "skipped", "does_not_fit", "withdrawn", "pending")
DOES_NOT_FIT = "does_not_fit"

PARTICIPANT_COLUMNS: tuple[str, ...] = (
    "participant", "status", "consent", "simulated", "sessions", "condition_order", "blocks_finished",
    "trials_done", "trials_failed", "attempts", "interrupted", "repeated", "withdrawal_reason",
    "withdrawal_at", "duration_s",
)
TRIAL_COLUMNS: tuple[str, ...] = (
    "participant", "block", "condition", "trial", "target", "attempt", "status", "rerun", "request_text",
    "intent_object", "intent_correct", "clarified", "clarifications", "success", "pipeline_success",
    "first_failure", "failure_kind", "outcome_reason", "confirmed_by", "reasoning_s", "execution_s",
    "min_clearance_m", "usage_region_covered", "grasp_id", "hand", "seed",
    # the objective checks of the trial (pipeline.evaluation; blank: no grasp was chosen)
    "check_stability", "check_plan", "check_reach", "check_affordance", "check_safe", "check_first_failure",
    "check_success", "width_m", "min_gripper_hand_clearance_m", "min_arm_hand_clearance_m", "finger_usage_share",
    "reach_gap_m", "plan_s", "exec_s",
)
ITEM_COLUMNS: tuple[str, ...] = (
    "participant", "condition", "block", "questionnaire", "item", "position", "response", "missing_reason",
)
SCORE_COLUMNS: tuple[str, ...] = ("participant", "condition", "measure", "score")


class ExportError(ValueError):
    """A study whose logs cannot be exported; the message names the participant, file and line."""


@dataclass(frozen=True)
class ParticipantLog:
    """One participant's events as read from the log, and the demographic answers the log points to."""

    participant: str
    events: tuple[Event, ...]
    demographics: dict[str, Any] | None = None
    source: str = ""  # the log's path, for messages


@dataclass(frozen=True)
class StudyExport:
    """The four tables, their codebooks, the Psych-DS description and where they came from."""

    tables: dict[str, pd.DataFrame]
    codebooks: dict[str, dict[str, Any]]
    dataset_description: dict[str, Any]
    provenance: dict[str, Any]
    notices: tuple[str, ...] = ()


# --------------------------------------------------------------------------- reading events
def _natural(pid: str) -> tuple[int, str]:
    digits = "".join(ch for ch in pid if ch.isdigit())
    return (int(digits) if digits else 0, pid)


class _Reader:
    """Typed access to event data, every error naming participant, line and event type."""

    def __init__(self, participant: str):
        self.participant = participant

    def where(self, ev: Event) -> str:
        return f"participant {self.participant}: line {ev.seq + 1} ({ev.type})"

    def fail(self, ev: Event, message: str) -> ExportError:
        return ExportError(f"{self.where(ev)}: {message}")

    def get(self, ev: Event, key: str, kind: type | tuple[type, ...], *, optional: bool = False) -> Any:
        if key not in ev.data:
            if optional:
                return None
            raise self.fail(ev, f"field {key!r} missing")
        value = ev.data[key]
        if value is None and optional:
            return None
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if (isinstance(value, bool) and bool not in kinds) or not isinstance(value, kinds):
            names = " or ".join(k.__name__ for k in kinds)
            raise self.fail(ev, f"field {key!r} must be {names} (got {value!r})")
        return value

    def positive(self, ev: Event, key: str) -> int:
        value = self.get(ev, key, int)
        if value < 1:
            raise self.fail(ev, f"field {key!r} must be 1 or more (got {value})")
        return value


@dataclass
class _Attempt:
    block: int
    trial: int
    attempt: int
    line: int
    condition: str
    target: str
    seed: int | None
    rerun: bool
    request_text: str | None = None
    intent_object: str | None = None
    clarifications: int = 0
    result: Any = None  # pipeline.handover.TrialResult
    outcome: dict[str, Any] | None = None
    interrupted: bool = False

    @property
    def status(self) -> str:
        return self.outcome["status"] if self.outcome is not None else "interrupted"


@dataclass
class _Session:
    """What one participant's log says, folded once; the tables are read off it."""

    participant: str
    consent: bool | None = None
    sessions: int = 0
    simulated: bool = False
    protocol_hashes: set[str] = field(default_factory=set)
    demographics: dict[str, Any] | None = None
    blocks: dict[int, str] = field(default_factory=dict)  # block -> condition (block_started)
    blocks_finished: set[int] = field(default_factory=set)
    attempts: dict[tuple[int, int, int], _Attempt] = field(default_factory=dict)
    item_orders: dict[tuple[int, str], list[str]] = field(default_factory=dict)
    answers: dict[tuple[int, str], dict[str, Any]] = field(default_factory=dict)
    answer_conditions: dict[tuple[int, str], str] = field(default_factory=dict)
    withdrawal: tuple[str, str] | None = None  # (reason, at)
    finished: bool = False
    first_time: str | None = None
    last_time: str | None = None

    @property
    def status(self) -> str:
        if self.withdrawal is not None:
            return "withdrawn"
        return "completed" if self.finished else "in_progress"


def _intent_object(value: Any) -> str | None:
    return value.get("object") if isinstance(value, dict) and isinstance(value.get("object"), str) else None


def fold_session(log: ParticipantLog, questionnaires: dict[str, Any]) -> _Session:
    """Replay one participant's events into a `_Session`; ExportError on data the contract does not allow."""
    from pipeline.handover import TrialResult
    from pipeline.jsonable import from_jsonable

    r = _Reader(log.participant)
    s = _Session(log.participant, demographics=log.demographics)
    current: dict[tuple[int, int], int] = {}  # (block, trial) -> attempt last started

    def attempt_of(ev: Event) -> _Attempt:
        key = (r.positive(ev, "block"), r.positive(ev, "trial"), r.positive(ev, "attempt"))
        if key not in s.attempts:
            raise r.fail(ev, f"block {key[0]}, trial {key[1]}, attempt {key[2]} was never started (no trial_started before it)")
        return s.attempts[key]

    for ev in log.events:
        d, t = ev.data, ev.type
        s.first_time = s.first_time or ev.time
        s.last_time = ev.time
        if t == "session_started":
            s.sessions += 1
            if r.get(ev, "participant", str) != log.participant:
                raise r.fail(ev, f"participant is {d['participant']!r}, but the log is {log.participant}'s")
            s.protocol_hashes.add(r.get(ev, "protocol_sha256", str))
            s.simulated = s.simulated or bool(r.get(ev, "simulated_participant", bool, optional=True))
        elif t == "consent":
            s.consent = r.get(ev, "agreed", bool)
        elif t == "block_started":
            s.blocks[r.positive(ev, "block")] = r.get(ev, "condition", str)
        elif t == "block_finished":
            s.blocks_finished.add(r.positive(ev, "block"))
        elif t == "trial_started":
            key = (r.positive(ev, "block"), r.positive(ev, "trial"), r.positive(ev, "attempt"))
            if key in s.attempts:
                raise r.fail(ev, f"block {key[0]}, trial {key[1]}, attempt {key[2]} started a second time "
                                 f"(first at line {s.attempts[key].line})")
            s.attempts[key] = _Attempt(
                block=key[0], trial=key[1], attempt=key[2], line=ev.seq + 1,
                condition=r.get(ev, "condition", str), target=r.get(ev, "target", str),
                seed=r.get(ev, "seed", int, optional=True), rerun=bool(r.get(ev, "rerun", bool, optional=True)),
            )
            current[key[:2]] = key[2]
        elif t == "request_heard":
            attempt_of(ev).request_text = r.get(ev, "text", str, optional=True)
        elif t == "intent":
            attempt_of(ev).intent_object = _intent_object(d.get("intent"))
        elif t == "clarification":
            a = attempt_of(ev)
            a.clarifications += 1
            a.intent_object = _intent_object(d.get("intent")) or a.intent_object
        elif t == "trial_result":
            a = attempt_of(ev)
            try:
                a.result = from_jsonable(TrialResult, r.get(ev, "result", dict))
            except ExportError:
                raise
            except (TypeError, ValueError, KeyError) as exc:
                raise r.fail(ev, f"field 'result' does not load as a TrialResult ({exc})") from None
        elif t == "trial_outcome":
            a = attempt_of(ev)
            if a.outcome is not None:
                raise r.fail(ev, f"a second outcome for block {a.block}, trial {a.trial}, attempt {a.attempt}")
            status = r.get(ev, "status", str)
            if status not in OUTCOME_STATUSES:
                raise r.fail(ev, f"status {status!r} is not one of {', '.join(OUTCOME_STATUSES)}")
            a.outcome = {
                "status": status, "reason": r.get(ev, "reason", str, optional=True),
                "intent_correct": r.get(ev, "intent_correct", bool), "success": r.get(ev, "success", bool),
                "confirmed_by": r.get(ev, "confirmed_by", str, optional=True),
            }
        elif t == "trial_interrupted":
            a = attempt_of(ev)
            if a.outcome is not None:
                raise r.fail(ev, f"attempt {a.attempt} of block {a.block}, trial {a.trial} already has an outcome")
            a.interrupted = True
        elif t == "questionnaire_started":
            key = (r.positive(ev, "block"), _questionnaire(r, ev, questionnaires))
            order = r.get(ev, "item_order", list)
            known = {i.id for i in questionnaires[key[1]].items}
            for item in order:
                if item not in known:
                    raise r.fail(ev, f"item_order lists {item!r}, which is not an item of {key[1]}")
            s.item_orders[key] = list(order)
            s.answer_conditions[key] = r.get(ev, "condition", str)
        elif t == "questionnaire_answers":
            key = (r.positive(ev, "block"), _questionnaire(r, ev, questionnaires))
            answers = r.get(ev, "answers", dict)
            q = questionnaires[key[1]]
            order = s.item_orders.get(key)
            for item, value in answers.items():
                _check_answer(r, ev, q, item, value, order)
            s.answers.setdefault(key, {}).update(answers)
            s.answer_conditions.setdefault(key, r.get(ev, "condition", str))
        elif t == "withdrawal":
            s.withdrawal = (r.get(ev, "reason", str, optional=True) or "", r.get(ev, "at", str, optional=True) or "")
        elif t == "session_finished":
            s.finished = True
    _check_attempts(r, s)
    return s


def _questionnaire(r: _Reader, ev: Event, questionnaires: dict[str, Any]) -> str:
    name = r.get(ev, "questionnaire", str)
    if name not in questionnaires:
        known = ", ".join(dict.fromkeys(q.name for q in questionnaires.values()))
        raise r.fail(ev, f"questionnaire {name!r} is not one of the protocol's ({known})")
    return questionnaires[name].name


def _check_answer(r: _Reader, ev: Event, q: Any, item: str, value: Any, order: list[str] | None) -> None:
    if item not in {i.id for i in q.items}:
        raise r.fail(ev, f"answer to {item!r}, which is not an item of {q.name}")
    if order is not None and item not in order:
        raise r.fail(ev, f"answer to {item!r}, which the questionnaire_started event did not list as asked")
    if value is None or (value == DOES_NOT_FIT and q.does_not_fit is not None):
        return
    if value == DOES_NOT_FIT:
        raise r.fail(ev, f"{item}: 'does_not_fit', but {q.name} has no does-not-fit option")
    if isinstance(value, bool) or not isinstance(value, int) or not q.scale.min <= value <= q.scale.max:
        raise r.fail(ev, f"{item}: answer {value!r} is not a whole number on {q.name}'s scale "
                         f"{q.scale.min:g}..{q.scale.max:g} (or {DOES_NOT_FIT!r})")


def _check_attempts(r: _Reader, s: _Session) -> None:
    """One completed/failed attempt per trial, nothing started after it."""
    by_trial: dict[tuple[int, int], list[_Attempt]] = {}
    for a in s.attempts.values():
        by_trial.setdefault((a.block, a.trial), []).append(a)
    for (block, trial), attempts in by_trial.items():
        attempts.sort(key=lambda a: a.attempt)
        finals = [a for a in attempts if a.status in FINAL_STATUSES]
        if len(finals) > 1:
            raise ExportError(f"participant {r.participant}: block {block}, trial {trial} has {len(finals)} final "
                              f"outcomes (attempts {', '.join(str(a.attempt) for a in finals)}, lines "
                              f"{', '.join(str(a.line) for a in finals)}); a trial ends once")
        if finals and attempts[-1] is not finals[0]:
            late = attempts[-1]
            raise ExportError(f"participant {r.participant}: line {late.line}: block {block}, trial {trial}, attempt "
                              f"{late.attempt} started after attempt {finals[0].attempt} ended as {finals[0].status}")


# --------------------------------------------------------------------------- tables
def _frame(rows: list[dict[str, Any]], columns: tuple[str, ...]) -> pd.DataFrame:
    """Object columns keep each cell's Python type (an int stays an int next to a blank)."""
    return pd.DataFrame({c: pd.Series([row.get(c) for row in rows], dtype=object) for c in columns})


def _seconds_between(first: str | None, last: str | None) -> float | None:
    if not first or not last:
        return None
    return round((datetime.fromisoformat(last) - datetime.fromisoformat(first)).total_seconds(), 6)


def participants_table(sessions: list[_Session], design_rows: dict[str, list[Any]], demographic_fields: list[Any]
                       ) -> pd.DataFrame:
    """One row per participant with a log: status, counts, condition order, demographics."""
    columns = PARTICIPANT_COLUMNS + tuple(f.id for f in demographic_fields)
    rows = []
    for s in sessions:
        order: dict[int, str] = {}
        for row in design_rows.get(s.participant, []):
            order.setdefault(row.block, row.condition)
        attempts = list(s.attempts.values())
        row = {
            "participant": s.participant, "status": s.status, "consent": s.consent, "simulated": s.simulated,
            "sessions": s.sessions, "condition_order": ";".join(order[b] for b in sorted(order)),
            "blocks_finished": len(s.blocks_finished),
            "trials_done": sum(a.status in FINAL_STATUSES for a in attempts),
            "trials_failed": sum(a.status == "failed" for a in attempts),
            "attempts": len(attempts), "interrupted": sum(a.status == "interrupted" for a in attempts),
            "repeated": sum(a.status == "repeated" for a in attempts),
            "withdrawal_reason": s.withdrawal[0] if s.withdrawal else None,
            "withdrawal_at": s.withdrawal[1] if s.withdrawal else None,
            "duration_s": _seconds_between(s.first_time, s.last_time),
        }
        answers = s.demographics or {}
        for f in demographic_fields:
            row[f.id] = answers.get(f.id)
        rows.append(row)
    return _frame(rows, columns)


def _trial_row(pid: str, a: _Attempt) -> dict[str, Any]:
    res, out = a.result, a.outcome or {}
    execution = getattr(res, "execution", None)
    grasp = getattr(res, "grasp", None)
    intent_object = a.intent_object
    if res is not None and res.intent is not None:
        intent_object = res.intent.object
    request = a.request_text if a.request_text is not None else (res.request_text if res is not None else None)
    clearance = None if execution is None else execution.min_clearance_m
    return {
        "participant": pid, "block": a.block, "condition": a.condition, "trial": a.trial, "target": a.target,
        "attempt": a.attempt, "status": a.status, "rerun": a.rerun, "request_text": request,
        "intent_object": intent_object, "intent_correct": out.get("intent_correct"),
        "clarified": a.clarifications > 0, "clarifications": a.clarifications, "success": out.get("success"),
        "pipeline_success": None if res is None else res.success,
        "first_failure": None if res is None else res.failure_stage,
        "failure_kind": None if res is None else res.failure_kind,
        "outcome_reason": out.get("reason"), "confirmed_by": out.get("confirmed_by"),
        "reasoning_s": None if res is None else float(res.reasoning_s),
        "execution_s": None if res is None or execution is None else float(res.execution_s),
        "min_clearance_m": None if clearance is None or clearance != clearance else float(clearance),
        "usage_region_covered": None if grasp is None else grasp.usage_region_covered,
        "grasp_id": None if grasp is None else grasp.selected_id,
        "hand": None if res is None else (res.hand_side or (grasp.side if grasp is not None else None)),
        "seed": a.seed,
        **_check_cells(None if res is None else getattr(res, "metrics", None)),
    }


def _finite(v: Any) -> float | None:
    return None if v is None or v != v or v in (float("inf"), float("-inf")) else float(v)


def _check_cells(m: Any) -> dict[str, Any]:
    """The objective checks' columns of a trial row (all blank when the trial has none)."""
    flags = ("stability", "plan", "reach", "affordance", "safe")
    if m is None:
        return {f"check_{c}": None for c in (*flags, "first_failure", "success")} | {
            k: None for k in ("width_m", "min_gripper_hand_clearance_m", "min_arm_hand_clearance_m",
                              "finger_usage_share", "reach_gap_m", "plan_s", "exec_s")}
    return {**{f"check_{c}": getattr(m, c) for c in flags}, "check_first_failure": m.first_failure,
            "check_success": m.success, "width_m": _finite(m.width_m),
            "min_gripper_hand_clearance_m": _finite(m.min_gripper_hand_clearance_m),
            "min_arm_hand_clearance_m": _finite(m.min_arm_hand_clearance_m),
            "finger_usage_share": _finite(m.finger_usage_share), "reach_gap_m": _finite(m.reach_gap_m),
            "plan_s": _finite(m.plan_s), "exec_s": _finite(m.exec_s)}


def trials_table(sessions: list[_Session]) -> pd.DataFrame:
    """One row per attempt; each trial that was run has exactly one `completed` or `failed` row."""
    rows = [_trial_row(s.participant, s.attempts[k]) for s in sessions for k in sorted(s.attempts)]
    return _frame(rows, TRIAL_COLUMNS)


def _missing_reason(s: _Session, block: int, started: bool, asked: bool) -> str:
    if started and not asked:
        return "not_asked"
    if s.withdrawal is not None and block not in s.blocks_finished:
        return "withdrawn"
    moved_on = block in s.blocks_finished or s.finished or any(b > block for b in s.blocks)
    if not moved_on:
        return "pending"
    return "skipped" if started else "not_asked"


def items_table(sessions: list[_Session], design_rows: dict[str, list[Any]], questionnaires: list[Any]) -> pd.DataFrame:
    """One row per participant x block x item of every questionnaire: the answer or why there is none.

    Blocks listed: those the log started or answered, and for a withdrawn participant every
    block of the design (`withdrawn`)."""
    rows = []
    for s in sessions:
        scheduled: dict[int, str] = {}
        for row in design_rows.get(s.participant, []):
            scheduled.setdefault(row.block, row.condition)
        blocks = set(s.blocks) | {b for b, _ in s.item_orders} | {b for b, _ in s.answers}
        if s.withdrawal is not None:
            blocks |= set(scheduled)
        for block in sorted(blocks):
            for q in questionnaires:
                key = (block, q.name)
                order = s.item_orders.get(key)
                answers = s.answers.get(key, {})
                condition = s.blocks.get(block) or s.answer_conditions.get(key) or scheduled.get(block)
                dnf = {DOES_NOT_FIT, *(c.lower() for c in q.does_not_fit.codes)} if q.does_not_fit else set()
                for item in q.items:
                    value = answers.get(item.id, None)
                    response, reason = None, None
                    if isinstance(value, int) and not isinstance(value, bool):
                        response = value
                    elif isinstance(value, str) and value.lower() in dnf:
                        reason = "does_not_fit"
                    elif item.id in answers:  # answered null: skipped
                        reason = "skipped"
                    else:
                        reason = _missing_reason(s, block, order is not None, order is None or item.id in order)
                    position = order.index(item.id) + 1 if order is not None and item.id in order else None
                    rows.append({"participant": s.participant, "condition": condition, "block": block,
                                 "questionnaire": q.name, "item": item.id, "position": position,
                                 "response": response, "missing_reason": reason})
    return _frame(rows, ITEM_COLUMNS)


def scores_table(items: pd.DataFrame, plan: Any, questionnaires: list[Any]) -> tuple[pd.DataFrame, list[str]]:
    """Score the items with the project's own scoring (`analysis.scoring`): one row per
    participant x condition x measure of the plan; a score with no item left is blank."""
    from analysis.scoring import score_items

    notices: list[str] = []
    known = items["condition"].isin(list(plan.conditions))
    if not known.all():
        extra = sorted(set(items.loc[~known, "condition"].astype(str)))
        notices.append(f"items of condition(s) {', '.join(extra)} are not in the analysis plan and were not scored")
    sub = items[known]
    if sub.empty:
        return _frame([], SCORE_COLUMNS), notices
    answers = pd.DataFrame({
        "participant": sub["participant"].astype(str).to_numpy(),
        "condition": sub["condition"].astype(str).to_numpy(),
        "item": sub["item"].astype(str).to_numpy(),
        "response": ["" if v is None else str(v) for v in sub["response"]],
    })
    scores, _ = score_items(answers, plan, questionnaires, source="items.csv")
    measure_rank = {m: i for i, m in enumerate(plan.measures)}
    condition_rank = {c: i for i, c in enumerate(plan.conditions)}
    ordered = sorted(
        scores.itertuples(index=False),
        key=lambda r: (_natural(r.participant), condition_rank[r.condition], measure_rank[r.measure]),
    )
    rows = [{"participant": r.participant, "condition": r.condition, "measure": r.measure,
             "score": None if r.score != r.score else float(r.score)} for r in ordered]
    return _frame(rows, SCORE_COLUMNS), notices


# --------------------------------------------------------------------------- checks against the study
def _check_against_design(s: _Session, rows: list[Any] | None, protocol_sha256: str, source: str) -> None:
    pid = s.participant
    if rows is None:
        raise ExportError(f"participant {pid}: {source} has a log but the design (design.csv) has no rows for {pid}")
    other = sorted(s.protocol_hashes - {protocol_sha256})
    if other:
        raise ExportError(f"participant {pid}: {source}: a session ran under protocol {other[0][:12]}..., "
                          f"not this study's {protocol_sha256[:12]}...; it belongs to another study folder")
    schedule = {(row.block, row.trial): row for row in rows}
    conditions = {row.block: row.condition for row in rows}
    for block, condition in s.blocks.items():
        if conditions.get(block) != condition:
            raise ExportError(f"participant {pid}: block_started says block {block} is {condition}, "
                              f"the design has {conditions.get(block, 'no such block')}")
    for a in s.attempts.values():
        row = schedule.get((a.block, a.trial))
        if row is None:
            raise ExportError(f"participant {pid}: line {a.line}: block {a.block}, trial {a.trial} is not in the design")
        if (row.condition, row.target) != (a.condition, a.target):
            raise ExportError(f"participant {pid}: line {a.line}: block {a.block}, trial {a.trial} ran "
                              f"{a.condition} with target {a.target}; the design has {row.condition} with {row.target}")


def _check_demographics(log: ParticipantLog, fields: list[Any]) -> None:
    known = {f.id for f in fields}
    unknown = sorted(set(log.demographics or {}) - known)
    if unknown:
        raise ExportError(f"participant {log.participant}: demographics: field(s) {', '.join(unknown)} are not "
                          f"in the protocol's demographics ({', '.join(sorted(known)) or 'none'})")


def export_tables(logs: list[ParticipantLog] | tuple[ParticipantLog, ...], loaded: Any, design: Any, *,
                  protocol_sha256: str, harness_version: str = "unknown", study_name: str | None = None
                  ) -> StudyExport:
    """The tables, codebooks and dataset description of a study (pure: nothing is read or written).

    `loaded` is the study's `LoadedProtocol` (questionnaires, plan, demographics), `design`
    its `study.design.Design`. ExportError names the participant and line of the first
    event that breaks the contract of docs/session-events.md or disagrees with the design."""
    from study.export_codebook import build_codebooks, dataset_description

    if not logs:
        raise ExportError("no participant logs (sub-<ID>/events.jsonl) to export")
    questionnaires = list(loaded.questionnaires)
    by_name = {q.name: q for q in questionnaires}
    for ref, q in zip(loaded.protocol.questionnaires.after_each_block, questionnaires):
        by_name.setdefault(ref, q)  # a protocol may name a questionnaire by its file
        by_name.setdefault(Path(ref).stem, q)
    fields = list(loaded.protocol.demographics)
    clash = sorted({f.id for f in fields} & set(PARTICIPANT_COLUMNS))
    if clash:
        raise ExportError(f"protocol demographics: field id(s) {', '.join(clash)} are also columns of participants.csv; "
                          "rename them in the protocol")
    design_rows: dict[str, list[Any]] = {}
    for row in design.rows:
        design_rows.setdefault(row.participant, []).append(row)
    ordered = sorted(logs, key=lambda lg: _natural(lg.participant))
    sessions = []
    for log in ordered:
        _check_demographics(log, fields)
        s = fold_session(log, by_name)
        _check_against_design(s, design_rows.get(log.participant), protocol_sha256, log.source or "the log")
        sessions.append(s)
    participants = participants_table(sessions, design_rows, fields)
    trials = trials_table(sessions)
    items = items_table(sessions, design_rows, questionnaires)
    scores, notices = scores_table(items, loaded.plan, questionnaires)
    tables = {"participants": participants, "trials": trials, "items": items, "scores": scores}
    codebooks = build_codebooks(tables, loaded)
    provenance = {
        "schema": EXPORT_SCHEMA,
        "study": study_name or loaded.protocol.name,
        "protocol_sha256": protocol_sha256,
        "harness_version": harness_version,
        "logs": {log.participant: {"events": len(log.events),
                                   "last_sha256": log.events[-1].sha256 if log.events else None}
                 for log in ordered},
    }
    description = dataset_description(tables, codebooks, loaded, provenance)
    return StudyExport(tables=tables, codebooks=codebooks, dataset_description=description,
                       provenance=provenance, notices=tuple(notices))


def analysis_tables(export: StudyExport, plan: Any, scores: pd.DataFrame | None = None
                    ) -> tuple[pd.DataFrame, pd.DataFrame, list[str]]:
    """(scores, trials, notices) in the formats of `handover analyze --scores/--trials`.

    Only participants whose session `completed` are analysed (withdrawn and unfinished ones
    stay in the export, listed in a notice). Trials are the final (completed or failed)
    attempts of the plan's reference condition (FS), as Table II of the paper reports;
    `execution_success` is the experimenter's `success`."""
    parts = export.tables["participants"]
    done = [p for p, st in zip(parts["participant"], parts["status"]) if st == "completed"]
    left = [f"{p} ({st})" for p, st in zip(parts["participant"], parts["status"]) if st != "completed"]
    notices = []
    if left:
        notices.append(f"{len(left)} participant(s) without a completed session are kept in the export but not "
                       f"analysed: {', '.join(left)}")
    table = export.tables["scores"] if scores is None else scores
    sc = table[table["participant"].isin(done)]
    score_frame = pd.DataFrame({
        "participant": sc["participant"].astype(str).to_numpy(), "condition": sc["condition"].astype(str).to_numpy(),
        "measure": sc["measure"].astype(str).to_numpy(),
        "score": pd.to_numeric(sc["score"], errors="coerce").to_numpy(dtype=float),
    })
    tr = export.tables["trials"]
    reference = plan.reference or plan.conditions[0]
    keep = tr["participant"].isin(done) & tr["status"].isin(list(FINAL_STATUSES)) & (tr["condition"] == reference)
    tr = tr[keep]
    trial_frame = pd.DataFrame({
        "participant": tr["participant"].astype(str).to_numpy(), "condition": tr["condition"].astype(str).to_numpy(),
        "trial": tr["trial"].astype(str).to_numpy(),
        "intent_correct": tr["intent_correct"].to_numpy(dtype=object),
        "execution_success": tr["success"].to_numpy(dtype=object),
        "reasoning_s": pd.to_numeric(tr["reasoning_s"], errors="coerce").to_numpy(dtype=float),
        "execution_s": pd.to_numeric(tr["execution_s"], errors="coerce").to_numpy(dtype=float),
    })
    return score_frame, trial_frame, notices


# --------------------------------------------------------------------------- the edge
def load_logs(study_dir: Path | str) -> tuple[tuple[ParticipantLog, ...], list[str]]:
    """Every participant's log and demographics, checked as `verify_study` checks them; (logs, notices).

    A damaged log is refused (ExportError listing each participant, file and line); a
    torn last line, what a crash leaves, is left out with a notice, as `read_events` does."""
    from study.store import demographics_path, read_demographics
    from study.store_format import sha256_hex
    from study.store_verify import log_in_use, participant_of, scan_log_bytes, study_logs

    root = Path(study_dir)
    if not root.is_dir():
        raise ExportError(f"{root}: no such study folder")
    scans = []
    for path in study_logs(root):  # what verify_study checks, each log read and hashed once
        scan = scan_log_bytes(path.read_bytes(), participant_of(path), path)
        scans.append((replace(scan.report, in_use=log_in_use(path)), scan.events))
    reports = [rep for rep, _ in scans]
    damaged = [r for r in reports if r.damaged]
    if damaged:
        listed = "; ".join(f"participant {r.participant}: {r.path}: " + ", ".join(str(p) for p in r.problems)
                           for r in damaged)
        raise ExportError(f"{len(damaged)} log(s) do not verify, nothing was exported: {listed}. "
                          "Run `handover verify` and restore the log from a backup")
    notices, logs = [], []
    for rep, scanned in scans:
        if rep.torn_tail is not None:
            notices.append(f"participant {rep.participant}: {rep.path} ends in a torn line ({rep.torn_tail}); "
                           "it was left out (its append never returned)")
        if rep.in_use:
            notices.append(f"participant {rep.participant}: a session is running; its log is exported as it stands")
        events = tuple(scanned)
        demo = None
        stored = [e for e in events if e.type == "demographics"]
        if stored:
            ev = stored[-1]
            path = demographics_path(root, rep.participant)
            try:
                raw = path.read_bytes()
            except FileNotFoundError:
                raise ExportError(f"participant {rep.participant}: line {ev.seq + 1} (demographics) says the form was "
                                  f"stored, but {path} is missing") from None
            if sha256_hex(raw) != ev.data.get("sha256"):
                raise ExportError(f"participant {rep.participant}: {path} changed since line {ev.seq + 1} recorded "
                                  "its SHA-256; restore it from a backup")
            demo = read_demographics(root, rep.participant)
        logs.append(ParticipantLog(rep.participant, events, demo, str(rep.path)))
    return tuple(logs), notices


@dataclass(frozen=True)
class ExportRun:
    """What `export_study` made and where it put it."""

    export: StudyExport
    out_dir: Path | None
    files: tuple[str, ...]
    notices: tuple[str, ...]


def build_study_export(study_dir: Path | str) -> tuple[StudyExport, Any, tuple[str, ...]]:
    """Read a study folder (protocol, design, verified logs) into a `StudyExport`; (export, folder, notices)."""
    from study.design import DesignError
    from study.design_io import read_design
    from study.folder import StudyFolderError, open_study
    from study.store import StoreError

    try:
        folder = open_study(study_dir)
        design = read_design(folder.root)
        logs, notices = load_logs(folder.root)
    except (StudyFolderError, DesignError, StoreError, FileNotFoundError) as exc:
        raise ExportError(str(exc)) from None
    export = export_tables(logs, folder.loaded, design, protocol_sha256=folder.protocol_sha256,
                           harness_version=str(folder.info.get("harness_version", "unknown")),
                           study_name=folder.info.get("name"))
    return export, folder, tuple(notices) + export.notices


def export_study(study_dir: Path | str, out_dir: Path | str | None = None) -> ExportRun:
    """Export a study's logs into `out_dir` (default `study_dir/derivatives`), replacing an earlier export whole."""
    export, _, notices = build_study_export(study_dir)
    return _write(export, Path(out_dir) if out_dir is not None else Path(study_dir) / DERIVATIVES, notices)


def _write(export: StudyExport, target: Path, notices: tuple[str, ...]) -> ExportRun:
    from study.export_files import render_export, write_export

    files = render_export(export)
    write_export(files, target)
    return ExportRun(export, target, tuple(files), notices)


@dataclass(frozen=True)
class StudyAnalysisInputs:
    """What the analysis of a study reads: its export (written to DIR/derivatives) and the tables drawn from it."""

    plan: Any
    scores: pd.DataFrame
    trials: pd.DataFrame
    notices: tuple[str, ...]
    run: ExportRun


def prepare_analysis(study_dir: Path | str, plan_file: Path | str | None = None) -> StudyAnalysisInputs:
    """Export the study into `DIR/derivatives` and draw the analysis tables from it.

    The plan is the study's frozen one (`protocol/plan.yaml`) unless `plan_file` is given,
    in which case the item answers are scored with that plan."""
    from analysis.plan import load_plan

    export, folder, notices = build_study_export(study_dir)
    run = _write(export, folder.root / DERIVATIVES, notices)
    plan = folder.loaded.plan if plan_file is None else load_plan(plan_file)
    scores, more = (None, []) if plan_file is None else scores_table(export.tables["items"], plan,
                                                                       list(folder.loaded.questionnaires))
    score_frame, trial_frame, drawn = analysis_tables(export, plan, scores)
    score_frame.attrs["source"] = str(run.out_dir / "scores.csv")
    trial_frame.attrs["source"] = str(run.out_dir / "trials.csv")
    return StudyAnalysisInputs(plan, score_frame, trial_frame, tuple(notices) + tuple(more) + tuple(drawn), run)


def analyse_study(study_dir: Path | str, out_dir: Path | str, *, plan_file: Path | str | None = None,
                  title: str | None = None) -> tuple[Path, Path]:
    """Export a study (DIR/derivatives) and write the paper's analysis of it into `out_dir`:
    Table I, Table II (FS trials), Fig. 4, report.md, results.json. Returns both folders."""
    from analysis.run import run_analysis, write_outputs

    inputs = prepare_analysis(study_dir, plan_file)
    result = run_analysis(inputs.scores, inputs.plan, trials=inputs.trials, source=inputs.scores.attrs["source"],
                          notices=list(inputs.notices))
    write_outputs(result, Path(out_dir), title=title)
    return inputs.run.out_dir, Path(out_dir)


__all__ = [
    "EXPORT_SCHEMA", "ExportError", "ExportRun", "ParticipantLog", "StudyExport", "MISSING_REASONS",
    "TRIAL_STATUSES", "PARTICIPANT_STATUSES", "StudyAnalysisInputs", "analyse_study", "analysis_tables",
    "build_study_export", "export_study", "prepare_analysis", "export_tables", "fold_session",
    "items_table", "load_logs", "participants_table", "scores_table", "trials_table",
]
