"""fc-handover: grasp on the far side of the object from the receiving hand, approaching it
head-on (180 deg from the hand's wrist -> middle-finger direction), with no usage regions.

Re-implementation of the idea of Meng et al., "fast and comfortable" robot-to-human handover
(Intent-Handover, Sec. II: refs. meng2022fast and meng2024fast; the FC-Handover row of the
R2HandoverSim benchmark, Table I: human pose from GANHand, "GraspIt! opposite hand", orientation
"180 degrees opposite wrist-middle-finger direction"). Their hand comes from GANHand, which
sees the object's shape and nothing of its use; here the geometric hand predictor is given
the whole object as its region (no usage region), and the candidates are this project's.

1. The hand: `DEFAULT_PREDICTOR` on all of the object's parts (shape only).
2. The side: the plane through the centroid of the object's surface, normal to the hand's
   direction v_h, splits the object; a grasp whose tool point lies on the hand's side,
   `(p_g - c) . v_h <= 0`, is rejected (`on_hand_side`).
3. The orientation: among the remaining feasible candidates, the one whose approach axis is
   closest to -v_h (least cos(v_g, v_h)) wins; ties go to the earlier candidate.
"""
from __future__ import annotations

import time

import numpy as np

from pipeline.grasp.baselines.common import REJECT_ON_HAND_SIDE, BaselineSelection, feasibility, select_by_score
from pipeline.grasp.candidates import CandidateSet
from pipeline.grasp.select import SelectionOptions
from pipeline.hand.predictor import DEFAULT_PREDICTOR, HandPredictor
from pipeline.records import HandPose, Side

NAME = "fc-handover"


def fc_hand(cands: CandidateSet, side: Side, predictor: HandPredictor = DEFAULT_PREDICTOR) -> HandPose:
    """The receiving hand predicted from the object's shape alone (every part is the region)."""
    return predictor.predict(cands.geometry, tuple(cands.geometry.region_names), side).pose


def side_split(cands: CandidateSet, hand: HandPose) -> tuple[np.ndarray, np.ndarray]:
    """`(c, v_h)`: the dividing plane's point (surface centroid) and normal (unit hand direction)."""
    c = np.asarray(cands.geometry.samples, float).mean(axis=0)
    v = np.asarray(hand.direction, float)
    return c, v / np.linalg.norm(v)


def select_fc_handover(
    cands: CandidateSet,
    hand: HandPose,
    human_region: tuple[str, ...],
    options: SelectionOptions = SelectionOptions(),
) -> BaselineSelection:
    """fc-handover's choice among `cands` for `hand`; `human_region` is recorded, never used to choose."""
    t0 = time.perf_counter()
    base = feasibility(cands.grasps, cands.metrics, hand, human_region, options)
    c, v_h = side_split(cands, hand)
    T = cands.grasps.T
    on_hand_side = (T[:, :3, 3] - c) @ v_h <= 0.0
    return select_by_score(
        cands.grasps, cands.metrics, hand, human_region, base, {REJECT_ON_HAND_SIDE: on_hand_side},
        base.cosine, method=NAME, score_name="cos(v_g, v_h)", options=options, t0=t0,
        timings_ms=cands.timings_ms,
    )
