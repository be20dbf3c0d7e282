"""What grounding knows about each object, read from the object catalogue.

Built from `pipeline.objects.load_catalogue()` (names, synonyms, uses and parts live
there, nowhere else): normalised name phrases for lexical matching, the use phrases
for semantic matching, and the regions each use implies.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from pipeline.intent.text import normalise
from pipeline.objects.catalogue import Catalogue, ObjectSpec, load_catalogue

#: Words that, right before a name, make it a verb rather than an object ("to drill a hole").
VERB_CONTEXT = frozenset(
    {"to", "i", "we", "you", "i'll", "we'll", "can", "will", "let's", "and", "must", "wanna", "gonna", "gotta"}
)

#: Opening words of use phrases that say nothing about the activity ("have a drink",
#: "take the cap off", "make pancakes"): the object's use is in the rest of the phrase.
LIGHT_VERBS = frozenset(
    "i be have take get do put make give go use need want let keep hold".split()
)


#: Words too common to tie a request to one object ("the", "my", "some", "this").
STOP_WORDS = frozenset(
    "the a an my your his her our their this that these those it its it's me i you we and or of to in on "
    "into onto out off up down with for from at by some any one thing things something please just now "
    "here there can could would will is are be am before after while when then than really very".split()
)


def verb_stem(word: str) -> str:
    """Crude verb stem: 'flipping' -> 'flip', 'hammering' -> 'hammer', 'cooks' -> 'cook'."""
    w = word.lower()
    for suffix in ("ing", "ed", "es", "s"):
        if w.endswith(suffix) and len(w) - len(suffix) >= 3:
            w = w[: -len(suffix)]
            if len(w) > 3 and w[-1] == w[-2] and w[-1] not in "aeiousl":
                w = w[:-1]
            break
    return w


def noun_stems(text: str) -> set[str]:
    """Content words of a text in the singular ("jaws" -> "jaw", "bristles" -> "bristle")."""
    def singular(w: str) -> str:
        if w.endswith("ies") and len(w) > 4:
            return w[:-3] + "y"
        return w[:-1] if w.endswith("s") and not w.endswith("ss") and len(w) > 3 else w

    return {singular(w) for w in re.findall(r"[a-z]+", text.lower()) if len(w) >= 3 and w not in STOP_WORDS}


def content_stems(text: str) -> set[str]:
    """Stemmed content words of a text (stop words and words under three letters left out)."""
    return {verb_stem(w) for w in text.replace(",", " ").split() if len(w) >= 3 and w not in STOP_WORDS}


#: Words that start a new clause after the thing asked for ("the teapot *would* you",
#: "the lighter *i'm* doing the candles").
CLAUSE_OPENERS = frozenset(
    "so to for because and can could may please pass give hand bring would will i i'm i'll i've i'd we we're "
    "we'll you she he they it it's that's there's thanks cheers ta if as when while now then with quick "
    "quickly mate yeah ok okay cos cause".split()
)

#: Words that point at a thing or say where it is, not what it is ("the other one", "the
#: one at the end", "the thingy"): a thing asked for by these is not unknown.
POINTING_WORDS = frozenset(
    "one ones thing things thingy thingie thingummy thingamajig thingamabob thingummyjig whatsit whatchamacallit "
    "doodah doohickey gizmo gadget contraption device implement utensil object item tool tools instrument kit "
    "gear stuff equipment other others same usual rest lot left right middle end front back top bottom side "
    "nearest closest furthest farthest first second third last next usual new old".split()
)

#: Words of part descriptions that say nothing about which part ("the part holding ...").
_PART_DESCRIPTION_STOP = frozenset(
    "part end side bit piece holding held hand hands little long short wide two behind drink hold plain liquid top "
    "centre striking".split()
)

#: Right before a name, these make it a place rather than the thing wanted ("in the pan").
_LOCATIVE = re.compile(
    r"\b(?:in|into|on|onto|inside|of|to|under|by|beside|behind|near|next to|in front of)\s+"
    r"(?:(?:the|a|an|my|your|this|that)\s+)?$"
)
#: Right before a name, these say the participant already has it ("I've got the pan in my
#: left"): it is not what is asked for.
_ALREADY_HELD = re.compile(
    r"\b(?:i've got|i have got|i've already got|i'm holding|i am holding|i'm already holding)\s+(?:the|my|a|an)\s+$"
)
#: After a thing's name, a clause that says something about it ("the nail for the frame is
#: only halfway in", "the drill bit's too big"): a statement, not a request for the thing.
_STATEMENT_AFTER = re.compile(
    r"^(?:'s\b|\s+(?:\w+\s+){0,4}?(?:is|are|was|were|keeps|won't|isn't|doesn't|needs|need|looks|came|broke|fell"
    r"|still)\b)"
)
#: What comes before a thing that is asked for: "where's the", "can i have a" (carriers removed).
_ASKED_FOR = re.compile(
    r"^(?:(?:where's|where is|have you got|do you have|is there|got)\s+)?"
    r"(?:(?:the|a|an|my|your|that|this|some)\s+(?:\w+\s+){0,2})?$"
)
@dataclass(frozen=True)
class UsePhrase:
    """One phrase of the phrase bank: a use of an object, or a way to name it."""

    object: str
    text: str
    use: str | None  # catalogue verb; None for a name phrase
    human_part: str
    robot_part: str
    #: a situation that calls for the use ("the onion for the soup is still whole"): matched
    #: like a phrase, but its words are no cues and it opens with no verb
    situation: bool = False

    @property
    def workpiece(self) -> str:
        """What a use phrase acts on, without its opening verb ("my hair" in "brush my
        hair"); '' for names, situations and one-word phrases."""
        words = self.text.split()
        return " ".join(words[1:]) if self.use is not None and not self.situation and len(words) > 1 else ""


@dataclass(frozen=True)
class Mention:
    """An object named in the text, found by its name or a synonym."""

    object: str
    phrase: str
    start: int
    by_head: bool = False  # matched only as the head noun of another name ("brush" in "tooth brush")
    located: bool = False  # says where something is, not what is wanted ("stir the onions in the pan")


class Lexicon:
    """Names, synonyms, parts and uses of every catalogue object, ready for matching."""

    def __init__(self, catalogue: Catalogue):
        self.catalogue = catalogue
        self.names: dict[str, tuple[str, ...]] = {}
        for obj in catalogue:
            names = {normalise(n) for n in (obj.id, obj.name, *obj.synonyms)}
            self.names[obj.id] = tuple(sorted(n for n in names if n))
        phrase_owners: dict[str, set[str]] = {}
        for oid, names in self.names.items():
            for n in names:
                phrase_owners.setdefault(n, set()).add(oid)
        self._owners = {p: tuple(sorted(o)) for p, o in phrase_owners.items()}
        alternation = "|".join(re.escape(p) for p in sorted(self._owners, key=len, reverse=True))
        self._name_re = re.compile(rf"\b({alternation})(?:s|es)?\b")
        self.phrases: tuple[UsePhrase, ...] = tuple(self._phrase_bank())
        self.parts: dict[str, tuple[str, ...]] = {o.id: o.parts for o in catalogue}
        self.vessels = frozenset(o.id for o in catalogue if o.vessel)
        self.part_words: dict[str, frozenset[str]] = {
            o.id: frozenset(noun_stems(" ".join((*o.parts, *o.part_descriptions.values())))) for o in catalogue
        }
        #: what a description of the thing may say: its parts, and what it is made of and looks like
        self.describing_words: dict[str, frozenset[str]] = {
            o.id: self.part_words[o.id] | frozenset(noun_stems(" ".join(o.looks))) for o in catalogue
        }
        self._sizes: dict[str, dict[str, float]] | None = None
        own = set(self._owners)
        others = [normalise(n) for n in catalogue.other_things if normalise(n) not in own]
        alternation = "|".join(re.escape(n) for n in sorted(others, key=len, reverse=True))
        #: a request that is only a noun phrase naming a thing outside the catalogue ("a pencil")
        self._other_any = re.compile(rf"\b(?:{alternation})(?:s|es)?\b") if others else None
        self._other_re = (
            re.compile(
                r"^(?:(?:do you have|have you got|you got|is there|are there|got|any|where is|where's|where are)\s+)?"
                r"(?:(?:the|a|an|my|your|some|any|that|this|those|these)\s+(?:pair of\s+)?(?:(?!(?:one|thing|for|with|to|of)\b)\w+\s+){0,2})?"
                rf"({alternation})(?:s|es)?(?:\s+(?:so|to|for|because|and|can|could|may|please|pass|give|hand|bring)\b.*)?$"
            )
            if others else None
        )
        #: the same after a request to hand it over ("pass me the teapot, would you"), where
        #: any clause may follow the thing asked for
        self._other_asked_re = (
            re.compile(self._other_re.pattern.replace(
                r"(?:\s+(?:so|to|for|because|and|can|could|may|please|pass|give|hand|bring)\b.*)?$",
                rf"(?:\s+(?:{'|'.join(re.escape(w) for w in sorted(CLAUSE_OPENERS, key=len, reverse=True))})\b.*)?$"))
            if others else None
        )
        #: the words of the objects' names, parts, looks and use verbs, and the words of
        #: pointing and position: a thing asked for by a word outside them is not known
        #: (the words of use phrases are left out: they name what the objects act on)
        self.known_words: frozenset[str] = frozenset(self._known_words(catalogue))
        self.activities: dict[str, frozenset[str]] = {o.id: self._activities(o) for o in catalogue}
        self.cue_words: dict[str, frozenset[str]] = {o.id: self._cue_words(o.id) for o in catalogue}
        #: stems of every object's activities and cue words: what a made-up name may be built from
        self.use_stems: frozenset[str] = frozenset().union(*self.activities.values(), *self.cue_words.values())
        self._part_re: dict[str, tuple[re.Pattern[str], ...]] = {}

    def _known_words(self, catalogue: Catalogue) -> set[str]:
        texts = []
        for o in catalogue:
            texts += [o.id, o.name, *o.synonyms, *o.parts, *o.part_descriptions.values(), *o.looks]
            texts += [u.verb for u in o.uses]
        words = {w for t in texts for w in re.findall(r"[a-z']+", normalise(t))}
        return words | {w[:-1] for w in words if w.endswith("s")} | STOP_WORDS | POINTING_WORDS

    def _phrase_bank(self):
        for obj in self.catalogue:
            h, r = obj.default_regions()
            for use in obj.uses:
                rp = use.robot_part or obj.robot_part_for(use.human_part)
                for p in dict.fromkeys((use.verb, *use.phrases)):
                    yield UsePhrase(obj.id, normalise(p), use.verb, use.human_part, rp)
                for p in dict.fromkeys(use.situations):
                    yield UsePhrase(obj.id, normalise(p), use.verb, use.human_part, rp, situation=True)
            for n in self.names[obj.id]:
                yield UsePhrase(obj.id, f"the {n}", None, h, r)

    @staticmethod
    def _activities(obj: ObjectSpec) -> frozenset[str]:
        """Verb stems of the activities an object serves: its use verbs and the verbs that
        open its use phrases ("grab" in "grab this small part"), light verbs left out."""
        out = set()
        for use in obj.uses:
            out.add(verb_stem(use.verb))
            for p in use.phrases:
                words = normalise(p).split()
                if words and words[0] not in LIGHT_VERBS and words[0] not in STOP_WORDS and "'" not in words[0]:
                    out.add(verb_stem(words[0]))
        return frozenset(out)

    def _cue_words(self, object_id: str) -> frozenset[str]:
        """Stems of the content words of an object's names and use phrases ("hair" for the
        hair brush, "screw" for the screwdriver's "take the screw out")."""
        texts = [p.text for p in self.phrases if p.object == object_id and not p.situation]
        return frozenset(content_stems(" ".join(texts)))

    @property
    def sizes(self) -> dict[str, dict[str, float]]:
        """Per object, from its mesh: `volume` of the bounding box (m^3) and `length`, its
        longest extent (m); for "the big one", "the long one". Built on first use."""
        if self._sizes is None:
            from pipeline.objects.mesh import build_object_mesh  # trimesh: only when a size is said

            self._sizes = {}
            for obj in self.catalogue:
                extents = build_object_mesh(obj).mesh.extents
                self._sizes[obj.id] = {"volume": float(extents.prod()), "length": float(extents.max())}
        return self._sizes

    def serves(self, object_id: str, verb: str) -> bool:
        """Whether the catalogue gives the object a use with this verb (stemmed)."""
        return verb_stem(verb) in self.activities[object_id]

    def spec(self, object_id: str) -> ObjectSpec:
        return self.catalogue[object_id]

    def display(self, object_id: str) -> str:
        """The name used in the template: the lower-case id reads best ("the drill head")."""
        return object_id.replace("_", " ")

    def mentions(self, text: str) -> list[Mention]:
        """Objects named in `text`, longest phrase first, skipping verb uses ("to drill")."""
        out: list[Mention] = []
        shadows = [(o.start(), o.end()) for o in self._other_any.finditer(text)] if self._other_any else []
        for m in self._name_re.finditer(text):
            if any(a <= m.start() and m.end() <= b and (b - a) > (m.end() - m.start()) for a, b in shadows):
                continue  # "the tv remote": a longer name of something else
            before = text[: m.start()].split()
            if before and before[-1] in VERB_CONTEXT:
                continue
            phrase = m.group(1)
            where = _LOCATIVE.search(text[: m.start()])
            held = _ALREADY_HELD.search(text[: m.start()]) is not None
            for oid in self._owners[phrase]:
                out.append(Mention(oid, phrase, m.start(), located=held or self._is_place(where, text, oid)))
            # the head noun of other names: "brush" also names the tooth brush
            if " " not in phrase:
                for oid, names in self.names.items():
                    if oid not in self._owners[phrase] and any(n.endswith(" " + phrase) for n in names):
                        out.append(Mention(oid, phrase, m.start(), by_head=True,
                                           located=self._is_place(where, text, oid)))
        return out

    def _is_place(self, where: "re.Match[str] | None", text: str, object_id: str) -> bool:
        """Whether a locative before a name makes it a place: "in the pan", "the bottom of
        the pan"; but "the handle of the pan" names a part of the object wanted."""
        if where is None:
            return False
        if where.group(0).split()[0] == "of":
            before = text[: where.start()].split()
            part = noun_stems(before[-1]) if before else set()
            return not (part and part <= noun_stems(" ".join(self.parts[object_id])))
        return True

    def shadowing_thing(self, text: str) -> str | None:
        """A thing outside the catalogue whose longer name holds a catalogue name ("the TV
        remote", "a bottle opener"): said anywhere in the request, it is what is asked for."""
        if self._other_any is None:
            return None
        for o in self._other_any.finditer(text):
            if not _ASKED_FOR.match(text[: o.start()]) or _STATEMENT_AFTER.match(text[o.end():]):
                continue  # "change the drill bit" is a use of the drill, not a request for a bit
            for m in self._name_re.finditer(text):
                if o.start() <= m.start() and m.end() <= o.end() and (o.end() - o.start()) > (m.end() - m.start()):
                    return o.group(0)
        return None

    def other_thing(self, content: str, asked: bool = False) -> str | None:
        """The thing a bare noun phrase names when it is not a catalogue object ("a pencil",
        "the big glass"), else None. `asked`: the request asked for it to be handed over
        ("pass me the tin opener, I'm doing beans"), so any clause may follow it."""
        pattern = self._other_asked_re if asked else self._other_re
        if pattern is None:
            return None
        m = pattern.match(content)
        if m is None or _STATEMENT_AFTER.match(re.sub(r"^(?:es|s)\b", "", content[m.end(1):])):
            return None  # "the wall plugs for the rail need holes": a statement, not a request
        return m.group(1)

    def part_mention(self, object_id: str, text: str) -> str | None:
        """A part the participant says they will hold: "by the body", "I'll hold the handle",
        "I take it from the blade"; or a word of one part's description only ("by the tube":
        the flashlight's barrel, "the tube holding the batteries")."""
        patterns = self._part_re.get(object_id)
        if patterns is None:
            words = self._part_words_alone(object_id)
            names = "|".join(re.escape(normalise(p)) for p in sorted(self.parts[object_id], key=len, reverse=True))
            described = "|".join(re.escape(w) for w in sorted(set(words) - set(map(normalise, self.parts[object_id])),
                                                               key=len, reverse=True)) or r"(?!x)x"
            adjective = r"(?:(?:metal|plastic|rubber|wooden|bottom|top|long|short|middle|thick|thin)\s+)?"
            patterns = (
                re.compile(
                    rf"\b(?:by|hold(?:ing)?|grab(?:bing)?|grip(?:ping)?|take it by|grab it by|at|a?round|(?:i'll|i will) take|(?:up\s+)?near|close to"
                    rf"|(?:take|taking|hold|grab|grip) it from)\s+"
                    rf"(?:it\s+(?:by|a?round|from)\s+)?(?:the|its|it's)\s+{adjective}({names})\b"),
                # a description's word only after "hold it by", "by", "from": "holding the nail" names a workpiece
                re.compile(rf"\b(?:(?:hold|take|grab|grip)\s+it\s+(?:by|a?round|from)|by)\s+(?:the|its)\s+{adjective}({described})\b"),
            )
            self._part_re[object_id] = patterns
        for pattern in patterns:
            m = pattern.search(text)
            if m:
                return self._part_words_alone(object_id).get(m.group(1))
        return None

    def _part_words_alone(self, object_id: str) -> dict[str, str]:
        """Words that name one part of an object: its part names, and the nouns of one
        part's description that no other part's name or description has."""
        spec = self.spec(object_id)
        out = {normalise(p): p for p in spec.parts}
        seen: dict[str, set[str]] = {}
        for p in spec.parts:
            d = spec.part_descriptions.get(p, "")
            said = {w for w in re.findall(r"[a-z]+", normalise(d)) if len(w) >= 3 and w not in STOP_WORDS}
            for w in (noun_stems(d) | said) - _PART_DESCRIPTION_STOP:
                seen.setdefault(w, set()).add(p)
        for w, owners in seen.items():
            if len(owners) == 1 and w not in out and not any(w in self.names[o] for o in self.names):
                out[w] = next(iter(owners))
        return out


@lru_cache(maxsize=4)
def lexicon_for(catalogue_path: str | None = None) -> Lexicon:
    """The lexicon of the shipped (or a given) catalogue, built once per process."""
    return Lexicon(load_catalogue(catalogue_path, check_meshes=False))
