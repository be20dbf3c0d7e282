"""What a participant's log says has happened: replayed from the events, never kept elsewhere.

The runner asks this record which steps are done; a resumed session therefore continues
exactly where the log stops, and nothing is counted twice.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable

from study.session.plan import Step

TrialKey = tuple[int, int]  # (block, trial)


@dataclass
class TrialLog:
    """The attempts of one trial of the design, from its events."""

    attempts: int = 0
    open_attempt: int | None = None  # started, no outcome, not yet marked interrupted
    interrupted: list[int] = field(default_factory=list)
    outcomes: dict[int, str] = field(default_factory=dict)  # attempt -> completed | failed | repeated
    results: dict[int, dict] = field(default_factory=dict)  # attempt -> trial_result data
    outcome_data: dict[int, dict] = field(default_factory=dict)
    placed: bool = False

    @property
    def final_status(self) -> str | None:
        if not self.outcomes:
            return None
        last = self.outcomes[max(self.outcomes)]
        return last if last in ("completed", "failed") else None

    @property
    def final_attempt(self) -> int | None:
        done = [a for a, s in self.outcomes.items() if s in ("completed", "failed")]
        return max(done) if done else None


@dataclass
class SessionState:
    consent: bool | None = None
    demographics: bool = False
    blocks_started: set[int] = field(default_factory=set)
    blocks_finished: set[int] = field(default_factory=set)
    trials: dict[TrialKey, TrialLog] = field(default_factory=dict)
    item_orders: dict[tuple[int, str], list[str]] = field(default_factory=dict)
    answers: dict[tuple[int, str], dict[str, Any]] = field(default_factory=dict)
    withdrawn: str | None = None
    finished: bool = False
    paused: bool = False
    forms: dict[str, str] = field(default_factory=dict)  # tablet form name -> its address token (form_opened)
    n_events: int = 0

    def trial(self, block: int, trial: int) -> TrialLog:
        return self.trials.setdefault((block, trial), TrialLog())

    def done(self, step: Step, items: dict[str, list[str]] | None = None) -> bool:
        """Whether the log shows `step` finished (`items`: questionnaire -> its item ids)."""
        k = step.kind
        if k == "consent":
            return self.consent is not None
        if k == "demographics":
            return self.demographics
        if k == "block_start":
            return step.block in self.blocks_started
        if k == "trial":
            return self.trial(step.block, step.trial).final_status is not None
        if k == "questionnaire":
            got = self.answers.get((step.block, step.questionnaire), {})
            need = (items or {}).get(step.questionnaire, [])
            return bool(need) and all(i in got for i in need)
        if k == "block_end":
            return step.block in self.blocks_finished
        if k == "finish":
            return self.finished
        raise ValueError(f"unknown step kind {k!r}")

    def block_results(self, block: int) -> list[tuple[dict, dict]]:
        """(trial_result data, trial_outcome data) of the final attempt of each finished trial of a block."""
        out = []
        for (b, t), log in sorted(self.trials.items()):
            a = log.final_attempt
            if b == block and a is not None and a in log.results:
                out.append((log.results[a], log.outcome_data[a]))
        return out


def replay(events: Iterable) -> SessionState:
    """Fold the log's events (study.store.Event) into the session's state."""
    s = SessionState()
    for ev in events:
        s.n_events += 1
        d = ev.data
        t = ev.type
        if t == "consent":
            s.consent = bool(d["agreed"])
        elif t == "demographics":
            s.demographics = True
        elif t == "block_started":
            s.blocks_started.add(d["block"])
        elif t == "block_finished":
            s.blocks_finished.add(d["block"])
        elif t == "scene_placed":
            s.trial(d["block"], d["trial"]).placed = True
        elif t == "trial_started":
            tl = s.trial(d["block"], d["trial"])
            tl.attempts = max(tl.attempts, d["attempt"])
            tl.open_attempt = d["attempt"]
        elif t == "trial_result":
            s.trial(d["block"], d["trial"]).results[d["attempt"]] = d["result"]
        elif t == "trial_outcome":
            tl = s.trial(d["block"], d["trial"])
            tl.outcomes[d["attempt"]] = d["status"]
            tl.outcome_data[d["attempt"]] = d
            tl.open_attempt = None
            if d["status"] == "repeated":
                tl.placed = True
        elif t == "trial_interrupted":
            tl = s.trial(d["block"], d["trial"])
            tl.interrupted.append(d["attempt"])
            tl.open_attempt = None
        elif t == "questionnaire_started":
            s.item_orders[(d["block"], d["questionnaire"])] = list(d["item_order"])
        elif t == "questionnaire_answers":
            s.answers.setdefault((d["block"], d["questionnaire"]), {}).update(d["answers"])
        elif t == "withdrawal":
            s.withdrawn = d.get("reason") or "withdrawn"
        elif t == "session_finished":
            s.finished = True
        elif t == "pause":
            s.paused = True
        elif t == "unpause":
            s.paused = False
        elif t == "form_opened":
            s.forms[d["form"]] = d["token"]
    return s
