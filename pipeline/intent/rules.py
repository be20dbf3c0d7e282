"""Decision rules of the embedded grounder: an ordered table of small objects.

Each rule reads the model-free `RequestEvidence` and the sentence model's `Scores` and
either decides (`Decision`) or passes (None) to the next. The first rule that decides
wins; its name is recorded in `Intent.decided_by`, and the names of the rules passed
before it in `Intent.trace`. Any rule can be switched off by name
(`EmbeddedConfig.rules_off`), which is how its worth is measured (`bench_intent.py
--ablations`). `leader` is last and always decides.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Protocol, Sequence

import numpy as np

from pipeline.intent.descriptions import SIZE_WORDS, by_size
from pipeline.intent.evidence import INSIDE, RequestEvidence
from pipeline.intent.lexicon import Lexicon, content_stems


@dataclass(frozen=True)
class Scores:
    """What the sentence model says about one request, per open scene object.

    `scores`: best cosine over the object's phrases (with the verb bonus for a catalogue
    use verb) and that phrase's index (-1: none); `doubt`: the same with the bonus for
    phrase verbs too; `ranked`: open objects by `scores`, best first; `generic`: the
    request's best cosine with phrases that name nothing; `besides`: for named objects,
    the fit of what is said besides their names; `workpiece_fit`: per object, the best
    cosine of what the verb acts on with its use phrases' workpieces (None: nothing to
    compare); `own_best`: best cosine over the phrases the object does not share (None
    when it has none or there was nothing to compare); `name_fit`: for a thing asked for
    by a word the catalogue does not know, per object the best cosine of that thing alone
    ("the snips") with the object's names.
    """

    scores: Mapping[str, tuple[float, int]]
    doubt: Mapping[str, tuple[float, int]]
    ranked: tuple[str, ...]
    generic: float | None = None
    besides: Mapping[str, tuple[float, int]] = field(default_factory=dict)
    workpiece_fit: Mapping[str, float] | None = None
    own_best: Mapping[str, float | None] = field(default_factory=dict)
    name_fit: Mapping[str, float] = field(default_factory=dict)

    @classmethod
    def fixed(cls, scores: Mapping[str, float], *, doubt: Mapping[str, float] | None = None, **kw) -> "Scores":
        """Scores from plain numbers (phrase index -1), ranked by them: for tests of the rules."""
        sc = {o: (float(v), -1) for o, v in scores.items()}
        db = {o: (float(v), -1) for o, v in (doubt or scores).items()}
        ranked = tuple(sorted(sc, key=lambda o: -sc[o][0]))
        kw.setdefault("own_best", {o: None for o in sc})
        return cls(scores=sc, doubt=db, ranked=ranked, **kw)

    def top(self) -> float:
        return self.scores[self.ranked[0]][0] if self.ranked else 0.0


@dataclass(frozen=True)
class Decision:
    """What a rule decided: the object (None: nothing on the table fits), whether to ask
    first, the candidates to ask about, why, a confidence, and (when the rule reorders
    them) the objects in its order."""

    object: str | None
    ambiguous: bool = False
    candidates: tuple[str, ...] = ()
    reason: str = ""
    confidence: float = 0.0
    ranked: tuple[str, ...] | None = None
    rule: str = ""
    note: str = ""  # what a later step (the calibrated decision) made of it, for the trace


class Rule(Protocol):
    name: str

    def decide(self, ev: RequestEvidence, sc: Scores) -> Decision | None: ...


class _Rule:
    """A rule with the catalogue lexicon and the grounder's thresholds at hand."""

    name = ""

    def __init__(self, lexicon: Lexicon, config):
        self.lexicon = lexicon
        self.cfg = config

    def decide(self, ev: RequestEvidence, sc: Scores) -> Decision | None:  # pragma: no cover - interface
        raise NotImplementedError


