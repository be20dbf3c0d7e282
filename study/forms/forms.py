"""What each participant-facing form asks, and the check of a submission against it.

Plain data, no web code: a `Form` is built from the protocol (consent, demographics)
or from the questionnaires of a block with their logged item order, and `validate`
turns the submitted `(name, value)` pairs into typed answers or per-field errors. A
submission is all or nothing: one error anywhere and nothing is returned to store.

Field names are the protocol's ids (`mdmt_competent`, `age`), `statement_1`.. for the
consent statements. Values: a scale's integers or the does-not-fit code
(`does_not_fit`), an integer within min..max, a choice's text exactly, `yes`/`no`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Literal, Sequence

from study.session.actors import DOES_NOT_FIT

FieldKind = Literal["scale", "integer", "choice", "text", "yes_no"]
TEXT_MAX_CHARS = 500
_INTEGER = re.compile(r"0|-?[1-9][0-9]{0,8}")  # one spelling per number: no '+', no leading zeros
_CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")
BLOCK_FORM = re.compile(r"block-([1-9][0-9]{0,2})")


class FormError(ValueError):
    """A form that cannot be built or served (unknown name, not due yet, already stored)."""


@dataclass(frozen=True)
class Choice:
    value: str
    label: str


@dataclass(frozen=True)
class Field:
    """One question: a form field named `name` whose accepted values follow from `kind`."""

    name: str
    label: str
    kind: FieldKind
    required: bool = True
    choices: tuple[Choice, ...] = ()  # scale: the integers (and does-not-fit); choice and yes_no: the options
    lo: int | None = None  # integer fields
    hi: int | None = None
    anchors: dict[int, str] = field(default_factory=dict)  # scale fields: the scale's anchor words

    @property
    def allowed(self) -> frozenset[str]:
        return frozenset(c.value for c in self.choices)

    def hint(self) -> str:
        """What an answer must be, in words (the message next to the field)."""
        if self.kind == "scale":
            nums = [c.value for c in self.choices if c.value != DOES_NOT_FIT]
            dnf = any(c.value == DOES_NOT_FIT for c in self.choices)
            return f"choose one of {nums[0]} to {nums[-1]}" + (" or 'does not fit'" if dnf else "")
        if self.kind == "integer":
            if self.lo is not None and self.hi is not None:
                return f"enter a whole number from {self.lo} to {self.hi}"
            if self.lo is not None:
                return f"enter a whole number of at least {self.lo}"
            if self.hi is not None:
                return f"enter a whole number of at most {self.hi}"
            return "enter a whole number"
        if self.kind == "text":
            return f"at most {TEXT_MAX_CHARS} characters, no control characters"
        return "choose one of the options"


@dataclass(frozen=True)
class Section:
    """A group of fields shown together: one questionnaire of a block, or the whole of a small form."""

    key: str
    title: str
    instructions: str
    fields: tuple[Field, ...]
    legend: str = ""  # the scale's anchors in words, for scale sections


@dataclass(frozen=True)
class Form:
    """One page the participant fills in and submits once."""

    name: str  # consent | demographics | block-N
    participant: str
    title: str
    intro: tuple[str, ...]  # paragraphs shown above the fields
    sections: tuple[Section, ...]

    @property
    def fields(self) -> tuple[Field, ...]:
        return tuple(f for s in self.sections for f in s.fields)

    @property
    def kind(self) -> str:
        return "block" if self.name.startswith("block-") else self.name


@dataclass(frozen=True)
class Checked:
    """A submission checked against its form: typed `values` when `ok`, else the errors
    (field name -> message, shown next to the field; `general` for fields the form does not have).

    `entered` keeps what was typed for the form's own fields, so a refused page shows it again."""

    values: dict[str, Any]
    errors: dict[str, str]
    general: tuple[str, ...]
    entered: dict[str, str]

    @property
    def ok(self) -> bool:
        return not self.errors and not self.general


# ---------------------------------------------------------------------- building
def paragraphs(text: str) -> tuple[str, ...]:
    return tuple(" ".join(p.split()) for p in text.strip().split("\n\n") if p.strip())


def form_kind(name: str) -> str:
    """'consent', 'demographics' or 'block'; FormError for any other name."""
    if name in ("consent", "demographics") or BLOCK_FORM.fullmatch(name):
        return "block" if name.startswith("block-") else name
    raise FormError(f"form {name!r}: expected consent, demographics or block-N (e.g. block-2)")


def block_of(name: str) -> int:
    m = BLOCK_FORM.fullmatch(name)
    if m is None:
        raise FormError(f"form {name!r} is not a block form (block-N)")
    return int(m.group(1))


YES_NO = (Choice("yes", "Yes"), Choice("no", "No"))


def consent_form(participant: str, consent: Any) -> Form:
    """The protocol's consent text and one yes/no per statement (as at the terminal)."""
    statements = list(consent.statements) or ["I agree to take part."]
    fields = tuple(Field(f"statement_{k}", s, "yes_no", choices=YES_NO) for k, s in enumerate(statements, 1))
    return Form("consent", participant, "Consent", paragraphs(consent.text),
                (Section("consent", "Your consent", "Answer each statement. One 'No' ends the session.", fields),))


