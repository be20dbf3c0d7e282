"""Requests that describe the thing instead of naming it: "the one with the cap", "the
battery one that spins", "the plastic one".

The words of a description are looked up in the objects' part names and part
descriptions (`Lexicon.part_words`); size, shape, colour and material words are not in
the catalogue, so they pick nothing.
"""
from __future__ import annotations

import re
from typing import Mapping, Sequence

from pipeline.intent.lexicon import STOP_WORDS, noun_stems

#: A description of the thing by its parts: "the one with the cap", "you hold by the handle".
_DESCRIBING = re.compile(r"\b(?:with|by|has|having|has got|got|runs on|takes)\s+(.+)$")
#: The requests that describe rather than name or use: "the one ...", "the thing ...", "something ...".
DESCRIBED_THING = re.compile(
    r"^(?:(?:the|a|an|that|this|whichever|which)\s+)?(?:\w+\s+){0,2}(?:one|thing|tool|object|item|gadget)s?\b|^something\b"
)
#: Size and shape words are relative (every handle is "long" next to a mug's): they describe
#: no part well enough to pick an object by.
RELATIVE_WORDS = frozenset(
    "long short big small large little tiny thin thick wide narrow flat round heavy light tall "
    "pointy shiny metal plastic wooden red blue green black white yellow silver grey gray".split()
)
#: "the sharp one", "the battery one that spins": words of the parts before "one"/"thing".
_DESCRIBED_BY_WORD = re.compile(r"^(?:the|a|an|that|this)\s+((?:\w+\s+){1,2})(?:one|thing)s?\b(.*)$")
_DESCRIBING_HEAD = frozenset("thing object tool item hold grab take need want give pass hand whichever which".split())
_DESCRIPTION_END = re.compile(
    r"\s*(?:,|\b(?:that|which|to|for|so|when|i|you|we|i'll|i'm|i'd)\b)\s*"
)


def described_objects(text: str, objects: Sequence[str], part_words: Mapping[str, frozenset[str]]) -> list[str]:
    """Objects among `objects` whose parts the request describes ("the one with the
    cap", "the thing you hold by the handle"): those whose part names and descriptions
    hold the most of the description's words, at least half of them. [] when there is
    no description or no object fits it."""
    m = _DESCRIBING.search(text)
    a = _DESCRIBED_BY_WORD.match(text)
    if m and DESCRIBED_THING.match(text):
        phrase = _DESCRIPTION_END.split(m.group(1), maxsplit=1)[0]
    elif a:
        phrase = a.group(1)
    else:
        return []
    words = noun_stems(phrase) - {"one", "thing"} - RELATIVE_WORDS
    if not words:
        return []
    # the objects whose parts share the most of its words, at least half of them
    # ("the trigger and the battery pack": the drill's grip has the trigger and the battery)
    hits = {o: len(words & part_words[o]) for o in objects}
    best = max(hits.values(), default=0)
    if best == 0 or 2 * best < len(words):
        return []
    return [o for o in objects if hits[o] == best]


def description_rest(text: str) -> str:
    """What a description by parts says besides the parts ("snips wire" in "the thing
    with jaws that snips wire"), '' when nothing."""
    m = _DESCRIBING.search(text)
    if m and DESCRIBED_THING.match(text):
        parts = _DESCRIPTION_END.split(m.group(1), maxsplit=1)
        return parts[1].strip() if len(parts) > 1 else ""
    a = _DESCRIBED_BY_WORD.match(text)
    if a:
        return re.sub(r"^(?:that|which)\s+", "", a.group(2).strip())
    return ""


#: "something heavy", "anything small": a thing described by nothing but an adjective.
_SOMETHING_LIKE = re.compile(r"^(?:something|anything)\s+((?:\w+\s*){1,2})$")


def unverifiable_description(text: str) -> bool:
    """Whether the request only describes the thing by size, shape, colour or material
    ("the plastic one", "the big one", "something heavy"), which the catalogue does not record."""
    a = _DESCRIBED_BY_WORD.match(text) or _SOMETHING_LIKE.match(text)
    if not a or (a.re is _DESCRIBED_BY_WORD and a.group(2).strip()):
        return False
    words = set(a.group(1).split())
    return bool(words) and words <= RELATIVE_WORDS


def only_described(text: str) -> bool:
    """Whether the request is nothing but a description by parts ("the one with the
    cap", "the sharp one"), with no use or name besides it."""
    a = _DESCRIBED_BY_WORD.match(text)
    if a:
        return not a.group(2).strip()
    m = _DESCRIBING.search(text)
    if not m or _DESCRIPTION_END.search(m.group(1)):
        return False
    head = text[: m.start()].split()
    return all(w in STOP_WORDS or w in _DESCRIBING_HEAD for w in head)


def parts_described(text: str, objects: Sequence[str], part_words: Mapping[str, frozenset[str]]) -> list[str]:
    """Objects whose parts hold the most of a short description's words, at least half
    of them ("sharp" in "the one that isn't sharp": the knife's and the scissors' blades);
    [] when none. For a negated span, where no "the one with" frames the description."""
    words = noun_stems(text) - {"one", "thing"} - RELATIVE_WORDS
    if not words:
        return []
    hits = {o: len(words & part_words[o]) for o in objects}
    best = max(hits.values(), default=0)
    if best == 0 or 2 * best < len(words):
        return []
    return [o for o in objects if hits[o] == best]


#: "the cutting one", "the one for drilling": an activity said as a description.
_ACTIVITY_DESCRIPTION = re.compile(
    r"^(?:the|a|an|that|this)\s+(?:(\w+ing)\s+(?:one|thing|tool)s?|(?:one|thing|tool)s?\s+for\s+(\w+ing))$"
)


def described_activity(text: str) -> str | None:
    """The activity of a description that is only one ("the cutting one" -> "cutting"),
    else None: it is grounded as the bare activity, so two objects that serve it both fit."""
    m = _ACTIVITY_DESCRIPTION.match(text)
    return (m.group(1) or m.group(2)) if m else None
