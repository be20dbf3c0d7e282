"""The events a participant's answers become, written the same way whoever asked.

The runner logs the terminal's answers through these functions, and the tablet's forms
(`study.forms`) log theirs through them too, so the log, `handover export` and the
analysis cannot tell the two apart. Each function appends (fsynced) and then updates
the replayed `SessionState` exactly as `study.session.state.replay` would.
"""
from __future__ import annotations

import hashlib
import secrets
from pathlib import Path
from typing import Any, Sequence

from study.session.state import SessionState
from study.store import EventLog, write_demographics


def record_consent(log: EventLog, state: SessionState, consent: Any, agreed: bool) -> None:
    """`consent`, and on a refusal the `withdrawal` that ends the session."""
    log.append("consent", {"agreed": bool(agreed), "statements": list(consent.statements),
                           "text_sha256": hashlib.sha256(consent.text.encode()).hexdigest()})
    state.consent = bool(agreed)
    if not agreed:
        log.append("withdrawal", {"reason": "consent declined", "at": "consent"})
        state.withdrawn = "consent declined"


def record_demographics(log: EventLog, state: SessionState, study_dir: Path, participant: str,
                        answers: dict[str, Any]) -> None:
    """The answers go to `DIR/demographics/sub-<ID>.json`; the log keeps its hash and the ids answered."""
    sha = write_demographics(study_dir, participant, answers)
    log.append("demographics", {"file": f"demographics/sub-{participant}.json", "sha256": sha,
                                "fields": sorted(answers)})
    state.demographics = True


def record_questionnaire_started(log: EventLog, state: SessionState, block: int, condition: str, questionnaire: str,
                                 order: list[str], seed: int) -> None:
    log.append("questionnaire_started", {"block": block, "condition": condition, "questionnaire": questionnaire,
                                         "item_order": list(order), "seed": seed})
    state.item_orders[(block, questionnaire)] = list(order)


def record_answers(log: EventLog, state: SessionState, block: int, condition: str, questionnaire: str,
                   answers: dict[str, Any]) -> None:
    """One `questionnaire_answers` event (one item at the terminal, a whole questionnaire from a form)."""
    log.append("questionnaire_answers", {"block": block, "condition": condition, "questionnaire": questionnaire,
                                         "answers": dict(answers)})
    state.answers.setdefault((block, questionnaire), {}).update(answers)


def record_block_answers(log: EventLog, state: SessionState, block: int, condition: str,
                         parts: Sequence[tuple[str, Sequence[str]]], values: dict[str, Any]) -> None:
    """A block form's answers: one `questionnaire_answers` per questionnaire, items in administration order."""
    for name, item_ids in parts:
        answers = {i: values[i] for i in item_ids}
        if answers:
            record_answers(log, state, block, condition, name, answers)


def form_token(log: EventLog, state: SessionState, form: str) -> str:
    """The address token of one of the participant's forms: logged once (`form_opened`), the same after a restart.

    The token guards the page against other devices on the network; anyone who can read
    the study folder can already write to it, so keeping it in the log costs nothing."""
    token = state.forms.get(form)
    if token is None:
        token = secrets.token_urlsafe(18)
        log.append("form_opened", {"form": form, "token": token})
        state.forms[form] = token
    return token
