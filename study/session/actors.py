"""Who the session talks to: the participant and the experimenter.

The runner never prompts anyone itself; it asks these two. A terminal implementation
serves a real session (`study.session.terminal`); simulated ones serve dry runs and
`handover simulate` (`study.simulated.participant`). Each answer is logged by the runner
before it moves on.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Literal, Protocol, Sequence, runtime_checkable

from pipeline.intent.records import Side, Utterance
from study.design import DesignRow

Answer = int | str  # an integer on the scale, or "does_not_fit"
DOES_NOT_FIT = "does_not_fit"
WITHDRAW = "withdraw"  # a rating session's answer when the participant withdraws mid-questionnaire


@dataclass(frozen=True)
class TrialContext:
    """What the participant's side knows about the trial being run (no condition name)."""

    row: DesignRow
    attempt: int
    seed: int


@dataclass(frozen=True)
class Outcome:
    """The experimenter's verdict on one attempt."""

    status: Literal["completed", "failed", "repeated", "withdraw", "pause"]
    reason: str | None = None


class Participant(Protocol):
    """The person receiving the objects (or a simulated one)."""

    receiving_hand: Side

    def consent(self, text: str, statements: Sequence[str]) -> bool: ...

    def demographics(self, fields: Sequence[Any]) -> dict[str, Any]: ...

    def request(self, ctx: TrialContext) -> str | Utterance: ...

    def answer(self, ctx: TrialContext, question: str, candidates: tuple[str, ...]) -> str | Utterance: ...

    def rate(self, block: int, questionnaire: Any, item_ids: Sequence[str],
             block_results: Sequence[tuple[dict, dict]]) -> "RatingSession": ...


class RatingSession(Protocol):
    """Answers to one questionnaire, item by item (so each is logged as it is given)."""

    batch: bool  # True: all answers come at once and are logged as one event

    def answer(self, item_id: str) -> Answer:
        """The answer to one item, or WITHDRAW when the participant withdraws instead."""
        ...


@dataclass(frozen=True)
class FormRequest:
    """One whole form for a `FormFiller`: its definition, its address token and how to store it."""

    form: Any  # study.forms.forms.Form
    token: str
    store: Callable[[dict[str, Any]], str]  # logs checked answers (fsynced), returns the thank-you text
    earlier: tuple[str, ...] = ()  # tokens of the participant's forms already stored


@runtime_checkable
class FormFiller(Protocol):
    """A participant who answers consent, demographics and each block's questionnaires as whole
    forms (the tablet page, `study.forms`) instead of question by question. The runner hands it
    each form; `fill` returns once `request.store` has logged a valid submission."""

    def fill(self, request: FormRequest) -> None: ...


class Experimenter(Protocol):
    """The person running the session (or the unattended stand-in)."""

    name: str

    def place(self, row: DesignRow) -> Literal["ok", "pause", "withdraw"]: ...

    def confirm(self, row: DesignRow, attempt: int, result: Any) -> Outcome: ...

    def paused(self, reason: str) -> Literal["continue", "withdraw"]: ...

    def notify(self, message: str) -> None: ...
