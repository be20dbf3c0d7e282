"""Which part the receiving hand is predicted on: the intent's region, or the object alone.

The paper's hand predictor (Text2HOI) is conditioned on the structured intent, whose
usage clause names the part the human will hold. A condition without usage-region
awareness (A1, A3) takes that clause away from every stage that plans the grasp, the
hand predictor included: a predictor told only which object it is places the hand on
any part a hand can hold. `object` models that as a seeded draw, uniform over the
object's parts, so the hand lands on the part the participant wants about as often as
chance allows, and the avoidance cost then steers the gripper away from wherever the
hand was predicted.
"""
from __future__ import annotations

from typing import Literal, Sequence

import numpy as np

HandPrior = Literal["intent", "object"]
HAND_PRIORS: tuple[str, ...] = ("intent", "object")
_STREAM = 0x4A1D  # keeps this draw independent of the seed's other uses


def hand_region_for(prior: str, parts: Sequence[str], intent_region: str, seed: int) -> str:
    """The part the hand is predicted on: `intent_region` for `intent`, a seeded part for `object`."""
    if prior == "intent":
        return intent_region
    if prior != "object":
        raise ValueError(f"hand_prior: expected one of {', '.join(HAND_PRIORS)}, got {prior!r}")
    if not parts:
        raise ValueError("hand_prior 'object': the object has no parts")
    rng = np.random.default_rng([_STREAM, int(seed) & 0xFFFFFFFF])
    return str(parts[int(rng.integers(len(parts)))])


def default_hand_prior(region_awareness: bool) -> HandPrior:
    """The prior a condition uses unless its protocol says otherwise: it follows usage-region awareness."""
    return "intent" if region_awareness else "object"