def demographics_form(participant: str, demographic_fields: Sequence[Any]) -> Form:
    """The protocol's demographic fields (`study.protocol.DemographicField`)."""
    out = []
    for d in demographic_fields:
        if d.type == "choice":
            out.append(Field(d.id, d.label, "choice", d.required, tuple(Choice(c, c) for c in d.choices)))
        elif d.type == "integer":
            out.append(Field(d.id, d.label, "integer", d.required, lo=d.min, hi=d.max))
        else:
            out.append(Field(d.id, d.label, "text", d.required))
    intro = ("These answers are stored apart from the trial data, under your participant ID.",)
    return Form("demographics", participant, "About you", intro,
                (Section("demographics", "About you", "Fields marked optional may be left empty.", tuple(out)),))


def scale_legend(questionnaire: Any) -> str:
    lo, hi = int(questionnaire.scale.min), int(questionnaire.scale.max)
    anchors = dict(sorted(questionnaire.anchors.items()))
    return " ... ".join(f"{k} = {v}" for k, v in anchors.items()) or f"{lo} ... {hi}"


def questionnaire_section(questionnaire: Any, item_ids: Sequence[str]) -> Section:
    """The items `item_ids` of one questionnaire in that order, each on the questionnaire's scale."""
    lo, hi = int(questionnaire.scale.min), int(questionnaire.scale.max)
    choices = tuple(Choice(str(v), str(v)) for v in range(lo, hi + 1))
    if questionnaire.does_not_fit is not None:
        choices += (Choice(DOES_NOT_FIT, questionnaire.does_not_fit.label),)
    texts = {i.id: i.text for i in questionnaire.items}
    anchors = {int(k): v for k, v in questionnaire.anchors.items()}
    fields = tuple(Field(i, texts[i], "scale", choices=choices, anchors=anchors) for i in item_ids)
    return Section(questionnaire.name, questionnaire.label, questionnaire.instructions or "Rate each item.", fields,
                   scale_legend(questionnaire))


def block_form(participant: str, block: int, parts: Sequence[tuple[Any, Sequence[str]]]) -> Form:
    """The questionnaires after block `block`: (questionnaire, item ids in administration order) each."""
    sections = tuple(questionnaire_section(q, ids) for q, ids in parts if ids)
    if not sections:
        raise FormError(f"block-{block}: no questionnaire item is left to answer")
    intro = ("Please answer about the handovers you have just experienced.",)
    return Form(f"block-{block}", participant, f"Questionnaires after block {block}", intro, sections)


# ---------------------------------------------------------------------- checking
def _check_one(f: Field, raw: str) -> tuple[Any, str | None]:
    """(typed value, None) or (None, error). An empty optional field gives (None, None)."""
    if f.kind == "text":
        text = raw.strip()
        if not text:
            return None, ("an answer is required" if f.required else None)
        if len(text) > TEXT_MAX_CHARS or _CONTROL.search(text):
            return None, f"not stored: {f.hint()}"
        return text, None
    if raw == "":
        return None, (f"an answer is required: {f.hint()}" if f.required else None)
    if f.kind == "integer":
        if not _INTEGER.fullmatch(raw):
            return None, f"{raw[:40]!r} is not a whole number: {f.hint()}"
        value = int(raw)
        if (f.lo is not None and value < f.lo) or (f.hi is not None and value > f.hi):
            return None, f"{value} is out of range: {f.hint()}"
        return value, None
    if raw not in f.allowed:
        return None, f"{raw[:40]!r} is not one of the options: {f.hint()}"
    if f.kind == "scale":
        return (DOES_NOT_FIT if raw == DOES_NOT_FIT else int(raw)), None
    if f.kind == "yes_no":
        return raw == "yes", None
    return raw, None


def validate(form: Form, pairs: Sequence[tuple[str, str]]) -> Checked:
    """Check a submission: every required field answered once, values allowed, nothing else sent."""
    by_name = {f.name: f for f in form.fields}
    seen: dict[str, list[str]] = {}
    unknown: list[str] = []
    for name, value in pairs:
        if name in by_name:
            seen.setdefault(name, []).append(value)
        elif name not in unknown:
            unknown.append(name)
    general = []
    if unknown:
        shown = ", ".join(repr(n[:40]) for n in unknown[:5]) + (" ..." if len(unknown) > 5 else "")
        general.append(f"this form has no field {shown}; nothing was stored")
    values: dict[str, Any] = {}
    errors: dict[str, str] = {}
    entered: dict[str, str] = {}
    for f in form.fields:
        got = seen.get(f.name, [])
        if got:
            entered[f.name] = got[-1]
        if len(got) > 1:
            errors[f.name] = f"answered {len(got)} times: give one answer"
            continue
        value, error = _check_one(f, got[0] if got else "")
        if error:
            errors[f.name] = error
        elif value is not None:
            values[f.name] = value
    ok = not errors and not general
    return Checked(values if ok else {}, errors, tuple(general), entered)


__all__ = [
    "BLOCK_FORM", "Checked", "Choice", "Field", "Form", "FormError", "Section", "TEXT_MAX_CHARS", "block_form",
    "block_of", "consent_form", "demographics_form", "form_kind", "questionnaire_section", "validate",
]