# ------------------------------------------------------------------ lexical rules
class NothingOpen(_Rule):
    """Every object on the table was ruled out ("not the knife, nor the mug, nor ...")."""

    name = "nothing_open"

    def decide(self, ev, sc):
        if not ev.open_ids:
            return Decision(None, reason="every object on the table was ruled out")
        return None


class OneNamed(_Rule):
    """Exactly one object on the table is named."""

    name = "one_named"

    def decide(self, ev, sc):
        if len(ev.named) == 1:
            return Decision(ev.named[0], confidence=self.cfg.named_confidence)
        return None


class SeveralNamed(_Rule):
    """Several objects fit a name (one outright, others by a shared head noun "brush"):
    a size word, or what is said besides the name when it separates them clearly, decides;
    otherwise ask."""

    name = "several_named"

    def decide(self, ev, sc):
        named = ev.named
        if len(named) < 2:
            return None
        only_direct = [o for o in named if o in ev.mentions.direct]
        besides = {o: sc.besides.get(o, (0.0, -1)) for o in named}
        order = sorted(named, key=lambda o: -besides[o][0])
        gap = besides[order[0]][0] - besides[order[1]][0]
        sized = [w for w in ev.residual.split() if w in SIZE_WORDS]
        if sized and (pick := by_size(sized, named, self.lexicon.sizes)) is not None:
            return Decision(pick, confidence=self.cfg.named_confidence)  # "the big brush"
        if len(only_direct) == 1 and order[0] == only_direct[0] and gap >= self.cfg.margin:
            return Decision(order[0], confidence=self.cfg.named_confidence)
        return Decision(order[0], ambiguous=True, candidates=tuple(order),
                        reason=f"several objects on the table fit the name: {', '.join(order)}")


class OneDescribed(_Rule):
    """A description by parts or looks fits exactly one object on the table."""

    name = "one_described"

    def decide(self, ev, sc):
        if len(ev.described) == 1:
            return Decision(ev.described[0], confidence=self.cfg.named_confidence)
        return None


class DescriptionFitsSeveral(_Rule):
    """Nothing but a description, and it fits several objects: ask."""

    name = "description_fits_several"

    def decide(self, ev, sc):
        if ev.described and ev.description.only_described:
            return Decision(sc.ranked[0], ambiguous=True, candidates=sc.ranked,
                            reason=f"the description fits several objects: {', '.join(sc.ranked)}")
        return None


class UnverifiableDescription(_Rule):
    """Size, colour or material only: the catalogue cannot single one out, so ask."""

    name = "unverifiable_description"

    def decide(self, ev, sc):
        if ev.description.unverifiable:
            return Decision(sc.ranked[0], ambiguous=True, candidates=sc.ranked,
                            reason="the description (size, colour or material) does not single out one object on the table")
        return None


class NamedAbsent(_Rule):
    """An object is named that is not on the table."""

    name = "named_absent"

    def decide(self, ev, sc):
        if ev.mentions.absent:
            return Decision(None, ambiguous=True, reason=f"not on the table: {', '.join(ev.mentions.absent)}")
        return None


class OtherThing(_Rule):
    """A thing outside the catalogue is asked for ("a pencil", "the TV remote"). A word
    the catalogue does not know ("the snips") is a name the model may still know: when
    the best match of one object is one of its names, clearly (`unknown_name_min_score`,
    ahead by `margin`), it is that object; otherwise ask, offering no neighbour."""

    name = "other_thing"

    def decide(self, ev, sc):
        other = ev.description.other_thing
        if other is None:
            return None
        if ev.description.unknown and sc.name_fit:
            fit = sorted(sc.name_fit.items(), key=lambda kv: -kv[1])
            best, s = fit[0]
            second = fit[1][1] if len(fit) > 1 else 0.0
            if s >= self.cfg.unknown_name_min_score and s - second >= self.cfg.margin:
                return Decision(best, confidence=float(s), note=f"{other}: a name of {best} (cosine {s:.2f})")
        return Decision(None, ambiguous=True, reason=f"not on the table: {other} (not a catalogue object)")


