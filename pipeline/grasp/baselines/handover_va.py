"""handover-va: grasp inside the object's functional (robot) part taken from static part labels,
centred on it, and present the handle towards the receiver.

Re-implementation of the idea of Lehotsky et al., robot-to-human handovers optimised with
vision-based affordance information (Intent-Handover, Sec. II: ref. lehotsky2023optimizing,
"target large stable regions identified by AffNet-DR ... but rely on static labels
predefined per object"; the Handover-VA row of the R2HandoverSim benchmark, Table I: regions
from AffNet-DR, "ICP within functional regions", placement opposite the palm centre,
orientation "utility axis presents handle"). AffNet-DR's segmentation is replaced by the
catalogue's static labels: the object's default robot part is the functional region and its
default human part the handle, whatever the request says.

1. Valid: the paper's feasibility, the approach point on the functional part and no finger
   touching another part (`outside_functional_region`).
2. Choice: the valid candidate whose tool point is closest to the centroid of the
   functional part's surface (the middle of the large region); ties to the earlier one.
3. Delivery: `pipeline.delivery.present.handle_towards_receiver` turns the object so its
   functional-part -> handle axis points at the receiver (see there).
"""
from __future__ import annotations

import time

import numpy as np

from pipeline.grasp.baselines.common import (
    REJECT_OUTSIDE_FUNCTIONAL,
    BaselineSelection,
    feasibility,
    select_by_score,
)
from pipeline.grasp.candidates import CandidateSet
from pipeline.grasp.select import SelectionOptions
from pipeline.records import HandPose

NAME = "handover-va"


def part_centroid(cands: CandidateSet, part: str) -> np.ndarray:
    """Centroid (3,) of the surface samples of one part (object frame, metres)."""
    g = cands.geometry
    if part not in g.region_names:
        raise ValueError(f"part: unknown part {part!r} of {g.object_id}; parts are {', '.join(g.region_names)}")
    mask = g.sample_regions[:, g.region_names.index(part)]
    if not mask.any():
        raise ValueError(f"{g.object_id}: part {part!r} has no surface")
    return np.asarray(g.samples, float)[mask].mean(axis=0)


def select_handover_va(
    cands: CandidateSet,
    hand: HandPose,
    human_region: tuple[str, ...],
    functional_part: str,
    options: SelectionOptions = SelectionOptions(),
) -> BaselineSelection:
    """handover-va's choice: inside the static `functional_part`, nearest its centre."""
    t0 = time.perf_counter()
    m = cands.metrics
    base = feasibility(cands.grasps, m, hand, human_region, options)
    if functional_part not in m.labels or functional_part not in m.region_names:
        raise ValueError(f"functional_part: unknown part {functional_part!r} of {cands.grasps.object_id}; "
                         f"parts are {', '.join(m.region_names)}")
    on_part = m.ray_hit & (m.part_hit == m.labels.index(functional_part))
    others = [i for i, r in enumerate(m.region_names) if r != functional_part]
    fingers_elsewhere = m.finger_regions[:, others].any(axis=1) if others else np.zeros(len(m), bool)
    outside = ~on_part | fingers_elsewhere
    centre = part_centroid(cands, functional_part)
    score = np.linalg.norm(cands.grasps.T[:, :3, 3] - centre, axis=1)
    return select_by_score(
        cands.grasps, m, hand, human_region, base, {REJECT_OUTSIDE_FUNCTIONAL: outside}, score,
        method=NAME, score_name="distance to the functional part's centre (m)", options=options, t0=t0,
        timings_ms=cands.timings_ms,
    )
