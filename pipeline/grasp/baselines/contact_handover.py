"""contact-handover: keep the gripper away from where the receiving hand will touch the object,
and take the grasp of least hand-collision cost.

Re-implementation of the idea of Wang et al., ContactHandover: contact-guided robot-to-human
object handover (Intent-Handover, Sec. II: ref. wang2024contacthandover, "reranks candidate
grasps via a hand-object contact map to avoid unintended hand contact, but does not consider
which region the user needs for the intended task"; the Contact-Handover row of the
R2HandoverSim benchmark, Table I: contacts from a 3D VoxNet, Contact-GraspNet grasps with
DBSCAN and hand-collision filtering, placement 15 cm above the palm centre, orientation of
minimum collision cost). Their contact map is learnt from demonstrations and does not depend
on the request; here it is the surface of the object's default human part (the catalogue's
static label), and the receiving hand is predicted on that part.

Per candidate g and contact point m (at most `MAX_CONTACT_POINTS`, an even stride through the
part's surface samples), d_m(g) is the distance from m to the gripper's collision boxes (both
fingers closed to the grasp width, linkage, body; `pipeline.gripper`). A candidate closer than
`CONTACT_CLEARANCE_M` to any contact is filtered out (`near_hand_contact`); among the rest the
least hand-collision cost H(g) = mean_m exp(-d_m(g)^2 / (2 sigma^2)), sigma =
`CONTACT_SIGMA_M`, wins, ties to the earlier candidate. The contact map does not depend on the
receiver, so H and the filter are computed once per candidate set and kept.
"""
from __future__ import annotations

import time
from collections import OrderedDict

import numpy as np

from pipeline.gripper import GripperModel
from pipeline.grasp.baselines.common import (
    REJECT_NEAR_HAND_CONTACT,
    BaselineSelection,
    feasibility,
    point_box_distances,
    select_by_score,
)
from pipeline.grasp.candidates import CandidateSet
from pipeline.grasp.select import SelectionOptions
from pipeline.records import HandPose

NAME = "contact-handover"
#: Contact points per object (an even stride through the part's surface samples).
MAX_CONTACT_POINTS = 400
#: A gripper box closer than this to a predicted contact would touch the receiving hand.
CONTACT_CLEARANCE_M = 0.01
#: Length scale of the contact penalty.
CONTACT_SIGMA_M = 0.03
_CACHE: OrderedDict = OrderedDict()
_CACHE_SIZE = 64


def contact_points(cands: CandidateSet, contact_part: str) -> np.ndarray:
    """The predicted hand contacts (K, 3), object frame: the static contact part's surface."""
    g = cands.geometry
    if contact_part not in g.region_names:
        raise ValueError(f"contact_part: unknown part {contact_part!r} of {g.object_id}; "
                         f"parts are {', '.join(g.region_names)}")
    pts = np.asarray(g.samples, float)[g.sample_regions[:, g.region_names.index(contact_part)]]
    if not len(pts):
        raise ValueError(f"{g.object_id}: part {contact_part!r} has no surface")
    step = int(np.ceil(len(pts) / MAX_CONTACT_POINTS))
    return pts[::step]


def gripper_boxes(width: np.ndarray, gripper: GripperModel) -> tuple[np.ndarray, np.ndarray]:
    """Centres and full extents (N, 4, 3) of fingers, linkage and body, closed to each `width`."""
    opening = np.clip(np.nan_to_num(np.asarray(width, float), nan=gripper.max_opening_m,
                                    posinf=gripper.max_opening_m), 0.0, gripper.max_opening_m)
    n = len(opening)
    left, right = gripper.finger_boxes(0.0)
    linkage, body = gripper.body_boxes()
    centers = np.zeros((n, 4, 3))
    extents = np.zeros((n, 4, 3))
    y = opening / 2 + gripper.finger_thickness_m / 2
    centers[:, 0] = np.column_stack([np.zeros(n), y, np.full(n, left.center[2])])
    centers[:, 1] = np.column_stack([np.zeros(n), -y, np.full(n, right.center[2])])
    extents[:, 0], extents[:, 1] = left.extents, right.extents
    centers[:, 2], extents[:, 2] = linkage.center, linkage.extents
    centers[:, 3], extents[:, 3] = body.center, body.extents
    return centers, extents


def contact_distances(cands: CandidateSet, contact_part: str, width: np.ndarray) -> np.ndarray:
    """d_m(g): (N, K) distance from every contact point to every candidate's gripper (metres)."""
    pts = contact_points(cands, contact_part)
    centers, extents = gripper_boxes(width, cands.gripper)
    out = np.empty((len(cands.grasps), len(pts)))
    for s in range(0, len(out), 100):  # bounded memory: 100 poses x 4 boxes x K points at a time
        d = point_box_distances(pts, cands.grasps.T[s:s + 100], centers[s:s + 100], extents[s:s + 100])
        out[s:s + 100] = d.min(axis=1)
    return out


def hand_collision_cost(d: np.ndarray) -> np.ndarray:
    """H(g) = mean_m exp(-d_m^2 / (2 sigma^2)) for distances `d (N, K)`."""
    return np.exp(-(d ** 2) / (2 * CONTACT_SIGMA_M ** 2)).mean(axis=1)


def _cost_and_filter(cands: CandidateSet, contact_part: str, width: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    key = (cands.grasps.object_id, cands.geometry.geometry_hash, hash(cands.grasps.ids), contact_part,
           cands.gripper, np.asarray(width, float).tobytes())
    hit = _CACHE.get(key)
    if hit is None:
        d = contact_distances(cands, contact_part, width)
        hit = (hand_collision_cost(d), d.min(axis=1) < CONTACT_CLEARANCE_M)
        _CACHE[key] = hit
        if len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    else:
        _CACHE.move_to_end(key)
    return hit


def select_contact_handover(
    cands: CandidateSet,
    hand: HandPose,
    human_region: tuple[str, ...],
    contact_part: str,
    options: SelectionOptions = SelectionOptions(),
) -> BaselineSelection:
    """contact-handover's choice: off the static contacts, least hand-collision cost."""
    t0 = time.perf_counter()
    base = feasibility(cands.grasps, cands.metrics, hand, human_region, options)
    cost, near = _cost_and_filter(cands, contact_part, base.width)
    return select_by_score(
        cands.grasps, cands.metrics, hand, human_region, base, {REJECT_NEAR_HAND_CONTACT: near}, cost,
        method=NAME, score_name="hand-collision cost H(g)", options=options, t0=t0, timings_ms=cands.timings_ms,
    )