class NoContent(_Rule):
    """Nothing is said besides the carrier ("pass me that", "not the knife"): the one
    object left, else ask."""

    name = "no_content"

    def decide(self, ev, sc):
        if ev.content:
            return None
        if len(ev.open_ids) == 1:
            return Decision(ev.open_ids[0], confidence=0.9)
        reason = "the request only rules objects out" if ev.excluded else "the request does not say which object"
        return Decision(sc.ranked[0], ambiguous=True, candidates=sc.ranked, reason=reason)


class BareActivity(_Rule):
    """Only an activity ("I want to cook") that several objects on the table serve: ask,
    whatever the phrase similarities say (`EmbeddedConfig.activity_test`)."""

    name = "bare_activity"

    def decide(self, ev, sc):
        v = ev.verb
        if v.bare is not None and len(v.serving) > 1:
            cands = tuple(o for o in sc.ranked if o in v.serving)
            return Decision(sc.ranked[0], ambiguous=True, candidates=cands,
                            reason=f"the request names only an activity ({v.bare}) that several objects serve: "
                                   f"{', '.join(cands)}")
        return None


class NothingSpecific(_Rule):
    """The request is closer to phrases that name nothing ("the thing") than to any
    object's: the one object left after exclusions, else ask."""

    name = "nothing_specific"

    def decide(self, ev, sc):
        if sc.generic is None or sc.generic < sc.top():
            return None
        if ev.excluded and len(ev.open_ids) == 1:  # "not the hammer or the pliers, the other one"
            return Decision(ev.open_ids[0], confidence=0.9)
        return Decision(sc.ranked[0], ambiguous=True, candidates=sc.ranked, reason="the request names nothing specific")


# ------------------------------------------------------------------ rules on the scores
@dataclass(frozen=True)
class ScoreView:
    """The scores in rank order with what the score rules share."""

    ranked: tuple[str, ...]
    s: np.ndarray
    probs: np.ndarray
    text: str
    unclear: bool
    shared_reading: bool

    def close(self, width: float) -> list[str]:
        return [o for o, v in zip(self.ranked, self.s) if self.s[0] - v < width]


def score_view(ev: RequestEvidence, sc: Scores, lexicon: Lexicon, cfg) -> ScoreView:
    """Rank order (an exact tie with one vessel, for "what do I fry these in", puts the
    vessel first), softmax confidences, and whether the call is unclear."""
    ranked = list(sc.ranked)
    text = ev.verb.core or ev.content
    s = np.array([sc.scores[o][0] for o in ranked])
    tied = [o for o, v in zip(ranked, s) if s[0] - v < 1e-9]
    vessels = [o for o in tied if o in lexicon.vessels]
    if len(tied) > 1 and len(vessels) == 1 and INSIDE.search(text):
        ranked = [vessels[0], *(o for o in ranked if o != vessels[0])]
    probs = np.exp((s - s.max()) / cfg.temperature)
    probs /= probs.sum()
    unclear = bool(s[0] < cfg.min_score or (len(s) > 1 and s[0] - s[1] < cfg.margin))
    own = sc.own_best.get(ranked[0])
    # a tie is a shared use; when it fits clearly better than anything the leader does
    # alone ("get this zip tie off the cable"), that shared use is the reading
    shared = len(tied) > 1 and (own is None or own < s[0] - cfg.margin / 2)
    return ScoreView(tuple(ranked), s, probs, text, unclear, shared)


