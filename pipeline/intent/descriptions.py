"""Requests that describe the thing instead of naming it: "the one with the cap", "the
battery one that spins", "the ceramic one", "the big brush".

The words of a description are looked up in the objects' part names, part descriptions
and `looks` (what each is commonly made of and looks like: `Lexicon.describing_words`);
size words are compared on the objects' meshes (`Lexicon.sizes`); colours are not in the
catalogue (they depend on the lab's objects), so they pick nothing.
"""
from __future__ import annotations

import re
from typing import Mapping, Sequence

from pipeline.intent.lexicon import CLAUSE_OPENERS, STOP_WORDS, noun_stems, verb_stem

#: A description of the thing by its parts: "the one with the cap", "you hold by the handle".
_DESCRIBING = re.compile(
    r"\b(?:with|by|has(?!\s+(?:come|gone|been|just|already|broken|fallen|started|stopped)\b)|having|has got|got|runs on|takes)"
    r"\s+(.+)$"
)
#: The requests that describe rather than name or use: "the one ...", "the thing ...", "something ...",
#: or a thing said by its shape ("the metal tube with the glass in front").
DESCRIBED_THING = re.compile(
    r"^(?:(?:the|a|an|that|this|whichever|which)\s+)?(?:\w+\s+){0,2}"
    r"(?:one(?!\s+of\b)|thing|tool|object|item|gadget|tube|cylinder|stick|rod|container|implement|utensil)s?\b"
    # after a determiner, up to three words of look: "the smooth round ceramic one"
    r"|^(?:the|a|an|that|this)\s+(?:(?!(?:in|on|of|at|this|that|the|a|an|for|with|to|my|your)\b)\w+\s+){3}"
    r"(?:one(?!\s+of\b)|thing|object|item)s?\b"
    r"|^something\b"
)
#: Words of size: compared between the objects on the table, not looked up.
#: word -> (measure, +1 for the largest / -1 for the smallest)
SIZE_WORDS = {
    "big": ("volume", 1), "large": ("volume", 1), "huge": ("volume", 1), "bigger": ("volume", 1),
    "larger": ("volume", 1), "small": ("volume", -1), "little": ("volume", -1), "tiny": ("volume", -1),
    "smaller": ("volume", -1), "mini": ("volume", -1),
    "long": ("length", 1), "longer": ("length", 1), "tall": ("length", 1), "taller": ("length", 1),
    "short": ("length", -1), "shorter": ("length", -1),
}
#: How much bigger (volume of the bounding box) or longer the extreme object must be than
#: the next for a size word to pick it; otherwise the size word does not separate them.
SIZE_RATIO = {"volume": 2.0, "length": 1.5}
#: Colours depend on the lab's objects; the catalogue does not record them.
COLOUR_WORDS = frozenset("red blue green black white yellow silver grey gray orange pink purple brown gold".split())
#: Words of look, feel, size and colour: a description of nothing else names no use or part.
RELATIVE_WORDS = frozenset(
    "thin thick wide narrow flat round heavy light pointy shiny metal plastic wooden".split()
) | COLOUR_WORDS | frozenset(SIZE_WORDS)
#: "the sharp one", "the battery one that spins": words of the parts before "one"/"thing".
_DESCRIBED_BY_WORD = re.compile(
    r"^(?:the|a|an|that|this)\s+((?:\w+\s+){1,2}|(?:(?!(?:in|on|of|at|this|that|the|a|an|for|with|to|my|your)\b)\w+\s+){3})"
    r"(?:one|thing)s?\b(.*)$"
)
_DESCRIBING_HEAD = frozenset("thing object tool item hold grab take need want give pass hand whichever which".split())
_DESCRIPTION_END = re.compile(
    r"\s*(?:,|\b(?:that|which|to|for|so|when|i|you|we|i'll|i'm|i'd|give|pass|hand|please)\b)\s*"
)


def described_objects(text: str, objects: Sequence[str], part_words: Mapping[str, frozenset[str]],
                      sizes: Mapping[str, Mapping[str, float]] | None = None) -> list[str]:
    """Objects among `objects` that the request describes ("the one with the cap", "the
    thing you hold by the handle", "the ceramic one"): those whose describing words hold
    the most of the description's words, at least half of them, narrowed by its size
    words when `sizes` are given ("the big brush"). [] when there is no description or
    no object fits it."""
    m = _DESCRIBING.search(text)
    a = _DESCRIBED_BY_WORD.match(text)
    if m and DESCRIBED_THING.match(text):
        phrase = _DESCRIPTION_END.split(m.group(1), maxsplit=1)[0]
        if a and a.start(2) <= m.start():
            phrase = f"{a.group(1)} {phrase}"  # "the round one with the long handle": both say something
    elif a:
        phrase = a.group(1)
    else:
        return []
    return _fitting(phrase, objects, part_words, sizes)


