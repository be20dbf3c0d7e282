"""Constraint checks, avoidance cost and the choice of one grasp (the paper's Sec. III-A.3).

Valid: the approach ray hits the object, the width fits the opening and, with region
awareness, `x_int` (or, with the `fingers` test, also the finger volumes) stays out of
the human region. With collision avoidance the valid candidate of least cost wins;
without it the named policy decides: `quality` (the planner's ranking), `random`
(seeded), `first` (input order, the reference package's behaviour). Ties go to the
earlier candidate. Everything works on arrays; records are built at the end.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pipeline.grasp.cost import avoidance_terms
from pipeline.grasp.metrics import GeometricMetrics
from pipeline.grasp.records import (
    POLICIES,
    REJECT_EMPTY_PADS,
    REJECT_FINGERS_IN_HUMAN_REGION,
    REJECT_IN_HUMAN_REGION,
    REJECT_RAY_MISS,
    REJECT_TOO_WIDE,
    REJECT_UNREACHABLE,
    REJECTION_REASONS,
    STATUS_NO_FEASIBLE,
    STATUS_SELECTED,
    CandidateMetrics,
    GraspSet,
    Selection,
)
from pipeline.records import Constraints, HandPose

WIDTH_POLICIES = ("pad", "projection")
REGION_TESTS = ("x_int", "fingers")


@dataclass(frozen=True)
class SelectionOptions:
    """How to select, besides the condition: all recorded in the Selection."""

    policy: str = "quality"
    seed: int = 0
    w_cos: float = 1.0
    w_dist: float = 1.0
    width_policy: str = "pad"  # which width `valid` compares with the opening
    region_test: str = "x_int"
    max_opening_m: float = 0.085
    reference_point: tuple[float, float, float] | None = None  # in the grasp frame
    reject_empty_pads: bool = True  # a pose with no object between its pads grasps nothing

    def __post_init__(self) -> None:
        if self.policy not in POLICIES:
            raise ValueError(f"policy: unknown policy {self.policy!r}; expected one of {', '.join(POLICIES)}")
        if self.width_policy not in WIDTH_POLICIES:
            raise ValueError(
                f"width_policy: unknown width policy {self.width_policy!r}; expected one of {', '.join(WIDTH_POLICIES)}"
            )
        if self.region_test not in REGION_TESTS:
            raise ValueError(
                f"region_test: unknown region test {self.region_test!r}; expected one of {', '.join(REGION_TESTS)}"
            )
        if not self.max_opening_m > 0:
            raise ValueError("max_opening_m: must be positive")


@dataclass(frozen=True, eq=False)
class SelectionArrays:
    """The vectorised core's output, before records are built."""

    width: np.ndarray
    in_region: np.ndarray
    fingers_in_region: np.ndarray
    cosine: np.ndarray
    distance: np.ndarray
    cost: np.ndarray
    reasons: np.ndarray  # (N, len(REJECTION_REASONS)) bool
    valid: np.ndarray
    chosen: int | None


def choose(
    grasps: GraspSet,
    metrics: GeometricMetrics,
    hand: HandPose,
    region_index: np.ndarray,
    constraints: Constraints,
    options: SelectionOptions,
    reachable: np.ndarray | None = None,
) -> SelectionArrays:
    """The decision itself, on arrays (this is what the 5 ms target is about)."""
    width = metrics.width_pad if options.width_policy == "pad" else metrics.width_projection
    in_region = metrics.x_int_regions[:, region_index].any(axis=1)
    fingers_in = metrics.finger_regions[:, region_index].any(axis=1)
    cos, dist, cost = avoidance_terms(
        grasps.T, hand.center, hand.direction, w_cos=options.w_cos, w_dist=options.w_dist,
        reference_point=options.reference_point,
    )
    reasons = np.zeros((len(grasps), len(REJECTION_REASONS)), bool)
    col = {r: i for i, r in enumerate(REJECTION_REASONS)}
    reasons[:, col[REJECT_RAY_MISS]] = ~metrics.ray_hit
    reasons[:, col[REJECT_TOO_WIDE]] = ~(width <= options.max_opening_m)
    if options.reject_empty_pads:
        reasons[:, col[REJECT_EMPTY_PADS]] = metrics.width_pad <= 0
    if constraints.region_awareness:
        reasons[:, col[REJECT_IN_HUMAN_REGION]] = in_region
        if options.region_test == "fingers":
            reasons[:, col[REJECT_FINGERS_IN_HUMAN_REGION]] = fingers_in
    if constraints.reachability and reachable is not None:
        reasons[:, col[REJECT_UNREACHABLE]] = ~np.asarray(reachable, bool)
    valid = ~reasons.any(axis=1)
    chosen = decide(valid, cost, grasps.quality, constraints, options)
    return SelectionArrays(width, in_region, fingers_in, cos, dist, cost, reasons, valid, chosen)


def decide(valid: np.ndarray, cost: np.ndarray, quality: np.ndarray, constraints: Constraints,
           options: SelectionOptions) -> int | None:
    """The index the condition's rule picks among the valid candidates (N,) bool, or None."""
    idx = np.flatnonzero(valid)
    if not len(idx):
        return None
    if constraints.collision_avoidance:
        return int(idx[np.argmin(cost[idx])])
    if options.policy == "first":
        return int(idx[0])
    if options.policy == "quality":
        q = np.where(np.isnan(quality[idx]), -np.inf, quality[idx])
        return int(idx[np.argmax(q)])
    return int(np.random.default_rng(options.seed).choice(idx))  # random, seeded