def cues_agree(lexicon: Lexicon, text: str, verb: str, close: Sequence[str], tie: bool = False) -> bool:
    """Whether the lexical cues of a close call all point at its leader `close[0]`.

    Cues: the opening verb, if some close object serves it, and each content word that
    occurs in some close object's names or phrases. A cue that every close object shares
    says nothing; every other cue must be the leader's alone, and there must be one. An
    exact `tie` is a use the close objects share ("cut the zip tie"): only asking for a
    vessel separates them ("what do I fry these in").
    """
    leader = close[0]
    pointers: list[set[str]] = []
    if verb and not tie:
        pointers.append({o for o in close if lexicon.serves(o, verb)})
    for w in (set() if tie else content_stems(text)):
        pointers.append({o for o in close if w in lexicon.cue_words[o]})
    if INSIDE.search(text):  # "what you cook an omelette in": a vessel
        pointers.append({o for o in close if o in lexicon.vessels})
    telling = [p for p in pointers if p and len(p) < len(close)]
    return bool(telling) and all(p == {leader} for p in telling)


class _ScoreRule(_Rule):
    def view(self, ev, sc) -> ScoreView:
        return score_view(ev, sc, self.lexicon, self.cfg)

    def close_call(self, ev, sc, v: ScoreView) -> list[str] | None:
        """The close objects when the top two are within `margin` and no lexical cue
        settles it (`cue_agreement`), else None."""
        cfg = self.cfg
        if len(v.s) < 2 or v.s[0] - v.s[1] >= cfg.margin:
            return None
        close = v.close(cfg.margin)
        if cfg.cue_agreement and ev.verb.bare is None and cues_agree(
                self.lexicon, v.text, ev.verb.verb, close, v.shared_reading):
            return None
        return close

    def weak_fit_unclear(self, v: ScoreView) -> bool:
        """Best fit below `min_score` and not clearly ahead of the next (`weak_fit_*`)."""
        cfg = self.cfg
        s = v.s
        weak_but_clear = (cfg.weak_fit_lead > 0 and s[0] >= cfg.weak_fit_floor
                          and (len(s) == 1 or s[0] - s[1] >= cfg.weak_fit_lead))
        return bool(s[0] < cfg.min_score and not weak_but_clear)


class VesselForInside(_ScoreRule):
    """No clear fit, but the request asks for something things go in ("the thing the
    eggs go in") and one object on the table is a vessel."""

    name = "vessel_for_inside"

    def decide(self, ev, sc):
        v = self.view(ev, sc)
        vessels = [o for o in v.ranked if o in self.lexicon.vessels]
        if v.unclear and len(vessels) == 1 and INSIDE.search(v.text):
            chosen = vessels[0]
            return Decision(chosen, confidence=float(v.probs[v.ranked.index(chosen)]),
                            ranked=(chosen, *(o for o in v.ranked if o != chosen)))
        return None


class NothingFitsClearly(_ScoreRule):
    """The best fit is below `min_score` (and not a weak but clear lead): ask."""

    name = "nothing_fits_clearly"

    def decide(self, ev, sc):
        v = self.view(ev, sc)
        if not self.weak_fit_unclear(v):
            return None
        close = [o for o, x in zip(v.ranked, v.s) if x >= v.s[0] - 2 * self.cfg.margin]
        cands = tuple(close if len(close) > 1 else v.ranked)
        return Decision(v.ranked[0], ambiguous=True, candidates=cands, ranked=v.ranked, confidence=float(v.probs[0]),
                        reason=f"nothing on the table fits clearly (best {v.ranked[0]} at {v.s[0]:.2f})")


class Workpiece(_ScoreRule):
    """A close call on a verb all close objects serve ("cut my fringe": knife and
    scissors) is decided by what it acts on, when one object's workpieces lead by
    `margin` and fit at least `workpiece_min_score` (`EmbeddedConfig.workpiece_test`)."""

    name = "workpiece"

    def decide(self, ev, sc):
        v = self.view(ev, sc)
        close = self.close_call(ev, sc, v)
        if close is None or ev.verb.bare is not None or not ev.verb.verb or sc.workpiece_fit is None:
            return None
        if not all(o in ev.verb.serving for o in close):
            return None
        best = sorted(((sc.workpiece_fit.get(o, 0.0), o) for o in close), reverse=True)
        if best[0][0] >= self.cfg.workpiece_min_score and best[0][0] - best[1][0] >= self.cfg.margin:
            w = best[0][1]
            return Decision(w, confidence=float(v.probs[v.ranked.index(w)]), ranked=v.ranked)
        return None


