"""The word lists of request analysis, read from `protocols/objects/language/words.yaml`.

Fillers, vocatives, correction markers, negation cues, carrier phrases and the part
words of "I'll hold it by the handle" live in that file (with examples that the tests
check), not in the code, so that another language or another participant pool's habits
are a file to edit. Validated with pydantic; an error names the file and the field.
"""
from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from protocols import protocol_path
from protocols.loading import load_yaml_model

WORDS_PATH = protocol_path("objects", "language", "words.yaml")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class WordExample(_Model):
    """One request and what analysis should make of it."""

    said: str
    positive: str | None = None  # the wanted text after cleaning
    ruled_out: list[str] | None = None  # the spans ruled out, in order
    content: str | None = None  # the wanted text without carrier and the part held


class WordExamples(_Model):
    corrections: list[WordExample] = Field(default_factory=list)
    negations: list[WordExample] = Field(default_factory=list)
    fillers: list[WordExample] = Field(default_factory=list)
    carriers: list[WordExample] = Field(default_factory=list)
    held_parts: list[WordExample] = Field(default_factory=list)


def _nonempty(items: list[str]) -> list[str]:
    out = [s.strip().lower() for s in items]
    for i, s in enumerate(out):
        if not s:
            raise ValueError(f"entry {i} is empty")
    return out


class WordLists(_Model):
    """The lists (lower case; order kept where it matters: markers and carriers are tried in order)."""

    schema_: Literal["handover.words.v1"] = Field(alias="schema")
    fillers: list[str]
    filler_phrases: list[str]
    vocatives: list[str]
    correction_markers: list[str]
    pause_correction_markers: list[str] = Field(default_factory=list)
    negation_cues: list[str]
    negation_end: list[str]
    carriers: list[str] = Field(min_length=1)
    carrier_openers: list[str] = Field(default_factory=list)
    held_part_words: list[str] = Field(min_length=1)
    apologies: list[str] = Field(default_factory=list)
    examples: WordExamples = Field(default_factory=WordExamples)

    _lists = ("fillers", "filler_phrases", "vocatives", "correction_markers", "pause_correction_markers",
              "negation_cues", "negation_end",
              "carrier_openers", "held_part_words", "apologies")

    @field_validator(*_lists)
    @classmethod
    def _clean(cls, v: list[str]) -> list[str]:
        return _nonempty(v)

    @field_validator("carriers")
    @classmethod
    def _regexes(cls, v: list[str]) -> list[str]:
        for i, pattern in enumerate(v):
            try:
                re.compile(pattern)
            except re.error as e:
                raise ValueError(f"entry {i} ({pattern!r}) is not a regular expression: {e}") from None
        return v

    def carrier_pattern(self) -> re.Pattern[str]:
        """The carrier phrases as one pattern anchored at the start of the request."""
        openers = "|".join(re.escape(o) + " " for o in self.carrier_openers)
        return re.compile(rf"^(?:{openers})*(?:" + "|".join(self.carriers) + r")\b\s*")

    def held_part_alternation(self) -> str:
        """The part words as a regular-expression group, not followed by "off"/"out"
        ("take the cap off" is a use, not a way of holding it)."""
        words = sorted(set(self.held_part_words), key=len, reverse=True)
        return r"(?:" + "|".join(re.escape(w) for w in words) + r")\b(?!\s+(?:off|out)\b)"


@lru_cache(maxsize=4)
def load_words(path: str | Path | None = None) -> WordLists:
    """The word lists of `path` (default: the shipped file), validated, read once."""
    return load_yaml_model(Path(path) if path else WORDS_PATH, WordLists)
