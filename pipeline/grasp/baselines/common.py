"""What the baselines share: the paper's feasibility checks, their own rejection columns,
the choice by a per-candidate score, and the Selection record built once at the end.

Every baseline starts from the same feasibility as the paper's method (the approach ray
hits the object, the width fits the opening, something lies between the pads), computed by
`pipeline.grasp.select.choose` with both of the paper's criteria off, so the baselines
differ from the paper's method only in what they add. The per-candidate metrics recorded
(`in_human_region`, the avoidance cost A(g)) are the paper's, against the trial's own
usage region and hand, so every method's record reads the same way.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from pipeline.grasp.metrics import GeometricMetrics
from pipeline.grasp.records import REJECTION_REASONS, STATUS_NO_FEASIBLE, STATUS_SELECTED, GraspSet, Selection
from pipeline.grasp.select import SelectionArrays, SelectionOptions, _records, choose
from pipeline.records import Constraints, HandPose

#: The grasp is on the receiving hand's side of the object (fc-handover).
REJECT_ON_HAND_SIDE = "on_hand_side"
#: The approach point or a finger lies outside the static functional (robot) part (handover-va).
REJECT_OUTSIDE_FUNCTIONAL = "outside_functional_region"
#: The gripper comes closer than the contact clearance to a predicted hand contact (contact-handover).
REJECT_NEAR_HAND_CONTACT = "near_hand_contact"
BASELINE_REASONS: tuple[str, ...] = (REJECT_ON_HAND_SIDE, REJECT_OUTSIDE_FUNCTIONAL, REJECT_NEAR_HAND_CONTACT)
ALL_REASONS: tuple[str, ...] = REJECTION_REASONS + BASELINE_REASONS

_FEASIBILITY_ONLY = Constraints(region_awareness=False, collision_avoidance=False, reachability=False)


@dataclass(frozen=True, eq=False)
class BaselineSelection:
    """A baseline's Selection and its own score per candidate (lower is better; NaN where unused)."""

    selection: Selection
    score: np.ndarray  # (N,)
    score_name: str
    valid: np.ndarray  # (N,) bool

    @property
    def chosen_score(self) -> float | None:
        i = self.selection.selected_index
        return None if i is None else float(self.score[i])


def feasibility(grasps: GraspSet, metrics: GeometricMetrics, hand: HandPose, human_region: tuple[str, ...],
                options: SelectionOptions) -> SelectionArrays:
    """The paper's arrays with both criteria off: width, x_int, cost terms and feasibility reasons."""
    unknown = [r for r in human_region if r not in metrics.region_names]
    if unknown:
        raise ValueError(f"human_region: unknown region {unknown[0]!r} of {grasps.object_id}; "
                         f"regions are {', '.join(metrics.region_names)}")
    region_index = np.array([metrics.region_names.index(r) for r in human_region], int)
    return choose(grasps, metrics, hand, region_index, _FEASIBILITY_ONLY, options)


def argmin_valid(valid: np.ndarray, score: np.ndarray) -> int | None:
    """The valid candidate of least score; ties (and NaN scores, last) go to the earlier candidate."""
    idx = np.flatnonzero(valid)
    if not len(idx):
        return None
    s = np.where(np.isnan(score[idx]), np.inf, score[idx])
    return int(idx[np.argmin(s)])


def select_by_score(
    grasps: GraspSet,
    metrics: GeometricMetrics,
    hand: HandPose,
    human_region: tuple[str, ...],
    base: SelectionArrays,
    extra: dict[str, np.ndarray],
    score: np.ndarray,
    *,
    method: str,
    score_name: str,
    options: SelectionOptions,
    t0: float,
    timings_ms: dict[str, float] | None = None,
) -> BaselineSelection:
    """Add the baseline's rejections `extra` (reason -> (N,) bool) to `base`, pick the least score."""
    n = len(grasps)
    reasons = np.zeros((n, len(ALL_REASONS)), bool)
    reasons[:, : len(REJECTION_REASONS)] = base.reasons
    for name, rejected in extra.items():
        reasons[:, ALL_REASONS.index(name)] = np.asarray(rejected, bool)
    valid = ~reasons.any(axis=1)
    chosen = argmin_valid(valid, score)
    arr = replace(base, reasons=reasons, valid=valid, chosen=chosen)
    t1 = time.perf_counter()
    candidates = _records(grasps, metrics, arr, ALL_REASONS)
    counts = {r: int(k) for r, k in zip(ALL_REASONS, reasons.sum(axis=0)) if k}
    timings = dict(timings_ms or {})
    timings.update({"select": 1e3 * (t1 - t0), "records": 1e3 * (time.perf_counter() - t1)})
    sel = Selection(
        object_id=grasps.object_id, mode=method, policy=method,
        status=STATUS_SELECTED if chosen is not None else STATUS_NO_FEASIBLE,
        selected_id=None if chosen is None else grasps.ids[chosen], selected_index=chosen,
        human_region=tuple(human_region), region_awareness=False, collision_avoidance=False,
        region_test=options.region_test, width_policy=options.width_policy, max_opening_m=options.max_opening_m,
        weights={"w_cos": options.w_cos, "w_dist": options.w_dist}, seed=None, n_candidates=n,
        n_valid=int(valid.sum()), rejection_counts=counts, hand=hand, candidates=candidates, timings_ms=timings,
    )
    return BaselineSelection(sel, np.asarray(score, float), score_name, valid)


def point_box_distances(points: np.ndarray, T: np.ndarray, centers: np.ndarray, extents: np.ndarray) -> np.ndarray:
    """Distance (N, B, K) from `points (K, 3)` (object frame) to B boxes fixed in each pose `T (N, 4, 4)`.

    Box b of pose n is axis-aligned in that pose's grasp frame with centre `centers[n, b]`
    and full `extents[n, b]` (both (N, B, 3), or (B, 3) shared by every pose); 0 inside.
    """
    R, t = T[:, :3, :3], T[:, :3, 3]
    local = np.einsum("nji,nkj->nki", R, points[None, :, :] - t[:, None, :])  # (N, K, 3) grasp frame
    c = np.broadcast_to(centers, (len(T),) + np.shape(centers)[-2:])
    h = 0.5 * np.broadcast_to(extents, c.shape)
    q = np.abs(local[:, None, :, :] - c[:, :, None, :]) - h[:, :, None, :]  # (N, B, K, 3)
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1)