def selection_order(arrays: SelectionArrays, quality: np.ndarray, constraints: Constraints,
                    options: SelectionOptions, limit: int | None = None) -> np.ndarray:
    """The candidates the rule picks in turn when each pick is masked out before the next.

    Element k is what `decide` returns once elements 0..k-1 are excluded, so walking
    this order and stopping at the first candidate that passes a further test (the
    robot's reachability) selects what `choose` would select with that test's full mask.
    Computed without re-running the selection: a stable sort for the deterministic rules,
    a replay of the seeded draw for `random`. At most `limit` elements.
    """
    valid = np.asarray(arrays.valid, bool)
    idx = np.flatnonzero(valid)
    n = len(idx) if limit is None else min(len(idx), int(limit))
    if constraints.collision_avoidance:
        c = np.asarray(arrays.cost)[idx]
        nan = np.isnan(c)  # argmin picks a NaN first, in index order
        return np.concatenate([idx[nan], idx[~nan][np.argsort(c[~nan], kind="stable")]])[:n]
    if options.policy == "first":
        return idx[:n]
    if options.policy == "quality":
        q = np.where(np.isnan(quality[idx]), -np.inf, quality[idx])
        return idx[np.argsort(-q, kind="stable")][:n]
    out, left = [], list(idx)
    for _ in range(n):  # random: the seeded draw from what is left, as `decide` makes it
        k = int(np.random.default_rng(options.seed).choice(np.array(left)))
        out.append(k)
        left.remove(k)
    return np.array(out, int)


def select_grasp(
    grasps: GraspSet,
    metrics: GeometricMetrics,
    hand: HandPose,
    human_region: str | tuple[str, ...] | list[str],
    constraints: Constraints,
    *,
    mode: str = "custom",
    options: SelectionOptions = SelectionOptions(),
    reachable: np.ndarray | None = None,
    timings_ms: dict[str, float] | None = None,
) -> Selection:
    """Select one grasp and return the full record (every candidate, reasons, timings)."""
    if len(grasps) != len(metrics):
        raise ValueError(f"{len(grasps)} candidates but metrics for {len(metrics)}")
    regions = (human_region,) if isinstance(human_region, str) else tuple(human_region)
    unknown = [r for r in regions if r not in metrics.region_names]
    if unknown:
        raise ValueError(
            f"human_region: unknown region {unknown[0]!r} of {grasps.object_id}; "
            f"regions are {', '.join(metrics.region_names)}"
        )
    region_index = np.array([metrics.region_names.index(r) for r in regions], int)
    t0 = time.perf_counter()
    arr = choose(grasps, metrics, hand, region_index, constraints, options, reachable)
    t1 = time.perf_counter()
    candidates = _records(grasps, metrics, arr)
    counts = {r: int(n) for r, n in zip(REJECTION_REASONS, arr.reasons.sum(axis=0)) if n}
    t2 = time.perf_counter()
    timings = dict(timings_ms or {})
    timings.update({"select": 1e3 * (t1 - t0), "records": 1e3 * (t2 - t1)})
    return Selection(
        object_id=grasps.object_id,
        mode=mode,
        policy=options.policy,
        status=STATUS_SELECTED if arr.chosen is not None else STATUS_NO_FEASIBLE,
        selected_id=None if arr.chosen is None else grasps.ids[arr.chosen],
        selected_index=arr.chosen,
        human_region=regions,
        region_awareness=constraints.region_awareness,
        collision_avoidance=constraints.collision_avoidance,
        region_test=options.region_test,
        width_policy=options.width_policy,
        max_opening_m=options.max_opening_m,
        weights={"w_cos": options.w_cos, "w_dist": options.w_dist},
        seed=options.seed if options.policy == "random" else None,
        n_candidates=len(grasps),
        n_valid=int(arr.valid.sum()),
        rejection_counts=counts,
        hand=hand,
        candidates=candidates,
        timings_ms=timings,
    )


def _records(grasps: GraspSet, metrics: GeometricMetrics, arr: SelectionArrays,
             reason_names: tuple[str, ...] = REJECTION_REASONS) -> tuple[CandidateMetrics, ...]:
    """Candidate records; `reason_names` names the columns of `arr.reasons` (a baseline adds its own)."""
    labels = metrics.labels
    names = metrics.region_names
    part_hit = [labels[i] if i >= 0 else None for i in metrics.part_hit.tolist()]
    x_int = [tuple(p) if ok else None for p, ok in zip(metrics.x_int.tolist(), metrics.ray_hit.tolist())]
    fingers = [tuple(n for n, f in zip(names, row) if f) for row in metrics.finger_regions.tolist()]
    reasons = [tuple(r for r, f in zip(reason_names, row) if f) for row in arr.reasons.tolist()]
    T = grasps.T.tolist()
    return tuple(
        CandidateMetrics(*row)
        for row in zip(
            grasps.ids,
            arr.width.tolist(),
            x_int,
            part_hit,
            arr.in_region.tolist(),
            arr.fingers_in_region.tolist(),
            fingers,
            arr.cosine.tolist(),
            arr.distance.tolist(),
            arr.cost.tolist(),
            grasps.quality.tolist(),
            arr.valid.tolist(),
            reasons,
            T,
        )
    )
