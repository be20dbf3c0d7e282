"""A participant's form as a session step: what it asks, its token, and how its answers are logged.

Shared by the session runner (`--forms web`) and `handover form serve`, so a form
filled either way leaves the same events: `form_opened` (the address token),
`questionnaire_started` for each of the block's questionnaires when the block form
opens, then on submission `consent` / `demographics` / `questionnaire_answers`
(`study.session.record`).
"""
from __future__ import annotations

import logging
from typing import Any, Sequence

from study.forms.forms import Form, FormError, block_form, block_of, consent_form, demographics_form, form_kind
from study.session.actors import FormRequest
from study.session.record import (
    form_token,
    record_block_answers,
    record_consent,
    record_demographics,
    record_questionnaire_started,
)
from study.session.state import SessionState
from study.store import EventLog

logger = logging.getLogger(__name__)

THANKS = "Thank you, your answers are saved. Please tell the experimenter you are done."
DECLINED = "Thank you. You have not given consent, so the session ends here. Please tell the experimenter."


def stored(state: SessionState, name: str, questionnaires: Sequence[Any]) -> bool:
    """Whether the log already holds the answers of form `name`."""
    kind = form_kind(name)
    if kind == "consent":
        return state.consent is not None
    if kind == "demographics":
        return state.demographics
    b = block_of(name)
    return all(all(i.id in state.answers.get((b, q.name), {}) for i in q.items) for q in questionnaires)


def check_due(state: SessionState, name: str, schedule: Sequence[Any], participant: str) -> None:
    """FormError unless form `name` may be filled now: consent given (but for the consent form), the
    session not withdrawn, and for block-N every trial of block N ended."""
    kind = form_kind(name)
    if state.withdrawn:
        raise FormError(f"{participant} withdrew ({state.withdrawn}); no form is served")
    if kind == "consent":
        return
    if state.consent is not True:
        raise FormError(f"{participant} has not given consent yet: serve the consent form first")
    if kind == "block":
        b = block_of(name)
        rows = [r for r in schedule if r.block == b]
        if not rows:
            blocks = sorted({r.block for r in schedule})
            raise FormError(f"{name}: the design has no block {b} for {participant} (blocks {blocks[0]}..{blocks[-1]})")
        ended = sum(1 for r in rows if state.trial(r.block, r.trial).final_status is not None)
        if ended < len(rows):
            raise FormError(f"{name}: {ended} of the block's {len(rows)} trials have ended; "
                            "its questionnaires come after the last one")


def _block_parts(state: SessionState, participant: str, block: int, questionnaires: Sequence[Any],
                 shuffled: bool) -> list[tuple[Any, list[str], list[str], int | None]]:
    """(questionnaire, administration order, items still to answer in that order, seed if the order is not
    logged yet) per questionnaire."""
    from study.session.runner import item_order

    parts = []
    for q in questionnaires:
        logged = state.item_orders.get((block, q.name))
        seed = None
        if logged is None:
            logged, seed = item_order(participant, block, q.name, [i.id for i in q.items], shuffled)
        got = state.answers.get((block, q.name), {})
        parts.append((q, list(logged), [i for i in logged if i not in got], seed))
    return parts


def open_form(log: EventLog, state: SessionState, folder: Any, participant: str, name: str,
              condition: str = "") -> FormRequest:
    """Log what opening form `name` needs (its item orders, its token) and return it with its store.

    `folder` is the `StudyFolder`; `condition` that of the block for a block form. The
    store checks nothing itself: the page calls it with answers `study.forms.forms.validate`
    accepted."""
    protocol = folder.protocol
    kind = form_kind(name)
    questionnaires = list(folder.loaded.questionnaires)
    if kind == "consent":
        form: Form = consent_form(participant, protocol.consent)

        def store(values: dict[str, Any]) -> str:
            agreed = all(values[f.name] for f in form.fields)
            record_consent(log, state, protocol.consent, agreed)
            return THANKS if agreed else DECLINED
    elif kind == "demographics":
        form = demographics_form(participant, protocol.demographics)

        def store(values: dict[str, Any]) -> str:
            record_demographics(log, state, folder.root, participant, dict(values))
            return THANKS
    else:
        block = block_of(name)
        shuffled = protocol.questionnaires.item_order == "shuffled"
        parts = _block_parts(state, participant, block, questionnaires, shuffled)
        for q, full, _todo, seed in parts:
            if seed is not None:
                record_questionnaire_started(log, state, block, condition, q.name, full, seed)
        form = block_form(participant, block, [(q, todo) for q, _full, todo, _ in parts])
        order = [(q.name, todo) for q, _full, todo, _ in parts]

        def store(values: dict[str, Any]) -> str:
            record_block_answers(log, state, block, condition, order, values)
            return THANKS
    token = form_token(log, state, name)
    earlier = tuple(t for n, t in state.forms.items() if n != name)
    return FormRequest(form, token, store, earlier)


def block_condition(schedule: Sequence[Any], block: int) -> str:
    for r in schedule:
        if r.block == block:
            return r.condition
    raise FormError(f"block-{block}: not a block of the design")


def fill_step(runner: Any, log: EventLog, state: SessionState, step: Any) -> None:
    """The runner's consent, demographics or questionnaire step done as one form by a `FormFiller`.

    A questionnaire step opens the form of the whole block (every questionnaire still
    unanswered), so the block's later questionnaire steps find themselves done."""
    name = f"block-{step.block}" if step.kind == "questionnaire" else step.kind
    request = open_form(log, state, runner.folder, runner.participant_id, name, step.condition)
    runner.participant.fill(request)
    if step.kind == "demographics" and state.demographics:
        from study.store import read_demographics

        runner._hand_from(read_demographics(runner.folder.root, runner.participant_id))
