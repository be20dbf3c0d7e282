"""Clean up a spoken request before grounding: disfluencies, corrections, negation, hand.

Spoken requests arrive with fillers ("um"), repeats ("the the"), self-corrections
("the hammer, no wait, the wrench"), negations ("not the knife, the scissors") and a
receiving hand ("to my left hand"). This module splits them into the text that says
what is wanted (`positive`), the spans that rule things out (`negative`) and the hand,
so that the grounder matches only the wanted part. Pure string work, no model; the
word lists are in `protocols/objects/language/words.yaml` (`pipeline.intent.words`).
"""
from __future__ import annotations

import re
from dataclasses import dataclass, replace

from pipeline.intent.words import load_words

_WORDS = load_words()
FILLERS = frozenset(_WORDS.fillers)
#: Multi-word fillers removed wherever they occur.
FILLER_PHRASES = tuple(_WORDS.filler_phrases)
#: Ways of addressing the robot or anyone ("love", "mate"): said at a comma or the end, they say nothing.
VOCATIVES = frozenset(_WORDS.vocatives)
#: A clause starting after one of these replaces what came before (the earlier mentions are ruled out).
CORRECTION_MARKERS = tuple(_WORDS.correction_markers)
#: The same, said only after a pause (a comma): "the hammer, hang on, the wrench".
PAUSE_CORRECTION_MARKERS = tuple(_WORDS.pause_correction_markers)
#: Words that open a negated span ("not the knife", "don't want the mug").
NEGATION_CUES = tuple(_WORDS.negation_cues)
#: Words that close a negated span and start a new positive one.
NEGATION_END = frozenset(_WORDS.negation_end)
_HAND_RE = re.compile(
    r"\b(?:(?:in|into|to|with|for|on)\s+)?(?:my|the|your)?\s*\b(left|right)\b(?:[\s-]*(?:hand(?:ed)?|side|one))?"
)


@dataclass(frozen=True)
class CleanRequest:
    """A request split into what is wanted, what is ruled out, and the receiving hand."""

    original: str
    text: str  # normalised, fillers and repeats removed, hand phrase kept
    positive: str  # what is asked for: text minus negated spans, corrected clauses and hand phrase
    negative: tuple[str, ...]  # negated or corrected-away spans
    hand: str | None  # "left" / "right" when said
    disfluent: bool  # fillers, repeats or a self-correction were removed
    corrected: tuple[str, ...] = ()  # the clauses a self-correction dropped, in order (also in `negative`)

    def with_correction_kept(self, kept: str | None = None) -> "CleanRequest":
        """The same request keeping the last dropped clause as wanted: for "the scissors, no,
        the knife, sorry, I'm cutting cheese" the knife was the correction and the speaker
        went on talking, so the knife is wanted with the rest. `kept`: only this much of
        it (the name, when only the part held was corrected)."""
        last = self.corrected[-1]
        negative = list(self.negative)
        negative.remove(last)
        kept_text = re.sub(r"\s*,\s*", " ", kept if kept is not None else last)
        return replace(self, positive=f"{kept_text} {self.positive}".strip(),
                       negative=tuple(negative), corrected=self.corrected[:-1])


#: Contractions as a recogniser writes them, without the apostrophe ("i dont want the knife").
_BARE_CONTRACTIONS = {
    "dont": "don't", "doesnt": "doesn't", "didnt": "didn't", "isnt": "isn't", "wont": "won't", "cant": "can't",
    "wasnt": "wasn't", "arent": "aren't", "shouldnt": "shouldn't", "wouldnt": "wouldn't", "couldnt": "couldn't",
    "im": "i'm", "ive": "i've", "youre": "you're", "thats": "that's", "theres": "there's", "whats": "what's",
    "itll": "it'll", "ill": "i'll",
}
#: "ill" is "i'll" only before a verb ("ill hold the handle"), not "i feel ill".
_ILL_VERB = frozenset("hold take grab have need use do get be want try go grip".split())


def normalise(text: str) -> str:
    """Lower case, words and commas only ("felt-tip" -> "felt tip", "I'd" stays "i'd"),
    contractions given their apostrophe ("dont" -> "don't")."""
    t = text.lower().replace("\u2019", "'")
    t = re.sub(r"[-_/]", " ", t)
    t = re.sub(r"[.;:!?\u2014\u2013]+", " , ", t)
    t = re.sub(r"[^a-z0-9', ]+", " ", t)
    t = re.sub(r"(?<![a-z])'|'(?![a-z])", " ", t)
    t = re.sub(r"\s*,\s*", " , ", t)
    t = re.sub(r"\s+", " ", t).strip(" ,")
    words = t.split(" ")
    for i, w in enumerate(words):
        c = _BARE_CONTRACTIONS.get(w)
        if c and (w != "ill" or (i + 1 < len(words) and words[i + 1] in _ILL_VERB)):
            words[i] = c
    return " ".join(words)


