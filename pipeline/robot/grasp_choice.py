"""The grasp a trial executes: intent-aware selection with the robot's reachability.

Selection runs on all candidates at once (`pipeline.grasp.select_grasp`); with
reachability on, the candidates it prefers are checked in turn with the runner's own
key-pose IK and dropped while unreachable. The record keeps every input the choice
depended on, so `rerun_grasp_choice` re-runs it offline from a log and must get the
same candidate.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from pipeline.grasp.records import CandidateMetrics
from pipeline.records import Constraints, HandPose, Side

MAX_REACH_CHECKS = 100


@dataclass(frozen=True)
class GraspChoice:
    """The grasp the robot used, what it was chosen from, and the candidates dropped as unreachable.

    `unreachable` holds (candidate id, reason) in the order the checks dropped them;
    `n_from_below` counts candidates excluded because they approach from under the
    object where it rests. `delivery_roll_rad` is the turn about the hand axis, after the
    delivery pose's roll policy, at which the reachability check found the chosen grasp
    deliverable (0: the policy's own roll); the chain delivers with it. Candidates no
    receiver could make reachable (`pipeline.robot.reach.pickable`) are dropped along the
    way without a check, with `UNPICKABLE_REASON`, and do not count against the budget.
    Times in seconds.
    """

    object_id: str
    condition: str
    constraints: Constraints
    policy: str
    seed: int
    human_region: str
    side: Side
    hand: HandPose
    max_opening_m: float
    T_world_object_pick: np.ndarray
    selected_id: str | None
    T_object_grasp: np.ndarray | None
    selected: CandidateMetrics | None
    status: str
    n_candidates: int
    n_valid: int
    rejection_counts: dict[str, int]
    unreachable: tuple[tuple[str, str], ...]
    n_from_below: int
    reach_checks: int
    reach_time_s: float
    selection_time_s: float
    candidates_time_s: float
    hand_prior: str = "intent"
    hand_region: str | None = None  # the part the hand was predicted on (None: the human region)
    delivery_roll_rad: float = 0.0

    @property
    def usage_region_covered(self) -> bool | None:
        """Whether the chosen grasp's approach point or fingers lie on the part the human holds."""
        s = self.selected
        return None if s is None else bool(s.in_human_region or s.fingers_in_human_region)

    def delivered_at(self, pose):
        """The delivery pose this choice is delivered at: `pose` turned about the hand axis by the
        turn the reachability check found the grasp reachable at (unchanged without one)."""
        if not self.delivery_roll_rad:
            return pose
        return replace(pose, roll_offset_rad=pose.roll_offset_rad + self.delivery_roll_rad)

    @property
    def exhausted(self) -> bool:
        """True when the reachability checks ran out before finding a reachable grasp."""
        from pipeline.robot.reach import charged_drops

        return charged_drops(self.unreachable) >= MAX_REACH_CHECKS


def choose_grasp(
    lab,
    spec,
    *,
    human_region: str,
    side: Side,
    condition: str,
    constraints: Constraints,
    policy: str,
    seed: int,
    T_world_object_pick: np.ndarray,
    delivery_pose,
    scene,
    vertices: np.ndarray,
    faces: np.ndarray,
    hand_prior: str = "intent",
) -> GraspChoice:
    """Select the grasp for one handover; `scene` is the lab's collision scene for the IK checks.

    `hand_prior` says which part the receiving hand is predicted on (`pipeline.hand.prior`):
    the human region, or, for a condition without usage-region awareness, a seeded part.
    """
    from pipeline.grasp import SelectionOptions, plan_grasp, select_grasp
    from pipeline.grasp.candidates import object_candidates
    from pipeline.hand.predictor import DEFAULT_PREDICTOR
    from pipeline.hand.prior import hand_region_for
    from pipeline.robot.reach import ReachChecker, charged_drops, from_below, pickable, reachable_selection

    options = SelectionOptions(policy=policy, seed=seed, max_opening_m=lab.gripper.max_opening_m)
    t0 = time.perf_counter()
    hand_region = hand_region_for(hand_prior, spec.parts, human_region, seed)
    given_hand = None
    if hand_region != human_region:
        given_hand = DEFAULT_PREDICTOR.predict(object_candidates(spec).geometry, (hand_region,), side).pose
    gp = plan_grasp(spec, human_region=human_region, side=side, mode=condition, constraints=constraints,
                    options=options, hand=given_hand)
    candidates_s = time.perf_counter() - t0
    hand = gp.selection.hand
    checker = ReachChecker(lab, scene, vertices, faces, T_world_object_pick, delivery_pose, hand)
    T_all = gp.candidates.grasps.T

    def select(mask):
        return select_grasp(
            gp.candidates.grasps, gp.candidates.metrics, hand, gp.selection.human_region, constraints,
            mode=condition, options=options, reachable=mask, timings_ms=gp.candidates.timings_ms,
        )

    t0 = time.perf_counter()
    below = from_below(np.asarray(T_world_object_pick, float), T_all)
    if constraints.reachability:
        sel, _, dropped = reachable_selection(
            select, selection_arrays(gp, hand, constraints, options), order_for(gp, constraints, options),
            lambda i: checker(T_all[i], i), max_checks=MAX_REACH_CHECKS, mask=~below,
            free=~pickable(lab, scene, T_world_object_pick, T_all))
    else:
        sel, dropped = select(None), []
    selection_s = time.perf_counter() - t0
    chosen = sel.selected
    if charged_drops(dropped) >= MAX_REACH_CHECKS:
        chosen = None
    return GraspChoice(
        object_id=spec.id, condition=condition, constraints=constraints, policy=policy, seed=seed,
        human_region=human_region, side=side, hand=hand, max_opening_m=options.max_opening_m,
        T_world_object_pick=np.asarray(T_world_object_pick, float),
        selected_id=None if chosen is None else sel.selected_id,
        T_object_grasp=None if chosen is None else np.asarray(chosen.T_object_grasp, float),
        selected=chosen, status=sel.status, n_candidates=sel.n_candidates, n_valid=sel.n_valid,
        rejection_counts=dict(sel.rejection_counts), unreachable=tuple((str(a), str(b)) for a, b in dropped),
        n_from_below=int(below.sum()), reach_checks=checker.checked, reach_time_s=checker.time_s,
        selection_time_s=selection_s - checker.time_s, candidates_time_s=candidates_s,
        hand_prior=hand_prior, hand_region=hand_region,
        delivery_roll_rad=0.0 if chosen is None else checker.roll_of.get(sel.selected_index, 0.0),
    )


def selection_arrays(gp, hand, constraints: Constraints, options):
    """`mask -> SelectionArrays` for a grasp plan's candidates (the selection's array core, no records)."""
    from pipeline.grasp.select import choose

    metrics = gp.candidates.metrics
    region_index = np.array([metrics.region_names.index(r) for r in gp.selection.human_region], int)
    return lambda mask: choose(gp.candidates.grasps, metrics, hand, region_index, constraints, options, mask)


def order_for(gp, constraints: Constraints, options):
    """`(arrays, limit) -> candidate indices` in the order the selection picks them."""
    from pipeline.grasp.select import selection_order

    return lambda arr, limit: selection_order(arr, gp.candidates.grasps.quality, constraints, options, limit)


def rerun_grasp_choice(choice: GraspChoice, spec) -> str | None:
    """Re-run a recorded choice offline (no robot, no IK): the id it selects.

    The recorded hand, region, constraints, policy and seed are applied to the same
    cached candidates, with the recorded unreachable candidates and those approaching
    from below the recorded resting pose masked out; the answer must equal
    `choice.selected_id`.
    """
    from pipeline.grasp import SelectionOptions, plan_grasp, select_grasp
    from pipeline.robot.reach import from_below

    options = SelectionOptions(policy=choice.policy, seed=choice.seed, max_opening_m=choice.max_opening_m)
    gp = plan_grasp(spec, human_region=choice.human_region, side=choice.side, mode=choice.condition,
                    constraints=choice.constraints, options=options, hand=choice.hand)
    grasps = gp.candidates.grasps
    if choice.exhausted:
        return None
    mask = None
    if choice.constraints.reachability:
        mask = ~from_below(choice.T_world_object_pick, grasps.T)
        index = {g: i for i, g in enumerate(grasps.ids)}
        for gid, _ in choice.unreachable:
            mask[index[gid]] = False
    sel = select_grasp(grasps, gp.candidates.metrics, choice.hand, (choice.human_region,), choice.constraints,
                       mode=choice.condition, options=options, reachable=mask)
    return sel.selected_id
