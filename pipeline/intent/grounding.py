"""Grounding: from a transcript and the objects on the table to an `Intent`.

`Grounder` is the interface; `EmbeddedGrounder` is the offline default. It reads the
catalogue's names, synonyms and uses (through `Lexicon`), cleans the request
(disfluencies, corrections, negation, receiving hand: `text.clean_request`), looks for
objects named outright, and otherwise compares the request with every use phrase of
the scene's objects by MiniLM sentence embeddings. When the evidence does not separate
two objects (scores within `margin`), nothing fits well (best score below
`min_score`), or the request names only an activity that several scene objects serve
("I want to cook" beside a pan and a spatula), the intent is flagged `ambiguous` with
the candidates, so the session runner asks instead of guessing.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Protocol, Sequence

import numpy as np

from pipeline.intent.descriptions import only_described
from pipeline.intent.embedding import Embedder, MiniLMEmbedder, PhraseBankCache, default_cache_dir
from pipeline.intent.evidence import (  # noqa: F401  (activity_only, request_content: public helpers)
    BEFORE_VERB,
    NEXT_ACTION,
    NO_WORKPIECE,
    RequestEvidence,
    activity_only,
    analyse,
    request_content,
    strip_generic_head,
)
from pipeline.intent.lexicon import Lexicon, lexicon_for, verb_stem
from pipeline.intent.records import Alternative, Intent, Side, Transcript, fill_template
from pipeline.intent.calibration import Calibration, features, load_calibration
from pipeline.intent.rules import Decision, Scores, build_rules, run_rules
from pipeline.errors import InputError


class Grounder(Protocol):
    """Anything that turns a request and a scene into an `Intent`."""

    name: str

    def ground(self, utterance: str, scene: Sequence[str], *, default_hand: Side = "right") -> Intent: ...


class SceneError(InputError):
    """A scene that names no object or objects the catalogue does not know."""


def check_scene(lexicon: Lexicon, scene: Sequence[str]) -> tuple[str, ...]:
    """Catalogue ids of the scene (display names and synonyms accepted), in order, unique."""
    if not scene:
        raise SceneError("scene: no objects given (expected catalogue ids, e.g. scissors,knife,mug)")
    out: list[str] = []
    unknown: list[str] = []
    for raw in scene:
        name = str(raw).strip()
        if not name:
            continue
        if name in lexicon.catalogue:
            oid = name
        else:
            spec = lexicon.catalogue.find(name)
            if spec is None:
                unknown.append(name)
                continue
            oid = spec.id
        if oid not in out:
            out.append(oid)
    if unknown:
        raise SceneError(
            f"scene: unknown object(s) {', '.join(repr(u) for u in unknown)}; "
            f"known: {', '.join(sorted(lexicon.catalogue.ids))}"
        )
    if not out:
        raise SceneError("scene: no objects given")
    return tuple(out)


#: What a request that names nothing specific looks like; if the request is closer to
#: these than to any object's phrase, nothing on the table fits clearly.
GENERIC_PHRASES = (
    "that", "this one", "the thing", "the object", "the tool", "the item", "the one", "something",
    "the other one", "the utensil", "the gadget", "it", "give me a hand", "help me with this",
)


@dataclass(frozen=True)
class EmbeddedConfig:
    """Decision thresholds of the embedded grounder (cosine similarities of unit vectors).

    Chosen on the odd-numbered half of `benchmarks/intent_requests.jsonl`; the benchmark
    reports the even half and a second held-out set separately (docs/intent.md).
    `verb_bonus` exists because MiniLM weighs nouns over verbs ("cook some vegetables"
    lands nearer the knife's "cut vegetables" than the pan's uses): the request's opening
    verb, when it is one of an object's catalogue use verbs, adds this much to that
    object's score. `phrase_verbs`: the verb that opens one of an object's use phrases
    ("grab" in the pliers' "grab this small part") is weaker evidence; it may make the
    grounder ask (when, with the bonus for it too, another object wins or the margin
    closes) but never changes its answer. `activity_test`: a request that names only an
    activity ("I want to cook", "something to fix this with") is ambiguous when two scene
    objects serve it, whatever their phrase similarities say. `cue_agreement`: when the
    top objects are within `margin`, the leader is taken anyway if the request's lexical
    cues all point at it and at no other close object: its opening verb is served (a use
    verb or use-phrase verb) by the leader alone among them, and its content words that
    occur in the close objects' names and phrases occur only in the leader's. At least
    one telling cue (not shared by all close objects) must exist; cues can only confirm
    the leader, never promote another object. A bare activity gets no such confirmation
    (its verb is its only cue, as for the verb bonus). `workpiece_test`: when the close
    objects all serve the request's opening verb ("cut my fringe": knife and scissors
    both cut), the verb says nothing and dominates the sentence embedding, so the rest
    of the request ("my fringe") is compared with the rest of each use phrase ("a
    haircut", "bread"); an object whose workpiece leads by `margin` and fits at least
    `workpiece_min_score` is taken. Phrases shared by several objects tie and so never
    decide.
    """

    margin: float = 0.10  # top two objects closer than this -> ambiguous
    min_score: float = 0.40  # best object below this -> nothing fits clearly -> ambiguous
    region_min_score: float = 0.5  # a use phrase must fit at least this well to set the region
    named_region_min_score: float = 0.6  # the same, for what is said besides a name
    temperature: float = 0.05  # softmax temperature turning scores into a confidence
    named_confidence: float = 0.97  # confidence when exactly one scene object is named
    unknown_name_min_score: float = 0.7  # a word the catalogue does not know is a name of the object whose name it fits this well
    verb_bonus: float = 0.2  # added to an object whose catalogue use verb opens the request
    phrase_verbs: bool = True  # the opening verbs of use phrases may make it ask, never decide
    activity_test: bool = True  # a bare activity served by several scene objects -> ambiguous
    cue_agreement: bool = True  # a close call is decided when every lexical cue points at the leader
    workpiece_test: bool = True  # a close call on a verb all close objects serve is decided by what it acts on
    workpiece_min_score: float = 0.5  # the winning workpiece must fit at least this well
    weak_fit_floor: float = 0.25  # a best fit below min_score but above this ...
    weak_fit_lead: float = 0.12  # ... that leads the next by this much is taken (0: never)
    rules_off: tuple[str, ...] = ()  # decision rules switched off by name (`rules.RULE_NAMES`)
    calibrated: bool = False  # answer or ask by the fitted model (`calibration`), not the rules' flag
    calibration_path: str | None = None  # its parameters (default: the shipped calibration.json)


class EmbeddedGrounder:
    """Offline default: catalogue lexicon + MiniLM embeddings, restricted to the scene."""

    name = "embedded"

    def __init__(
        self,
        lexicon: Lexicon | None = None,
        embedder: Embedder | None = None,
        config: EmbeddedConfig | None = None,
        cache_dir: "Path | str | None" = "default",
    ):
        """`cache_dir`: where phrase-bank embeddings are kept between runs ("default":
        `embedding.default_cache_dir()`; None: memory only)."""
        self.lexicon = lexicon or lexicon_for()
        self.embedder = embedder or MiniLMEmbedder()
        self.config = config or EmbeddedConfig()
        if cache_dir == "default":
            cache_dir = default_cache_dir()
        self._cache = PhraseBankCache(self.embedder, Path(cache_dir) if cache_dir else None)
        self._bank: np.ndarray | None = None
        self._workpieces: np.ndarray | None = None
        phrases = self.lexicon.phrases
        self._objects = np.array([p.object for p in phrases])
        self._is_name = np.array([p.use is None for p in phrases], dtype=bool)
        self._generic: np.ndarray | None = None
        self._index = {o: np.flatnonzero(self._objects == o) for o in self.lexicon.catalogue.ids}
        self._use_index = {o: np.flatnonzero((self._objects == o) & ~self._is_name) for o in self.lexicon.catalogue.ids}
        self._name_index = {o: np.flatnonzero((self._objects == o) & self._is_name) for o in self.lexicon.catalogue.ids}
        self._phrase_only_index = {
            o: np.array([j for j in idx if not phrases[j].situation], dtype=int) for o, idx in self._use_index.items()}
        owners: dict[str, set[str]] = {}
        for p in phrases:
            owners.setdefault(p.text, set()).add(p.object)
        # an object's own phrases: not written for several objects (shared uses)
        self._own_index = {o: np.array([j for j in idx if len(owners[phrases[j].text]) == 1], dtype=int)
                           for o, idx in self._index.items()}
        self.rules = build_rules(self.lexicon, self.config, self.config.rules_off)
        self.calibration = load_calibration(self.config.calibration_path) if self.config.calibrated else None

    def warm_up(self) -> float:
        """Load the model and embed the phrase bank now; returns the seconds it took."""
        t0 = time.perf_counter()
        self._phrase_vectors()
        self.embedder.encode(["warm up"])
        return time.perf_counter() - t0

    def _phrase_vectors(self) -> np.ndarray:
        if self._bank is None:
            self._bank = self._cache.get([p.text for p in self.lexicon.phrases])
            self._generic = self._cache.get(list(GENERIC_PHRASES))
            texts = [p.workpiece if set(p.workpiece.split()) - NO_WORKPIECE else "" for p in self.lexicon.phrases]
            todo = sorted({t for t in texts if t})
            vecs = dict(zip(todo, self._cache.get(todo))) if todo else {}
            zero = np.zeros(self._bank.shape[1], dtype=self._bank.dtype)
            self._workpieces = np.stack([vecs.get(t, zero) for t in texts])
        return self._bank

    # ------------------------------------------------------------------ scoring

    def _sims(self, texts: Sequence[str]) -> tuple[tuple[np.ndarray | None, ...], float | None, dict[str, np.ndarray]]:
        """Cosines of each text with every phrase of the bank, the best cosine of the
        evidence with the generic phrases, and the texts' vectors.

        All texts are embedded in one batch (a request costs one model call).
        """
        bank = self._phrase_vectors()
        todo = [t for t in dict.fromkeys(texts) if t]
        if not todo:
            return tuple(None for _ in texts), None, {}
        vecs = dict(zip(todo, self.embedder.encode(todo)))
        out = tuple((bank @ vecs[t]) if t else None for t in texts)
        # what is left after "the tool for ..." is the evidence; with nothing left, the whole request
        probe = texts[1] if len(texts) > 1 and texts[1] else texts[0]
        generic = float((self._generic @ vecs[probe]).max()) if probe else None
        return out, generic, vecs

    def _scores(self, sims: np.ndarray | None, objects: Sequence[str]) -> dict[str, tuple[float, int]]:
        """Per object: best cosine over its phrases and the index of that phrase."""
        if sims is None:
            return {o: (0.0, -1) for o in objects}
        out = {}
        for o in objects:  # a scene holds a handful of objects; each index array is precomputed
            idx = self._index[o]
            j = idx[int(np.argmax(sims[idx]))]
            out[o] = (float(sims[j]), int(j))
        return out

    def _fits_clearly(self, text: str, objects: Sequence[str]) -> list[str]:
        """The one object whose phrases fit `text` clearly best (a negated description the
        lexicon cannot settle: "not the one you hammer with"); [] when none does."""
        (sims,), _, _ = self._sims([text])
        scores = sorted(((v[0], o) for o, v in self._scores(sims, objects).items()), reverse=True)
        top, second = scores[0][0], (scores[1][0] if len(scores) > 1 else 0.0)
        if top >= self.config.min_score and top - second >= self.config.margin:
            return [scores[0][1]]
        return []

    def analyse(self, utterance: str, scene: Sequence[str], *, default_hand: Side = "right") -> RequestEvidence:
        """The model-free evidence of a request (scene checked against the catalogue)."""
        cfg = self.config
        return analyse(utterance, check_scene(self.lexicon, scene), self.lexicon, default_hand=default_hand,
                       fits_clearly=self._fits_clearly, phrase_verbs=cfg.phrase_verbs,
                       activity_test=cfg.activity_test, workpiece_test=cfg.workpiece_test)

    def score(self, ev: RequestEvidence) -> tuple[Scores, np.ndarray | None]:
        """The sentence model's scores for the evidence (one batch), and the similarities
        of the residual (what is said besides the names) with every phrase."""
        cfg = self.config
        v = ev.verb
        # a word the catalogue does not know ("the snips") is compared, alone, with the objects' names
        unknown = f"the {ev.description.other_thing}" if ev.description.unknown else ""
        (full, core_sims, res_sims, _, unknown_sims), generic, vectors = self._sims(
            [ev.content, v.core, ev.residual, v.workpiece, unknown])
        sims = core_sims if core_sims is not None else full
        open_ids = list(ev.open_ids)
        scores = self._scores(sims, open_ids)
        # a request that is only an activity has no noun for the verb to outweigh: the
        # catalogue's serving relation decides it (rule bare_activity), not a bonus
        doubt = dict(scores)  # with the bonus for phrase verbs too: may only make it ask
        if cfg.verb_bonus and v.bare is None:
            for o in v.serving:
                s_o, j_o = scores[o]
                doubt[o] = (s_o + cfg.verb_bonus, j_o)
                if o in v.use_verb:
                    scores[o] = doubt[o]
        ranked = tuple(sorted(open_ids, key=lambda o: -scores[o][0]))
        wvec = vectors.get(v.workpiece) if v.workpiece else None
        fit = None
        if wvec is not None:
            self._phrase_vectors()
            wsims = self._workpieces @ wvec
            fit = {o: (float(wsims[self._use_index[o]].max()) if self._use_index[o].size else 0.0) for o in open_ids}
        own_best = {o: (float(sims[self._own_index[o]].max()) if sims is not None and self._own_index[o].size else None)
                    for o in open_ids}
        besides = self._scores(res_sims, ev.named) if len(ev.named) > 1 else {}
        name_fit = ({o: float(unknown_sims[self._name_index[o]].max()) for o in open_ids if self._name_index[o].size}
                    if unknown_sims is not None else {})
        return Scores(scores=scores, doubt=doubt, ranked=ranked, generic=generic, besides=besides,
                      workpiece_fit=fit, own_best=own_best, name_fit=name_fit), res_sims

    def _regions(self, obj: str, phrase_index: int, score: float, ev: RequestEvidence) -> tuple[str, str, str | None]:
        """(human, robot, use) for an object: a stated part, else the matched use, else defaults."""
        spec = self.lexicon.spec(obj)
        stated = ev.held_parts.get(obj)
        if stated is not None:
            return stated, spec.robot_part_for(stated), None
        if phrase_index >= 0 and score >= self.config.region_min_score:
            p = self.lexicon.phrases[phrase_index]
            if p.use is not None:
                return p.human_part, p.robot_part, p.use
        h, r = spec.default_regions()
        return h, r, None

    def _use_scores(self, sims: np.ndarray | None, obj: str, situations: bool = True) -> tuple[float, int]:
        """Best use phrase of one object (for the region when the object was named: then
        without the situations, which describe the need rather than what is done with it)."""
        idx = self._use_index[obj] if situations else self._phrase_only_index[obj]
        if sims is None or idx.size == 0:
            return 0.0, -1
        k = int(np.argmax(sims[idx]))
        return float(sims[idx[k]]), int(idx[k])

    def _use_by_verb(self, obj: str, said: str) -> int:
        """A use of a named object picked by the verb said with the name ("sync the
        controller": "sync" opens one of its pairing phrases), when all such uses agree on
        the part the human holds; the index of one of their phrases, else -1."""
        words = [w for w in said.split() if w != "re"]  # "re-sync" -> "sync"
        for i, w in enumerate(words):  # the first verb said that opens one of its uses ("... need to re-sync it")
            if i and words[i - 1] not in BEFORE_VERB:
                continue
            v = verb_stem(w)
            hits = [j for j in self._phrase_only_index[obj]
                    if (p := self.lexicon.phrases[j]).use is not None
                    and (verb_stem(p.use) == v or verb_stem(p.text.split()[0]) == v)]
            if hits:
                parts = {self.lexicon.phrases[j].human_part for j in hits}
                return hits[0] if len(parts) == 1 else -1
        return -1

    def _choice_regions(self, chosen: str, ev: RequestEvidence, sc: Scores,
                        res_sims: np.ndarray | None) -> tuple[str, str, str | None]:
        """(human, robot, use) of the chosen object: for a named one from what is said
        besides the name (or the verb said with it), for a description by parts the
        defaults, otherwise from the use phrase that matched."""
        if chosen in ev.named:
            s_use, j = self._use_scores(res_sims, chosen, situations=False)
            if s_use < self.config.named_region_min_score:
                j = self._use_by_verb(chosen, ev.residual)
                s_use = 1.0 if j >= 0 else s_use
            first = self._first_use(chosen, ev.residual, ev)
            return first or self._regions(chosen, j, s_use, ev)
        s, j = sc.scores[chosen]
        if chosen in ev.described and only_described(ev.content):
            j = -1  # a description of the thing says nothing about its use
        return self._first_use(chosen, ev.content, ev) or self._regions(chosen, j, s, ev)

    def _first_use(self, chosen: str, text: str, ev: RequestEvidence) -> tuple[str, str, str | None] | None:
        """The regions of the first of several actions ("twist the cap off and fill it up":
        the cap comes off first, so the bottle is taken by the neck), when the object's
        uses are held by different parts and the first action fits one of them; else None."""
        if len({u.human_part for u in self.lexicon.spec(chosen).uses}) < 2:
            return None
        clauses = NEXT_ACTION.split(text, maxsplit=1)
        if len(clauses) < 2 or len(clauses[0].split()) < 2:
            return None
        (sims,), _, _ = self._sims([clauses[0]])
        score, j = self._use_scores(sims, chosen)
        if score < self.config.named_region_min_score:
            return None
        return self._regions(chosen, j, score, ev)

    # ---------------------------------------------------------------- grounding
    def decide(self, ev: RequestEvidence, sc: Scores) -> tuple[Decision, Decision, tuple[str, ...]]:
        """The first rule of the table that decides, and the rules passed before it; with
        `calibrated`, the fitted model then says whether to answer with its best guess.
        Returns (final decision, the rules' decision, rules passed)."""
        rules_d, passed = run_rules(self.rules, ev, sc)
        d = rules_d
        if self.calibration is not None:
            d = calibrated_decision(self.calibration, ev, sc, rules_d, self.config.margin)
        return d, rules_d, passed

    def ground(self, utterance: str, scene: Sequence[str], *, default_hand: Side = "right") -> Intent:
        return self.ground_detailed(utterance, scene, default_hand=default_hand)[0]

    def ground_detailed(self, utterance: str, scene: Sequence[str], *, default_hand: Side = "right"
                        ) -> tuple[Intent, RequestEvidence, Scores, Decision]:
        """`ground`, also returning the evidence, the scores and the rules' own decision
        (for fitting the calibrated decision: `benchmarks/calibrate_intent.py`)."""
        t0 = time.perf_counter()
        ev = self.analyse(utterance, scene, default_hand=default_hand)
        sc, res_sims = self.score(ev)
        d, rules_d, passed = self.decide(ev, sc)
        ranked = list(d.ranked if d.ranked is not None else sc.ranked)
        chosen = d.object
        if chosen is not None:
            human, robot, use = self._choice_regions(chosen, ev, sc, res_sims)
            template = fill_template(self.lexicon.display(chosen), robot, human)
        else:
            human = robot = use = None
            template = ""
        order = [chosen] + [o for o in ranked if o != chosen] if ev.named and not d.ambiguous else ranked
        alternatives = []
        for o in order:
            s, j = sc.scores[o]
            h, _, u = self._regions(o, j, s, ev)
            alternatives.append(Alternative(o, h, round(s, 4), u))
        return Intent(
            utterance=utterance,
            object=chosen,
            human_region=human,
            robot_region=robot,
            hand=ev.hand,  # type: ignore[arg-type]
            template=template,
            confidence=round(float(d.confidence), 4),
            alternatives=tuple(alternatives),
            ambiguous=d.ambiguous,
            candidates=tuple(d.candidates),
            use=use,
            hand_stated=ev.hand_stated,
            excluded=tuple(ev.excluded),
            scene=ev.scene,
            reason=d.reason,
            backend=self.name,
            elapsed_ms=round((time.perf_counter() - t0) * 1000.0, 3),
            decided_by=d.rule,
            trace=trace_of(ev, sc, passed, d),
        ), ev, sc, rules_d


def calibrated_decision(cal: Calibration, ev: RequestEvidence, sc: Scores, d: Decision, margin: float) -> Decision:
    """The rules' best guess answered when the model's probability that it is what was
    wanted reaches the threshold, else asked about (with the objects near it). A rule
    that found nothing to answer with (no object), or one the model was not fitted for
    (`Calibration.rules`), stands. The probability becomes the
    confidence; `rule` is "calibrated" when the model overturned the rules' flag."""
    if d.object is None or d.rule not in cal.rules:
        return d
    p = cal.probability(features(ev, sc, d))
    answer = p >= cal.threshold
    note = f"{d.rule}; calibrated p={p:.2f} (threshold {cal.threshold:.2f})"
    if answer and d.ambiguous:
        return replace(d, ambiguous=False, candidates=(), reason="", confidence=p, rule="calibrated",
                       note=note + f": answered, the rules would ask ({d.reason})")
    if not answer and not d.ambiguous:
        ranked = list(d.ranked if d.ranked is not None else sc.ranked)
        top = sc.scores[d.object][0] if d.object in sc.scores else 0.0
        near = [o for o in ranked if o != d.object and sc.scores[o][0] >= top - 2 * margin]
        cands = (d.object, *(near or ranked[1:2])) if len(ranked) > 1 else ()
        return replace(d, ambiguous=True, candidates=tuple(cands), confidence=p, rule="calibrated",
                       reason=f"not sure enough it is the {d.object} (p={p:.2f} < {cal.threshold:.2f})",
                       note=note + ": asked, the rules would answer")
    return replace(d, confidence=p, note=note)


def trace_of(ev: RequestEvidence, sc: Scores, passed: Sequence[str], d: Decision | None = None) -> tuple[str, ...]:
    """A short account of the evidence the decision rested on, for the session log."""
    out = []
    if ev.clean.corrected:
        out.append(f"corrected: {' | '.join(ev.clean.corrected)}")
    if ev.excluded:
        out.append(f"excluded: {', '.join(ev.excluded)}")
    if ev.named:
        out.append(f"named: {', '.join(ev.named)}")
    if ev.described:
        out.append(f"described: {', '.join(ev.described)}")
    if ev.verb.verb:
        out.append(f"verb: {ev.verb.verb}" + (f" (served by {', '.join(ev.verb.serving)})" if ev.verb.serving else ""))
    if sc.ranked:
        out.append("scores: " + ", ".join(f"{o} {sc.scores[o][0]:.2f}" for o in sc.ranked[:3]))
    if passed and passed[-1] in _SCORE_RULES:
        out.append(f"passed: {', '.join(p for p in passed if p in _SCORE_RULES)}")
    if d is not None and d.note:
        out.append(d.note)
    return tuple(out)


#: Score rules worth naming in a trace when passed (the lexical ones are implied by the evidence).
_SCORE_RULES = frozenset("vessel_for_inside nothing_fits_clearly workpiece close_call verb_doubt".split())


def with_transcript(intent: Intent, transcript: Transcript) -> Intent:
    """The same intent, recording the transcript it was grounded from."""
    return replace(intent, transcript=transcript)