def remove_disfluencies(text: str) -> tuple[str, bool]:
    """Drop fillers, filler 'like' and immediate word repeats; True if anything was removed."""
    t = f" {text} "
    for p in FILLER_PHRASES:
        t = t.replace(f" {p} ", " ")
    tokens = t.split()
    out: list[str] = []
    changed = len(tokens) != len(text.split())
    for i, tok in enumerate(tokens):
        prev = out[-1] if out else ""
        nxt = tokens[i + 1] if i + 1 < len(tokens) else ""
        if tok in FILLERS:
            changed = True
            continue
        # 'like' as a filler: "pass me the like the flashlight", "the, like, mug"
        if tok == "like" and (prev in {"the", "a", ",", "me", "uh", ""} or nxt in {","}):
            changed = True
            continue
        if tok == prev and tok != ",":
            changed = True
            continue
        if tok == "," and (prev == "," or not out):
            continue
        out.append(tok)
    # "love", "mate", "dear" between commas or at the end
    out = [t for i, t in enumerate(out)
           if not (t in VOCATIVES and (i + 1 == len(out) or out[i + 1] == ",") and (i == 0 or out[i - 1] in {",", "please", "it"} or i + 1 == len(out)))]
    # "the , the mug" -> "the mug" (a repeat across a filler that was removed);
    # "not the not the wrench" -> "not the wrench"
    joined = " ".join(out)
    collapsed = re.sub(r"\b(\w+) , \1\b", r"\1", joined)
    collapsed = re.sub(r"\b((?:[\w']+ ){1,2}[\w']+)(?: ,)? \1\b", r"\1", collapsed)
    changed = changed or collapsed != joined
    return collapsed.strip(" ,"), changed


#: Said before a hand in the same clause, these make it the hand already in use ("I'm
#: holding the nail with my left", "I've got the pan in my right").
_HOLDING_BEFORE = re.compile(
    r"\b(?:holding|i'm holding|i am holding|i've got|i have got|i've already got|got\s+\w+(?:\s+\w+)?\s+(?:in|with)|i hold|i'll hold|stirring|keeping)\b"
)


def extract_hand(text: str) -> tuple[str | None, str]:
    """The receiving hand when said ("to my left hand", "left-handed"), and the text without it.

    When two hands are said, the one the thing goes into ("in my right hand, I'm holding
    the bolt with the left") wins; otherwise the first.
    """
    hand = None
    into = None
    spans = []
    occupied: list[str] = []
    for m in _HAND_RE.finditer(text):
        phrase = m.group(0)
        # a bare 'right' is usually "right now"/"all right"; accept it only with hand words
        bare = not re.search(r"hand|side|one|\bmy\b", phrase)
        if bare and m.group(1) == "right":
            continue
        spans.append(m.span())
        if _HOLDING_BEFORE.search(text[: m.start()].rsplit(",", 1)[-1]):
            occupied.append(m.group(1))  # "I'm holding the lamp flex in my right": that hand is full
            continue
        hand = hand or m.group(1)
        if into is None and re.match(r"(?:in|into|to)\s", phrase) and not re.match(r"\s*(?:is|'s|are|was)\b", text[m.end():]):
            into = m.group(1)
    hand = into or hand
    if hand is None and occupied:
        hand = "left" if occupied[-1] == "right" else "right"
    for a, b in reversed(spans):
        text = text[:a] + " " + text[b:]
    text = re.sub(r"\b(?:i'll take it|i'll hold it|i am|i'm)\s*(?=,|$)", " ", text)
    return hand, re.sub(r"\s+", " ", text).strip(" ,")


DETERMINERS = frozenset({"the", "a", "an", "that", "this", "my", "your", "those", "these"})


#: "don't actually", "didn't really mean": after a negation a correction marker is an adverb.
_ADVERB_MARKER = re.compile(r"\b(don't|doesn't|didn't|won't|can't|isn't|not|do not|did not)\s+(?:actually|really)\b")


def _split_corrections(text: str) -> tuple[str, list[str]]:
    """Keep the last corrected clause: 'the hammer , no wait , the wrench' -> 'the wrench'.

    A bare 'no' before a determiner is a correction too ("the knife no the scissors",
    as a recogniser writes it without commas), and an interjection at the start.
    """
    dets = "|".join(sorted(DETERMINERS))
    text = re.sub(rf"^no\s+(?:,\s+)?(?=(?:{dets})\b)", "", text)
    text = re.sub(rf"(?<=\w)\s+(?:,\s+)?no\s+(?:,\s+)?(?=(?:{dets})\b)", " , no wait , ", text)
    # "the hairbrush, no, toothbrush": a "no" between pauses takes back what came before
    text = re.sub(r"(?<=\w) , no , (?!(?:no|not|wait)\b)", " , no wait , ", text)
    # "don't actually chuck it": a marker right after a negation is an adverb, not a correction
    text = _ADVERB_MARKER.sub(r"\1", text)
    dropped: list[str] = []
    pattern = r"(?:^|\s,\s|\s)(?:" + "|".join(re.escape(m) for m in CORRECTION_MARKERS) + r")\s,?\s?"
    if PAUSE_CORRECTION_MARKERS:
        pattern += r"|\s,\s(?:" + "|".join(re.escape(m) for m in PAUSE_CORRECTION_MARKERS) + r")\s,?\s?"
    parts = re.split(pattern, f" {text} ")
    parts = [p.strip(" ,") for p in parts]
    kept = [p for p in parts if p]
    if len(kept) > 1:
        dropped.extend(kept[:-1])
        return kept[-1], dropped
    return text, dropped


