"""Helpers for the tests of single decision rules: evidence from plain text, fixed scores."""
from __future__ import annotations

from pipeline.intent.evidence import RequestEvidence, analyse
from pipeline.intent.grounding import EmbeddedConfig
from pipeline.intent.lexicon import lexicon_for
from pipeline.intent.rules import RULES, Scores

__all__ = ["Scores", "evidence", "rule"]


def rule(name: str, **config):
    """The rule of the table called `name`, with the default thresholds (or `config`)."""
    cls = next(r for r in RULES if r.name == name)
    return cls(lexicon_for(), EmbeddedConfig(**config))


def evidence(said: str, scene: list[str], judge=None) -> RequestEvidence:
    """The model-free evidence of a request (no sentence model; `judge` for negated descriptions)."""
    return analyse(said, scene, lexicon_for(), fits_clearly=judge)
