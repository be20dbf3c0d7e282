"""The phrase bank: how participants ask for things, combined with the catalogue's words.

Carrier phrases ("can you pass me", "I want to") are crossed with the catalogue's
names, synonyms and use phrases and with the receiving-hand phrases. The result
constrains speech recognition: a JSGF grammar (`jsgf`), a regular expression that
says whether a hypothesis is a complete request (`matches`), and sentences to train
an n-gram language model (`sentences`).
"""
from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from functools import cached_property
from typing import Callable, Iterable

from pipeline.intent.lexicon import Lexicon

OBJECT_CARRIERS = (
    "i want", "i need", "i'd like", "i would like", "give me", "pass me", "hand me", "bring me",
    "can you pass me", "can you give me", "can you hand me", "could you pass me", "could you give me",
    "can i have", "could i have", "may i have", "can i get", "i'll take", "please pass me", "pass",
)
USE_CARRIERS = (
    "i want to", "i need to", "i'd like to", "i would like to", "i have to", "i'm going to",
    "i need something to", "give me something to", "something to", "let me",
)
DETERMINERS = ("the", "a", "my", "that")
HAND_PHRASES = (
    "to my left hand", "to my right hand", "in my left hand", "in my right hand",
    "left hand", "right hand", "my left hand", "my right hand",
)
FILLER_WORDS = ("um", "uh")
POLITE = ("please",)


@dataclass(frozen=True)
class PhraseBank:
    """Object names and use phrases that every request grammar is built from."""

    names: tuple[str, ...]
    uses: tuple[str, ...]
    object_carriers: tuple[str, ...] = OBJECT_CARRIERS
    use_carriers: tuple[str, ...] = USE_CARRIERS
    hands: tuple[str, ...] = HAND_PHRASES

    @classmethod
    def from_lexicon(cls, lexicon: Lexicon, known: Callable[[str], bool] | None = None) -> "PhraseBank":
        """Phrases of the catalogue; with `known`, drop phrases holding a word the recogniser lacks."""
        names = sorted({n for ns in lexicon.names.values() for n in ns})
        uses = sorted({p.text for p in lexicon.phrases if p.use is not None and not p.situation})
        bank = cls(tuple(names), tuple(uses))
        return bank.restricted(known) if known else bank

    @classmethod
    def for_scene(cls, lexicon: Lexicon, scene: Iterable[str],
                  known: Callable[[str], bool] | None = None) -> "PhraseBank":
        """Phrases for one table: every name and use phrase of the objects on it, and only
        the plain names of the others (so "the hammer" can still be heard, and answered
        with "not on the table", without their synonyms and uses widening the search)."""
        on_table = set(scene)
        names: set[str] = set()
        for oid, ns in lexicon.names.items():
            if oid in on_table:
                names.update(ns)
            else:
                spec = lexicon.catalogue[oid]
                names.update(n for n in ns if n in {oid.replace("_", " "), spec.name.lower()})
        uses = sorted({p.text for p in lexicon.phrases if p.use is not None and not p.situation and p.object in on_table})
        bank = cls(tuple(sorted(names)), tuple(uses))
        return bank.restricted(known) if known else bank

    def restricted(self, known: Callable[[str], bool]) -> "PhraseBank":
        def keep(phrases: Iterable[str]) -> tuple[str, ...]:
            return tuple(p for p in phrases if all(known(w) for w in p.split()))

        return PhraseBank(
            keep(self.names), keep(self.uses), keep(self.object_carriers), keep(self.use_carriers),
            keep(self.hands),
        )

    def words(self) -> set[str]:
        every = (*self.names, *self.uses, *self.object_carriers, *self.use_carriers, *self.hands,
                 *DETERMINERS, *POLITE)
        return {w for p in every for w in p.split()}

    # ---------------------------------------------------------------- grammar
    def jsgf(self, name: str = "request") -> str:
        """A JSGF grammar: [carrier] (object | use) [hand] [please], hand phrase also first."""
        def alt(items: Iterable[str]) -> str:
            return " | ".join(sorted(set(items)))

        return "\n".join([
            "#JSGF V1.0;",
            f"grammar {name};",
            f"public <{name}> = [<hand>] ( [<ocarrier>] <object> | [<ucarrier>] <use> ) [<hand>] [please];",
            f"<ocarrier> = {alt(self.object_carriers)};",
            f"<ucarrier> = {alt(self.use_carriers)};",
            f"<object> = [{alt(DETERMINERS)}] ( {alt(self.names)} );",
            f"<use> = {alt(self.uses)};",
            f"<hand> = {alt(self.hands)};",
            "",
        ])

    @cached_property
    def pattern(self) -> re.Pattern[str]:
        """A regular expression accepting exactly the grammar's sentences."""
        def alt(items: Iterable[str]) -> str:
            return "(?:" + "|".join(re.escape(i) for i in sorted(set(items), key=len, reverse=True)) + ")"

        hand = alt(self.hands)
        obj = f"(?:{alt(DETERMINERS)} )?{alt(self.names)}"
        body = f"(?:(?:{alt(self.object_carriers)} )?{obj}|(?:{alt(self.use_carriers)} )?{alt(self.uses)})"
        return re.compile(f"^(?:{hand} )?{body}(?: {hand})?(?: please)?$")

    def matches(self, hypothesis: str) -> bool:
        """Whether a recogniser hypothesis is a complete request of the grammar."""
        return bool(self.pattern.match(hypothesis.strip()))

    def sentences(self) -> list[str]:
        """Training sentences for an n-gram model: every carrier with every name and use."""
        out: list[str] = []
        for c, d, n in itertools.product(("",) + self.object_carriers, ("the", "a"), self.names):
            out.append(f"{c} {d} {n}".strip())
        for c, u in itertools.product(("",) + self.use_carriers, self.uses):
            out.append(f"{c} {u}".strip())
        for h, n in itertools.product(self.hands, self.names):
            out.append(f"pass me the {n} {h}")
            out.append(f"{h} the {n} please")
        for h, u in itertools.product(self.hands[:2], self.uses):
            out.append(f"i want to {u} {h}")
        out.extend(f"{n} please" for n in self.names)
        return out