#: Words after which a determiner continues the negated noun phrase ("not the one with the cap").
_JOINING = frozenset("or and nor with by of for in on from into that which you i we".split())


def _split_negation(text: str) -> tuple[str, list[str]]:
    """Remove negated spans: from a cue to the next comma or positive restart."""
    tokens = text.split()
    positive: list[str] = []
    negative: list[str] = []
    i = 0
    cues = sorted((c.split() for c in NEGATION_CUES), key=len, reverse=True)
    while i < len(tokens):
        cue = next((c for c in cues if tokens[i : i + len(c)] == c), None)
        # "no" alone at the start is an interjection ("no , the drill"), not a negation of what follows
        if cue == ["no"] and (i + 1 < len(tokens) and tokens[i + 1] in {",", "not", "don't", "no"}):
            i += 2 if tokens[i + 1] == "," else 1
            continue
        if cue == ["no"] and i > 0 and tokens[i - 1] not in {",", "and", "but", "or", "please", "so"}:
            cue = None  # "it keeps saying no controller found": not a negation of the request
        if cue in (["leave"], ["forget"]) and i > 0 and tokens[i - 1] != ",":
            cue = None  # "leave the drill, ..." rules out; "I want to leave the room" does not
        if cue is None:
            positive.append(tokens[i])
            i += 1
            continue
        if cue[0] in ("don't", "do") and positive and positive[-1] in ("i", "we"):
            positive.pop()  # "i don't need the pan": the subject goes with its negated verb
        j = i + len(cue)
        span: list[str] = []
        while j < len(tokens) and tokens[j] != "," and not (span and tokens[j] in NEGATION_END):
            # a second noun phrase starts a new, positive span: "not the knife the scissors"
            # ("not the knife or the scissors", "don't want to use the drill" and "not the
            # one with the cap" stay negated)
            if (tokens[j] in DETERMINERS and any(t in DETERMINERS for t in span)
                    and any(t not in DETERMINERS for t in span) and span[-1] not in _JOINING):
                break
            span.append(tokens[j])
            j += 1
        negative.append(" ".join(span))
        i = j
    return " ".join(positive), negative


#: A thing ruled out after it is named: "the pliers won't do", "that knife is no good".
_REJECTED_AFTER = re.compile(
    r"\b((?:the|that|this|those|these|my|your)\s+(?:[a-z]+\s+){0,2}?[a-z]+)\s+"
    r"(?:won't|will not|isn't|is not|ain't|aren't)\s+"
    r"(?:do|work|help|fit|cut it|be any good|any good|good enough|right|the right one|going to work|gonna work)\b"
    r"|\b((?:the|that|this|those|these|my|your)\s+(?:[a-z]+\s+){0,2}?[a-z]+)\s+(?:is|are|'s)\s+(?:no good|useless|too \w+)\b"
    # "the pliers will only chew up the corners", "the drill would be total overkill"
    r"|\b((?:the|that|this|those|these|my|your)\s+(?:[a-z]+\s+){0,2}?[a-z]+)\s+(?:will|would|'ll|'d|might)\s+"
    r"(?:only|just)\s+(?!do\b|work\b)[a-z]+"
    r"|\b((?:the|that|this|those|these|my|your)\s+(?:[a-z]+\s+){0,2}?[a-z]+)(?:\s+(?:would|will|might)\s+be|'d be|'ll be)\s+"
    r"(?:[a-z]+\s+){0,2}?(?:overkill|no good|no use|useless|too \w+|the wrong \w+|wrong|pointless)\b"
)


def _split_rejections(text: str) -> tuple[str, list[str]]:
    spans = []
    for m in _REJECTED_AFTER.finditer(text):
        spans.append((m.start(), m.end(), next(g for g in m.groups() if g)))
    for a, b, _ in reversed(spans):
        text = text[:a] + " , " + text[b:]
    return re.sub(r"\s+", " ", text).strip(" ,"), [g for _, _, g in spans]


def clean_request(text: str) -> CleanRequest:
    """Split a request into wanted text, ruled-out spans and the receiving hand."""
    norm = normalise(text)
    fluent, disfluent = remove_disfluencies(norm)
    hand, without_hand = extract_hand(fluent)
    corrected, dropped = _split_corrections(without_hand)
    corrected, rejected = _split_rejections(corrected)
    positive, negated = _split_negation(corrected)
    negated = [*rejected, *negated]
    positive = re.sub(r"\s*,\s*", " ", positive)
    positive = re.sub(r"\s+", " ", positive).strip()
    positive = re.sub(r"(?:\s+(?:but|and|or|so))+$", "", positive)  # "tighten this, but not with the pliers"
    return CleanRequest(
        original=text,
        text=fluent,
        positive=positive,
        negative=tuple(s for s in (*dropped, *negated) if s),
        hand=hand,
        disfluent=disfluent or bool(dropped),
        corrected=tuple(dropped),
    )
