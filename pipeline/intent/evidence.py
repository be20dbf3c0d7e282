"""What a request says, before any model is asked: one typed `RequestEvidence` record.

Each analysis stage is a plain function of text and the catalogue lexicon (no sentence
model), filling one part of the record: the cleaned request and its corrections, the
receiving hand, the objects ruled out, the objects named, the description, the verb
and what it acts on, the part the participant will hold. The decision rules
(`pipeline.intent.rules`) read only this record and the model's scores, so every stage
can be tested on plain text and every rule on fixed numbers.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Callable, Sequence

from pipeline.intent.descriptions import (
    DESCRIBED_THING,
    SIZE_WORDS,
    described_activity,
    described_objects,
    description_rest,
    only_described,
    parts_described,
    unknown_thing,
    unverifiable_description,
)
from pipeline.intent.lexicon import STOP_WORDS, Lexicon, Mention, verb_stem
from pipeline.intent.text import DETERMINERS, CleanRequest, clean_request
from pipeline.intent.words import load_words

# ---------------------------------------------------------------------- word patterns
_WORDS = load_words()
#: An apology after a correction marker ("sorry, my English"): words.yaml `apologies`.
_APOLOGY = re.compile(r"^(?:" + "|".join(re.escape(a) for a in sorted(_WORDS.apologies, key=len, reverse=True))
                      + r")\b") if _WORDS.apologies else re.compile(r"(?!x)x")

#: How a request opens before what is wanted ("can you pass me", "i want to"): words.yaml `carriers`.
_CARRIER = _WORDS.carrier_pattern()

_GENERIC_HEAD = re.compile(
    r"^(?:(?:the|a|an|that|this|my|your)\s+)?(?:\w+\s+)?(?:thing|one|tool|utensil|object|item|gadget|device|stuff|(?:bit|piece) of kit"
    r"|thingy|thingie|thingamajig|thingamabob|thingummy|whatsit|whatchamacallit|doodah|doohickey|doodad|gizmo|contraption)s?\b"
    r"\s*(?:(?:that|which|i|you|we)\s+)?(?:(?:can|could|use|need|would|will)\s+)*(?:to\s+|for\s+|with\s+)?"
    r"|^(?:something|anything|whatever|what)\s+(?:(?:do|does|did|can|could|should|would|will)\s+)?"
    r"(?:(?:i|you|we|people)\s+)?(?:(?:can|could|use|need|would|will|usually)\s+)*(?:to\s+|for\s+|with\s+)?"
)

#: Words that point at something without saying what it is; a request made of one verb
#: and these ("fix this with", "cut something") names only an activity.
DEICTIC_WORDS = frozenset(
    "this that these those it them something anything some stuff thing things with for up here there now "
    "a an the bit out please again too me us you".split()
)

#: Words that on their own name no workpiece ("unscrew *this*", "loosen *this for me*").
NO_WORKPIECE = frozenset("this that these those it them me us you for with something anything some the a an please".split())

#: "i'll hold the handle", "i'll take it by the neck": how it will be held, not what is wanted
#: (the part is read from the whole request by `Lexicon.part_mention`).
_PART_NAMES = _WORDS.held_part_alternation()  # words.yaml `held_part_words`
_HOLDING = re.compile(
    r"\s*\b(?:(?:and\s+)?(?:i'll|i will|i can|let me|so i can)\s+)?(?:hold|grab|grip)\s+(?:it\s+)?"
    rf"(?:by|a?round|at)?\s*(?:the|its)\s+{_PART_NAMES}"
    rf"|\s*\b(?:and\s+)?(?:i'll|i will|let me)\s+(?:take|have)\s+(?:it\s+)?(?:by\s+)?(?:the|its)\s+{_PART_NAMES}"
    rf"|\s*\bby\s+(?:the|its)\s+{_PART_NAMES}"
)
#: "i'll hold it by the tube with the switch on", "let me take it round the body": a clause
#: saying how it will be held, whatever the part is called, up to the next clause.
_HOLDING_CLAUSE = re.compile(
    r"\s*\b(?:(?:and|so|but)\s+)?(?:i'll|i will|i can|let me|so i can|i|i'd)\s+(?:just\s+)?(?:hold|grab|grip|take|have)\s+"
    r"(?:it|him|her|them)\s+(?:by|a?round|at|from|near|on)\s+(?:the|its|it's)\s+"
    r"(?:(?!(?:i|i'm|i'll|my|so|because|and|but|it|it's|she|he|we|they|then|please|as|cos|cause|the|a|an|with)\b)[a-z']+\s*)+"
)

#: Words after which the next word is a verb ("need *to* sync it", "*i'll* pair it").
BEFORE_VERB = frozenset("to i'll i we and please just gonna wanna gotta need have got".split())

#: Where a request goes on to a second action: "twist the cap off and fill it up".
NEXT_ACTION = re.compile(r"\s(?:and then|and|then)\s")

#: A request that ends on where things go: "the thing you cook eggs in", "what I drink from".
INSIDE = re.compile(
    r"\b(?:in|into|out of|from)(?: it)?$"
    # or a preposition left stranded mid-sentence: "nothing to put them in on the hob"
    r"|\b(?:put|pour|cook|fry|keep|carry|store|heat|warm)\s+(?:\w+\s+){0,3}?(?:in|into)\b"
    r"(?!\s+(?:the|a|an|my|your|this|that|these|those|some|it|them|here|there)\b)"
)

#: Words that start no request for a use: a subject, a determiner, "that's" ("the wrench",
#: "it's only a picture hook"): the request then has no opening verb.
_NOT_A_VERB = STOP_WORDS | DETERMINERS | frozenset("she he they we're they're you're there's".split())

#: Asking for a thing to be handed over ("pass me", "can I have", "I need"), said before what is wanted.
_HANDOVER = re.compile(
    r"\b(?:pass|give|hand|bring|get|chuck|toss|fetch|grab|lend|borrow|have|want|need|like|gimme|after|looking for|seen)\b")

#: "..., so give me the one with the lens": a request to hand over said after the situation.
_LATE_HANDOVER = re.compile(r"\b(?:give|pass|hand|bring|get|chuck|toss|fetch|grab)\s+(?:me|us)\s+(?=\S)")

_FUNCTION_WORDS = frozenset(
    "the a an my your this that it me i you and or of to please just now here there some".split()
)


# ---------------------------------------------------------------------- text helpers
def activity_only(core: str) -> str | None:
    """The verb of a request that names only an activity ("cook", "fix this with"), else None."""
    words = core.split()
    if not words or any(w in DEICTIC_WORDS for w in words[:1]):
        return None
    rest = [w for w in words[1:] if w not in DEICTIC_WORDS]
    return None if rest else words[0]


def strip_generic_head(content: str) -> str:
    """'the thing i cut paper with' -> 'cut paper with'; '' when only a generic noun is left."""
    return _GENERIC_HEAD.sub("", content, count=1).strip()


def request_content(text: str) -> str:
    """The request minus its carrier phrase ("can you pass me", "i want to") and 'please'."""
    prev = None
    while prev != text:
        prev, text = text, _CARRIER.sub("", text).strip()
    text = re.sub(r"\bplease\b", " ", text)
    text = re.sub(r"\s+", " ", text).strip()
    return text


def remove_holding(text: str, keep_empty: bool = False) -> str:
    """The request without the words that say which part the participant will hold
    (the text itself if nothing else is left, unless `keep_empty`)."""
    out = re.sub(r"\s+", " ", _HOLDING.sub(" ", _HOLDING_CLAUSE.sub(" ", text))).strip()
    return out if out or keep_empty else text


def remove_places(text: str, mentions: Sequence[Mention]) -> str:
    """The text without the names that only say where something is ("stir the onions in
    the pan" -> "stir the onions in")."""
    for m in sorted((m for m in mentions if m.located), key=lambda m: -m.start):
        end = m.start + len(m.phrase)
        while end < len(text) and text[end].isalpha():  # plural ending
            end += 1
        head = re.sub(r"(?:the|a|an|my|your|this|that)\s+$", "", text[: m.start])
        text = head + text[end:]
    return re.sub(r"\s+", " ", text).strip()


def remove_names(lexicon: Lexicon, text: str, objects: Sequence[str]) -> str:
    """The request without the names of `objects` and without filler words left around them."""
    for o in objects:
        for n in sorted(lexicon.names[o], key=len, reverse=True):
            text = re.sub(rf"\b{re.escape(n)}(?:s|es)?\b", " ", text)
    words = [w for w in text.split() if w not in _FUNCTION_WORDS]
    return " ".join(words) if words else ""


def handed_over(positive: str, content: str) -> bool:
    """Whether the request asks for the thing to be handed over before saying what it is
    ("pass me the teapot", "I need the tin opener"), rather than naming it first."""
    words = content.split()
    if not words or words[0] not in DETERMINERS:  # "i want to comb my hair": a verb, not a thing
        return False
    head = " ".join(words[:3])
    i = positive.find(head)
    return i > 0 and _HANDOVER.search(positive[:i]) is not None


def late_request(content: str) -> str:
    """What follows a request to hand over said after the situation ("the bulb's blown
    so give me the one with the lens" -> "the one with the lens"), '' when there is none."""
    ms = list(_LATE_HANDOVER.finditer(content))
    if not ms or ms[-1].start() == 0:
        return ""
    return request_content(content[ms[-1].end():])


def remove_excluded(text: str, lexicon: Lexicon, excluded: Sequence[str]) -> str:
    """The text without the names of objects ruled out ("the drill, no, not the drill, it's
    only a picture hook": the drill said again is not what the rest is about)."""
    for m in sorted((m for m in lexicon.mentions(text) if m.object in excluded and not m.by_head),
                    key=lambda m: -m.start):
        end = m.start + len(m.phrase)
        while end < len(text) and text[end].isalpha():
            end += 1
        head = re.sub(r"(?:the|a|an|my|your|this|that)\s+$", "", text[: m.start])
        text = head + text[end:]
    return re.sub(r"\s+", " ", text).strip()


def negated_description(span: str, text: str) -> bool:
    """Whether a negated span describes a thing ("not the one you grip with", "the one
    that isn't sharp"), rather than saying what is missing ("there's no bulb up there")."""
    if DESCRIBED_THING.match(span):
        return True
    return re.search(rf"\b(?:one|thing|tool)s?\s+(?:that|which)(?:'s|\s+is)?\s+(?:isn't|not)\s+{re.escape(span)}",
                     text) is not None


def sizes_if_said(lexicon: Lexicon, text: str) -> dict[str, dict[str, float]] | None:
    """The objects' sizes when the text has a size word (they are built on first use)."""
    return lexicon.sizes if set(text.split()) & SIZE_WORDS.keys() else None


# ---------------------------------------------------------------------- the record
@dataclass(frozen=True)
class Mentions:
    """Objects the request names: all of them, the wanted ones on the table, the ones
    named outright (not by a shared head noun), and those named but not on the table."""

    every: tuple[Mention, ...]
    named: tuple[str, ...]
    direct: frozenset[str]
    absent: tuple[str, ...]


@dataclass(frozen=True)
class Description:
    """What the request says about the thing instead of its name."""

    described: tuple[str, ...] = ()  # objects whose parts/looks the description fits
    only_described: bool = False  # nothing but a description ("the one with the cap")
    unverifiable: bool = False  # only size, colour or material ("the plastic one")
    other_thing: str | None = None  # a thing outside the catalogue ("a pencil")
    unknown: bool = False  # other_thing is a word the catalogue does not know (not a listed other thing)


@dataclass(frozen=True)
class VerbPhrase:
    """The request's opening verb and what it acts on."""

    core: str  # the request without carrier and generic head ("cut paper with")
    verb: str  # its first word ("cut"), '' when none
    workpiece: str  # what the verb acts on ("paper with"), '' when nothing to compare
    bare: str | None  # the verb, when the request names only an activity ("cook")
    serving: tuple[str, ...]  # open objects the catalogue says serve the verb
    use_verb: tuple[str, ...]  # the subset whose catalogue use verbs include it


@dataclass(frozen=True)
class RequestEvidence:
    """Everything the model-free stages found in one request, for one scene."""

    utterance: str
    scene: tuple[str, ...]
    clean: CleanRequest
    hand: str
    hand_stated: bool
    excluded: tuple[str, ...]
    open_ids: tuple[str, ...]  # scene objects still in question (after exclusions and description)
    mentions: Mentions
    content: str  # the wanted text without carrier, places and the part held
    description: Description
    verb: VerbPhrase
    residual: str  # what is said besides the names of the named objects
    held_parts: dict[str, str] = field(default_factory=dict)  # object -> part the participant will hold

    @property
    def named(self) -> tuple[str, ...]:
        return self.mentions.named

    @property
    def described(self) -> tuple[str, ...]:
        return self.description.described


# ---------------------------------------------------------------------- stages
def clean_stage(utterance: str) -> CleanRequest:
    """Cleaning: fillers, repeats, corrections, negations and the hand split apart."""
    return clean_request(utterance)


def correction_stage(clean: CleanRequest, lexicon: Lexicon) -> CleanRequest:
    """A correction that turns out to be the name wanted: "the scissors, no, the knife,
    sorry, I'm cutting cheese" (corrected to a name, then went on talking), or "the wrench
    by the handle, actually I'll take it by the head" (only the part held was corrected:
    the name stands, the new part wins)."""
    if (clean.corrected and (len(clean.corrected) >= 2 or _APOLOGY.match(clean.positive))
            and not lexicon.mentions(clean.positive)
            and lexicon.mentions(clean.corrected[-1])):  # "... screwdriver, sorry, my English"
        return clean.with_correction_kept()
    if clean.corrected and (not remove_holding(clean.positive, keep_empty=True)
                            or _HOLDING_CLAUSE.match(clean.positive)):  # "... hold on, let me take it round the body"
        said = lexicon.mentions(clean.corrected[-1])
        if said:
            return clean.with_correction_kept(" ".join(dict.fromkeys(m.phrase for m in said)))
    return clean


def hand_stage(clean: CleanRequest, default_hand: str) -> tuple[str, bool]:
    """The receiving hand: the one said, else the default; and whether it was said."""
    return (clean.hand or default_hand), clean.hand is not None


#: A judge of negated descriptions that the lexicon cannot settle: (span, objects) ->
#: the objects it fits clearly ([] when none). The grounder passes its sentence model.
FitsClearly = Callable[[str, Sequence[str]], list[str]]


def exclusion_stage(clean: CleanRequest, scene: Sequence[str], lexicon: Lexicon,
                    fits_clearly: FitsClearly | None = None) -> tuple[str, ...]:
    """Scene objects a negation or a correction rules out. A name said again after a
    correction ("the cup- sorry, the mug") is not ruled out, unless the speaker asks for
    "the other" one ("not the hairbrush, the other brush"). A negated description ("the
    one that isn't sharp") rules out what its words fit, else what `fits_clearly` says."""
    other = re.search(r"\bother\b", clean.positive) is not None
    again = [m for m in lexicon.mentions(clean.positive) if not m.located and not m.by_head]
    said = set() if other else {m.object for m in again}
    # after a correction, a name said again keeps its object only when the request turns
    # to it ("the cup- sorry, the mug"), not when the rest says why it will not do ("the
    # pliers will only chew up the corners", "she can't carry a mug")
    turned_to = set() if other else {m.object for m in again if opens_with(clean.positive, m)}
    excluded: list[str] = []
    for span in clean.negative:
        mentions = lexicon.mentions(span)
        corrected = span in clean.corrected
        if not mentions and not corrected and span in _POINTING_BACK:  # "the scissors... no, not those"
            back = last_named_before(lexicon, clean.text, span, scene)
            if back is not None and back not in excluded and not said_after(lexicon, clean.text, f"not {span}", back):
                excluded.append(back)
            continue
        for m in mentions:
            if m.by_head or m.object not in scene or m.object in excluded:
                continue
            # a shared head noun ("not the brush for the teeth") says nothing about which was said last
            shared = any(o.phrase == m.phrase and o.object != m.object for o in mentions)
            kept = (m.object in turned_to) if corrected else (
                m.object in said and (shared or not last_said_in(lexicon, clean.text, span, m.object)))
            if not kept:
                excluded.append(m.object)
        if not mentions and span not in clean.corrected and negated_description(span, clean.text):
            left = [o for o in scene if o not in excluded]
            out = [o for o in described_away(span, left, lexicon, fits_clearly) if o not in said]
            if len(out) < len(left):
                excluded.extend(out)
    return tuple(excluded)


#: Words that may come before the name a correction turns to ("sorry, I mean the mug",
#: "actually, I'll take the hammer by the head").
_TURNING = frozenset("i i'll i'd i'm take have grab hold want need mean like just then ok okay oh yes yeah so "
                     "actually it's give pass hand me us can could you please get use".split()) | DETERMINERS


def opens_with(positive: str, mention: Mention) -> bool:
    """Whether the wanted text opens with this name (only words of asking before it)."""
    return all(w in _TURNING for w in positive[: mention.start].split())


#: A negated pronoun points back at the thing named last: "the scissors... oh no, not those".
_POINTING_BACK = frozenset({"those", "that", "that one", "them", "it", "this", "this one", "these", "those ones"})


def last_named_before(lexicon: Lexicon, text: str, span: str, scene: Sequence[str]) -> str | None:
    """The scene object named last before the negated `span` in the whole request, else None."""
    at = text.rfind(f"not {span}")
    if at < 0:
        return None
    before = [m for m in lexicon.mentions(text[:at]) if m.object in scene and not m.by_head and not m.located]
    return max(before, key=lambda m: m.start).object if before else None


def said_after(lexicon: Lexicon, text: str, span: str, obj: str) -> bool:
    """Whether the object is named again after the last occurrence of `span` in the text."""
    at = text.rfind(span)
    return at >= 0 and any(m.object == obj and not m.by_head and m.start >= at + len(span)
                           for m in lexicon.mentions(text))


def last_said_in(lexicon: Lexicon, text: str, span: str, obj: str) -> bool:
    """Whether the object's last mention in the whole request is in the negated `span`
    ("the drill, no, not the drill, it's only a picture hook"), rather than said again
    after it ("not the small knife, the big knife"). False when the span is not found."""
    at = text.rfind(span)
    if at < 0:
        return False
    last = max((m.start for m in lexicon.mentions(text) if m.object == obj and not m.by_head), default=-1)
    return at <= last < at + len(span)


def described_away(span: str, objects: Sequence[str], lexicon: Lexicon,
                   fits_clearly: FitsClearly | None = None) -> list[str]:
    """The objects a negated description fits: by their parts' words, else the ones
    `fits_clearly` names; [] when it fits none clearly."""
    if not objects:
        return []
    by_parts = parts_described(span, objects, lexicon.describing_words, sizes_if_said(lexicon, span))
    if by_parts:
        return by_parts
    core = strip_generic_head(request_content(span))
    if not core or not set(core.split()) - DEICTIC_WORDS or fits_clearly is None:
        return []
    return fits_clearly(core, objects)


def mention_stage(clean: CleanRequest, lexicon: Lexicon, scene: Sequence[str],
                  open_ids: Sequence[str]) -> Mentions:
    """Objects named in what is wanted; "in the pan" is a place, not a request."""
    every = tuple(lexicon.mentions(clean.positive))
    wanted = [m for m in every if not m.located]
    named = tuple(o for o in dict.fromkeys(m.object for m in wanted) if o in open_ids)
    direct = frozenset(m.object for m in wanted if not m.by_head)
    absent = tuple(o for o in dict.fromkeys(m.object for m in wanted if not m.by_head) if o not in scene)
    return Mentions(every, named, direct, absent)


def content_stage(clean: CleanRequest, mentions: Mentions, lexicon: Lexicon | None = None,
                  excluded: Sequence[str] = ()) -> str:
    """The wanted text without carrier, places, the part the participant will hold and the
    names of objects ruled out."""
    text = remove_places(clean.positive, mentions.every)
    if excluded and lexicon is not None:
        text = remove_excluded(text, lexicon, excluded) or text
    return request_content(remove_holding(text))


def description_stage(content: str, open_ids: Sequence[str], lexicon: Lexicon, mentions: Mentions,
                      asked: bool = False) -> Description:
    """A description of the thing by parts, shape or material, when nothing is named; the
    thing asked for when it is outside the catalogue. `asked`: the request asked for the
    thing to be handed over before saying what it is (`handed_over`)."""
    described: list[str] = []
    if not mentions.named and not mentions.absent:
        described = described_objects(content, open_ids, lexicon.describing_words, sizes_if_said(lexicon, content))
        late = late_request(content) if not described else ""
        if late:  # "the bulb's blown, so give me the one with the lens and the reflector"
            described = described_objects(late, open_ids, lexicon.describing_words, sizes_if_said(lexicon, late))
    other = lexicon.other_thing(content, asked) or lexicon.shadowing_thing(content)
    unknown = False
    if other is None and asked and not mentions.every:
        other = unknown_thing(content, lexicon.known_words, lexicon.use_stems)
        unknown = other is not None
    return Description(tuple(described), only_described(content), unverifiable_description(content), other, unknown)


def verb_stage(content: str, description: Description, open_ids: Sequence[str], lexicon: Lexicon, *,
               phrase_verbs: bool = True, activity_test: bool = True, workpiece_test: bool = True) -> VerbPhrase:
    """The opening verb, what it acts on, and which objects serve it."""
    core = strip_generic_head(content) or described_activity(content) or ""
    if len(description.described) > 1 and (rest := description_rest(content)):
        core = rest  # "the thing with jaws that snips wire": what it does decides among them
    words = core.split()
    workpiece = " ".join(words[1:]) if workpiece_test and len(words) > 1 else ""
    if not set(workpiece.split()) - NO_WORKPIECE:
        workpiece = ""  # "loosen this for me": nothing to compare
    verb = words[0] if words and words[0] not in _NOT_A_VERB and "'" not in words[0] else ""
    if not verb:
        workpiece = ""
    use_verb = tuple(o for o in open_ids if verb and has_use_verb(lexicon, o, verb))
    if phrase_verbs:
        serving = tuple(o for o in open_ids if verb and lexicon.serves(o, verb))
    else:
        serving = use_verb
    bare = activity_only(core) if activity_test else None
    return VerbPhrase(core, verb, workpiece, bare, serving, use_verb)


def has_use_verb(lexicon: Lexicon, obj: str, verb: str) -> bool:
    """Whether `verb` (stemmed) is one of the object's catalogue use verbs."""
    v = verb_stem(verb)
    return any(verb_stem(u.verb) == v for u in lexicon.spec(obj).uses)


def held_part_stage(clean: CleanRequest, lexicon: Lexicon, scene: Sequence[str]) -> dict[str, str]:
    """The part the participant says they will hold ("by the body"), per scene object
    whose parts include it."""
    out = {}
    for o in scene:
        p = lexicon.part_mention(o, clean.positive)
        if p is not None:
            out[o] = p
    return out


def analyse(utterance: str, scene: Sequence[str], lexicon: Lexicon, *, default_hand: str = "right",
            fits_clearly: FitsClearly | None = None, phrase_verbs: bool = True, activity_test: bool = True,
            workpiece_test: bool = True) -> RequestEvidence:
    """Every stage in order; `scene` must already be catalogue ids (`grounding.check_scene`)."""
    scene = tuple(scene)
    clean = correction_stage(clean_stage(utterance), lexicon)
    hand, stated = hand_stage(clean, default_hand)
    excluded = exclusion_stage(clean, scene, lexicon, fits_clearly)
    open_ids = [o for o in scene if o not in excluded]
    mentions = mention_stage(clean, lexicon, scene, open_ids)
    content = content_stage(clean, mentions, lexicon, excluded)
    description = description_stage(content, open_ids, lexicon, mentions, handed_over(clean.positive, content))
    if description.described:  # only the objects with the parts described stay in question
        open_ids = list(description.described)
    verb = verb_stage(content, description, open_ids, lexicon, phrase_verbs=phrase_verbs,
                      activity_test=activity_test, workpiece_test=workpiece_test)
    residual = remove_names(lexicon, content, mentions.named) if mentions.named else ""
    return RequestEvidence(
        utterance=utterance, scene=scene, clean=clean, hand=hand, hand_stated=stated, excluded=excluded,
        open_ids=tuple(open_ids), mentions=mentions, content=content, description=description, verb=verb,
        residual=residual, held_parts=held_part_stage(clean, lexicon, scene),
    )