def _fitting(phrase: str, objects: Sequence[str], part_words: Mapping[str, frozenset[str]],
             sizes: Mapping[str, Mapping[str, float]] | None) -> list[str]:
    words = set(re.findall(r"[a-z]+", phrase.lower()))
    size_words = [w for w in words if w in SIZE_WORDS] if sizes is not None else []
    words = noun_stems(phrase) - {"one", "thing"} - COLOUR_WORDS - set(SIZE_WORDS)
    fit = list(objects)
    if words:
        # the objects whose describing words share the most of its words, at least half of
        # them ("the trigger and the battery pack": the drill's grip has the trigger and the battery)
        hits = {o: len(words & part_words[o]) for o in objects}
        best = max(hits.values(), default=0)
        if best == 0 or 2 * best < len(words):
            return []
        fit = [o for o in objects if hits[o] == best]
    if size_words and len(fit) > 1:
        pick = by_size(size_words, fit, sizes)
        if pick is not None:
            return [pick]
        return fit if words else []
    return fit if words else []


def by_size(size_words: Sequence[str], objects: Sequence[str], sizes: Mapping[str, Mapping[str, float]]) -> str | None:
    """The one object the size words pick: clearly the largest (or smallest) by each
    measure said, else None."""
    picks = set()
    for w in size_words:
        measure, sign = SIZE_WORDS[w]
        ranked = sorted(objects, key=lambda o: -sign * sizes[o][measure])
        first, second = sizes[ranked[0]][measure], sizes[ranked[1]][measure]
        ratio = first / second if sign > 0 else second / first
        if ratio < SIZE_RATIO[measure]:
            return None
        picks.add(ranked[0])
    return picks.pop() if len(picks) == 1 else None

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


def parts_described(text: str, objects: Sequence[str], part_words: Mapping[str, frozenset[str]],
                    sizes: Mapping[str, Mapping[str, float]] | None = None) -> list[str]:
    """Objects that a short description fits ("sharp" in "the one that isn't sharp": the
    knife's and the scissors' blades; "the little one"); [] when none. For a negated
    span, where no "the one with" frames the description."""
    return _fitting(text, objects, part_words, sizes)


#: "the cutting one", "the one for drilling": an activity said as a description.
_ACTIVITY_DESCRIPTION = re.compile(
    r"^(?:the|a|an|that|this)\s+(?:(\w+ing)\s+(?:one|thing|tool)s?|(?:one|thing|tool)s?\s+for\s+(\w+ing))$"
)


def described_activity(text: str) -> str | None:
    """The activity of a description that is only one ("the cutting one" -> "cutting"),
    else None: it is grounded as the bare activity, so two objects that serve it both fit."""
    m = _ACTIVITY_DESCRIPTION.match(text)
    return (m.group(1) or m.group(2)) if m else None


#: "the teapot", "the big spork, would you": a thing asked for by a short noun phrase,
#: then perhaps a new clause.
_ASKED_THING = re.compile(
    r"^(?:the|a|an|my|your|that|this|some|those|these)\s+((?:[a-z]+\s+){0,2}?[a-z]+)"
    rf"(?:\s+(?:{'|'.join(re.escape(w) for w in sorted(CLAUSE_OPENERS, key=len, reverse=True))})\b.*)?$"
)


def unknown_thing(content: str, known: frozenset[str], cues: frozenset[str] = frozenset()) -> str | None:
    """The thing a request to hand something over names by a word the catalogue does not
    know ("pass me the teapot": no object is called that, no part, no look), else None: the
    robot must ask rather than hand over the nearest object. A name made up from what a
    catalogue object does or works on ("the screw puller", "the nail banger": a word of
    `cues`, the stems of the objects' use words) is left to the use phrases."""
    m = _ASKED_THING.match(content)
    if m is None:
        return None
    words = m.group(1).split()
    head = words[-1]
    if any(w in STOP_WORDS for w in words):  # "my gnashers a scrub": not one noun phrase
        return None
    if (head in known or head.endswith(("ing", "est")) or head in RELATIVE_WORDS
            or (head.endswith("s") and head[:-1] in known)):
        return None
    if any(verb_stem(w) in cues for w in words[:-1]) or (head.endswith("er") and _doer_stem(head) in cues):
        return None
    return m.group(1)


def _doer_stem(word: str) -> str:
    """'puller' -> 'pull', 'cutter' -> 'cut', 'flipper' -> 'flip': the verb of a doer noun."""
    w = word[:-2]
    return w[:-1] if len(w) > 3 and w[-1] == w[-2] and w[-1] not in "ls" else w