class CloseCall(_ScoreRule):
    """The top objects are within `margin` and nothing settles it: ask."""

    name = "close_call"

    def decide(self, ev, sc):
        v = self.view(ev, sc)
        close = self.close_call(ev, sc, v)
        if close is None:
            return None
        return Decision(v.ranked[0], ambiguous=True, candidates=tuple(close), ranked=v.ranked,
                        confidence=float(v.probs[0]), reason=f"the request fits several objects: {', '.join(close)}")


class VerbDoubt(_ScoreRule):
    """The request's verb opens use phrases of another close object ("grab this"): with
    the bonus for phrase verbs too, another object would win or close the gap, so ask."""

    name = "verb_doubt"

    def decide(self, ev, sc):
        if dict(sc.doubt) == dict(sc.scores):
            return None
        v = self.view(ev, sc)
        chosen = v.ranked[0]
        open_ids = ev.open_ids
        d_ranked = sorted(open_ids, key=lambda o: -sc.doubt[o][0])
        d_top = sc.doubt[d_ranked[0]][0]
        lift = {o: sc.doubt[o][0] - sc.scores[o][0] for o in open_ids}
        # only an object the phrase verb lifts more than the leader can bring doubt
        close = [o for o in d_ranked if d_top - sc.doubt[o][0] < self.cfg.margin and lift[o] > lift[chosen]]
        if d_ranked[0] == chosen and not close:
            return None
        cands = tuple(dict.fromkeys([chosen, *close]))
        return Decision(chosen, ambiguous=True, candidates=cands, ranked=v.ranked, confidence=float(v.probs[0]),
                        reason=f"the request's verb ({ev.verb.verb}) fits "
                               f"{', '.join(o for o in cands if o in ev.verb.serving)} "
                               f"and the rest fits {chosen}: {', '.join(cands)}")


class Leader(_ScoreRule):
    """The best-scoring object, with its softmax confidence. Always decides."""

    name = "leader"

    def decide(self, ev, sc):
        v = self.view(ev, sc)
        return Decision(v.ranked[0], confidence=float(v.probs[0]), ranked=v.ranked)


#: The table, in order. The first rule that decides wins.
RULES: tuple[type[_Rule], ...] = (
    NothingOpen, OneNamed, SeveralNamed, OneDescribed, DescriptionFitsSeveral, UnverifiableDescription,
    NamedAbsent, OtherThing, NoContent, BareActivity, NothingSpecific,
    VesselForInside, NothingFitsClearly, Workpiece, CloseCall, VerbDoubt, Leader,
)
RULE_NAMES: tuple[str, ...] = tuple(r.name for r in RULES)


def build_rules(lexicon: Lexicon, config, off: Sequence[str] = ()) -> tuple[_Rule, ...]:
    """The rule objects in table order, without those switched off (`leader` stays)."""
    unknown = sorted(set(off) - set(RULE_NAMES))
    if unknown:
        raise ValueError(f"rules_off: unknown rule(s) {', '.join(unknown)}; rules: {', '.join(RULE_NAMES)}")
    return tuple(r(lexicon, config) for r in RULES if r.name not in off or r is Leader)


def run_rules(rules: Sequence[_Rule], ev: RequestEvidence, sc: Scores) -> tuple[Decision, tuple[str, ...]]:
    """The first decision in table order, with its rule's name, and the names passed on the way."""
    passed: list[str] = []
    for rule in rules:
        d = rule.decide(ev, sc)
        if d is not None:
            return Decision(**{**d.__dict__, "rule": rule.name}), tuple(passed)
        passed.append(rule.name)
    raise RuntimeError("no rule decided (the table must end with `leader`)")
