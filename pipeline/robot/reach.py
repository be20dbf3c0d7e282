"""Which grasp candidates the robot can actually execute (the `reachability` criterion).

A candidate is reachable when the runner's key-pose search succeeds: collision-free IK
branches within the study's joint limits for pre-grasp, grasp, lift, pre-delivery and
delivery, joined by straight moves, for the grasp or its parallel-jaw twin (turned
180 deg about the approach axis). `reachable_selection` computes the selection's own
order once (`pipeline.grasp.select.selection_order`), checks candidates along it until
one is reachable and builds the Selection record once with the unreachable ones masked
out; `select_reachable` does the same by re-selecting after every unreachable pick (for a
selection known only as a function). The motion planning may still fail later, which is
then a recorded plan failure.
"""
from __future__ import annotations

import hashlib
import time
from collections import OrderedDict
from dataclasses import dataclass, replace

import numpy as np

from pipeline.robot.collision import CollisionScene, HandVolume


@dataclass(frozen=True)
class ReachReport:
    reachable: np.ndarray
    evaluated: np.ndarray
    reasons: tuple[str | None, ...]
    time_s: float


class ReachChecker:
    """Per-candidate reachability for one trial: the runner's own key-pose IK.

    A candidate is reachable when `HandoverRunner.choose_key_poses` finds collision-free
    IK branches for pre-grasp, grasp, lift, pre-delivery and delivery joined by straight
    moves, so a grasp that passes here fails later only in motion planning. The delivery
    is tried at the policy's roll first, then at the turns about the hand axis the pose
    allows (`pipeline.delivery.target.roll_offsets`; the receiver's hand turns with the
    presentation, so even the pick next to it may clear): a grasp counts as reachable when
    the arm can deliver it at one of them, and `roll_of[i]` keeps the turn it was found at.
    """

    def __init__(self, lab, scene: CollisionScene, vertices, faces, T_world_object_pick, pose, hand):
        from pipeline.delivery.target import roll_offsets
        from pipeline.robot.execution import HandoverRunner

        self.lab, self.scene, self.pose, self.hand = lab, scene, pose, hand
        self.vertices, self.faces = np.asarray(vertices, float), np.asarray(faces)
        self.T_pick = np.asarray(T_world_object_pick, float)
        self.home = np.array(lab.robot.home_joints_rad)
        self.runner = HandoverRunner(None, lab, scene)
        self.offsets = roll_offsets(pose, hand) if pose is not None and hand is not None else np.zeros(1)
        self.poses = [replace(pose, roll_offset_rad=float(pose.roll_offset_rad + r)) if r else pose
                      for r in self.offsets]
        self.roll_of: dict[int, float] = {}
        self.time_s = 0.0
        self.checked = 0

    def __call__(self, T_object_grasp: np.ndarray, index: int | None = None) -> tuple[bool, str | None]:
        t0 = time.perf_counter()
        T = np.asarray(T_object_grasp, float)
        try:
            if self._pick_known(T) is False:
                return False, REMEMBERED_PICK_REASON  # no receiver, no turn of the hand can help
            first = None
            pick_checked = False
            for k, (pose, r) in enumerate(zip(self.poses, self.offsets)):
                ok, why, past_pick = self._check(T, pose)
                if ok:
                    if index is not None:
                        self.roll_of[index] = float(r)
                    return True, None
                if k == 0:
                    first = why
                if len(self.poses) > 1 and not past_pick and not pick_checked and why != DELIVERY_IK_REASON:
                    pick_checked = True
                    if not self._pick_possible(T):
                        return False, first  # no turn of the hand helps a grasp the arm cannot even pick
                    if not self._pick_possible(T, pose):
                        return False, first  # blocked by what no turn of the hand moves
            if len(self.offsets) > 1:
                first += f" (also at {len(self.offsets) - 1} other turns about the hand axis)"
            return False, first
        finally:
            self.time_s += time.perf_counter() - t0
            self.checked += 1

    def _pick_known(self, T_og: np.ndarray) -> bool | None:
        """The remembered no-receiver pick test for this grasp (`pipeline.robot.pick_test`), or None."""
        from pipeline.delivery.target import delivery_target
        from pipeline.robot.execution import HandoverTask
        from pipeline.robot.pick_test import pick_known

        target = delivery_target(self.pose, self.hand, T_og, self.lab.T_world_base())
        self.scene.set_hand(None)
        return pick_known(self.runner, HandoverTask(T_og, self.vertices, self.faces, self.T_pick, target), self.home)

    def _pick_possible(self, T_og: np.ndarray, pose=None) -> bool:
        """The pick half of the key-pose search with no receiver in the scene (`pose` None), or with
        only the receiver's turn-invariant part at `pose` (forearm and the hand's core about its
        axis, `CollisionScene.set_hand_core`). False is False at every turn: the hand only adds
        obstacles, every turned hand holds that part, and a turn moves neither the palm centre
        (where the lift turns away from) nor the object at the pick."""
        from pipeline.delivery.target import delivery_target
        from pipeline.robot.execution import HandoverTask

        target = delivery_target(pose or self.pose, self.hand, T_og, self.lab.T_world_base())
        if pose is None:
            self.scene.set_hand(None)
        else:
            self.scene.set_hand_core(HandVolume.from_hand(target.T_world_hand))
        try:
            return self.runner.pick_possible(HandoverTask(T_og, self.vertices, self.faces, self.T_pick, target),
                                             self.home)
        finally:
            self.scene.set_held(None, None, None)
            self.scene.set_opening(self.lab.gripper.max_opening_m)

    def _check(self, T_og: np.ndarray, pose) -> tuple[bool, str | None, bool]:
        """The key-pose search at one presentation: (reachable, reason, whether a pick was found).

        The variants whose delivery pose has no collision-free IK are not searched (the
        search would refuse them after the pick's straight moves)."""
        from pipeline.delivery.target import delivery_target
        from pipeline.robot.execution import HandoverFailure, HandoverTask

        try:
            target = delivery_target(pose, self.hand, T_og, self.lab.T_world_base())
            self.scene.set_hand(HandVolume.from_hand(target.T_world_hand))
            task = HandoverTask(T_og, self.vertices, self.faces, self.T_pick, target)
            flips = tuple(f for f, ok in zip((False, True), self.runner.delivery_ik_possible(task)) if ok)
            if not flips:
                return False, DELIVERY_IK_REASON, False
            self.runner.choose_key_poses(task, self.home, flips, delivery_ik_known=True)
            return True, None, True
        except HandoverFailure as e:
            return False, str(e), e.past_pick
        finally:
            self.scene.set_held(None, None, None)
            self.scene.set_opening(self.lab.gripper.max_opening_m)


#: The reason recorded for a grasp the remembered no-receiver pick test rules out.
REMEMBERED_PICK_REASON = "pick: no straight approach and lift free of collisions even without the receiver"

#: The reason recorded for a grasp whose delivery pose has no collision-free IK in either variant.
DELIVERY_IK_REASON = "delivery: no collision-free IK at the delivery pose in either variant"


_PICKABLE: OrderedDict[bytes, np.ndarray] = OrderedDict()


def pickable(lab, scene: CollisionScene, T_world_object_pick: np.ndarray, T_object_grasp: np.ndarray) -> np.ndarray:
    """Candidates (N,) that the pick does not rule out for every receiver alike.

    True where the grasp or its parallel-jaw twin has a collision-free IK branch (table,
    posts, the arm itself, the workspace box; open gripper, nothing held) at both the
    pre-grasp and the grasp. The receiver's hand only adds obstacles, so a candidate False
    here fails the runner's key-pose search for any receiver and delivery: masking it out
    changes no choice, but spares the per-trial checks and their budget. The IK of every
    candidate is solved and checked in one batch; the answer is remembered per lab,
    resting pose and candidate set.
    """
    from pipeline.delivery.frames import inv_T, make_T, rot_z
    from pipeline.robot.execution import HandoverRunner
    from pipeline.robot.ik_batch import ik_wrapped_many

    T = np.asarray(T_object_grasp, float).reshape(-1, 4, 4)
    T_pick = np.asarray(T_world_object_pick, float)
    key = hashlib.sha1(T_pick.tobytes() + T.tobytes() + lab.model_dump_json().encode()).digest()
    hit = _PICKABLE.get(key)
    if hit is not None:
        _PICKABLE.move_to_end(key)
        return hit.copy()
    hand = scene.hand
    scene.set_hand(None)
    try:
        runner = HandoverRunner(None, lab, scene)
        runner._reset_hold()
        flips = np.stack([np.eye(4), make_T(rot_z(np.pi))])
        T_grasp = T_pick @ T[:, None] @ flips  # (N, 2, 4, 4) the grasp and its twin at the pick
        T_pre = T_grasp @ make_T(None, (0, 0, -lab.handover.pregrasp_distance_m))
        poses = np.stack([T_pre, T_grasp], axis=2).reshape(-1, 4, 4)  # (N * 2 * 2): pre, grasp per variant
        W, owner = ik_wrapped_many(runner.T_bw @ poses @ inv_T(runner.T_fg), runner.limits, tol=1e-5)
        ok = np.zeros(len(poses), bool)
        if len(owner):
            np.logical_or.at(ok, owner, runner._valid_many(W, 0.0))
        ok = ok.reshape(len(T), 2, 2)
        out = np.any(ok[:, :, 0] & ok[:, :, 1], axis=1)
    finally:
        scene.set_hand(hand)
    _PICKABLE[key] = out
    if len(_PICKABLE) > 128:
        _PICKABLE.popitem(last=False)
    return out.copy()


def from_below(T_world_object_pick: np.ndarray, T_object_grasp: np.ndarray, max_up: float = 0.5) -> np.ndarray:
    """Candidates (N,) whose approach axis at the pick points up more than `max_up` (sine of the
    elevation): the gripper would have to come from under the object's support."""
    z = np.einsum("ij,njk->nik", np.asarray(T_world_object_pick)[:3, :3], np.asarray(T_object_grasp)[:, :3, :3])[:, 2, 2]
    return z > max_up


def select_reachable(select, check, max_checks: int = 100, mask: np.ndarray | None = None):
    """Run `select(mask)` and drop unreachable choices until the chosen grasp is reachable.

    `select(mask)` returns a Selection given a boolean reachability mask (True = not yet
    known to be unreachable); `check(i)` says whether candidate i is reachable. The
    result is the same as selecting with the full mask for the deterministic policies, while checking
    only the candidates the policy would have picked (for `random`, the seeded draw among
    those not yet found unreachable, which is what a recorded choice re-runs). Returns the final Selection, the
    mask and the list of (candidate id, reason) found unreachable; after `max_checks`
    unreachable choices the last Selection's choice is unchecked (the caller reports it).
    """
    if mask is None:
        mask = np.ones(select(None).n_candidates, bool)
    mask = np.asarray(mask, bool).copy()
    dropped: list[tuple[str, str]] = []
    sel = select(mask)
    for _ in range(max_checks):
        sel = select(mask)
        if sel.selected_index is None:
            break
        ok, why = check(sel.selected_index)
        if ok:
            return sel, mask, dropped
        mask[sel.selected_index] = False
        dropped.append((sel.selected_id, why))
    return sel, mask, dropped


#: The reason recorded for a candidate `pickable` rules out (dropped without a check).
UNPICKABLE_REASON = "pick: no collision-free IK at the pre-grasp and the grasp in either variant, whatever the receiver"


def walk_reachable(order, check, max_checks: int = 100, free: np.ndarray | None = None
                   ) -> tuple[int | None, list[tuple[int, str]]]:
    """Walk the selection's order (candidate indices) until a reachable one: (index or None, dropped).

    `check(i)` -> (ok, reason) decides; the walk stops after `max_checks` unreachable
    candidates. Candidates where `free` is True are known unreachable: dropped with
    `UNPICKABLE_REASON`, neither checked nor counted. `dropped` lists (index, reason) in
    the order they were found.
    """
    dropped: list[tuple[int, str]] = []
    charged = 0
    for i in np.asarray(order, int).tolist():
        if charged >= max_checks:
            break
        if free is not None and free[i]:
            dropped.append((i, UNPICKABLE_REASON))
            continue
        ok, why = check(i)
        if ok:
            return i, dropped
        dropped.append((i, why))
        charged += 1
    return None, dropped


def charged_drops(dropped) -> int:
    """How many of the dropped (id or index, reason) were checked (counted against the budget)."""
    return sum(1 for _, why in dropped if why != UNPICKABLE_REASON)


def reachable_selection(select, arrays_for, order_for, check, max_checks: int = 100, mask: np.ndarray | None = None,
                        free: np.ndarray | None = None):
    """`select_reachable`'s answer from the selection's order, computed once and walked.

    `arrays_for(mask)` -> the selection's arrays (`pipeline.grasp.select.choose`),
    `order_for(arrays, limit)` -> its order (`selection_order`), `select(mask)` -> the
    Selection record, built once at the end with the unreachable candidates masked out
    (all but the last when the checks ran out, as the lazy loop leaves it). `free` marks
    candidates known unreachable without a check (`walk_reachable`). Returns the
    Selection, the mask and (candidate id, reason) of the candidates found unreachable.
    """
    arr = arrays_for(mask)
    n = len(arr.valid)
    mask = np.ones(n, bool) if mask is None else np.asarray(mask, bool).copy()
    n_free = 0 if free is None else int(np.count_nonzero(np.asarray(free, bool) & mask))
    order = order_for(arr, max_checks + n_free)
    chosen, dropped = walk_reachable(order, check, max_checks, free)
    exhausted = chosen is None and charged_drops(dropped) >= max_checks
    final = mask.copy()
    for i, _ in (dropped[:-1] if exhausted else dropped):
        final[i] = False
    sel = select(final)
    expected = dropped[-1][0] if exhausted else chosen
    if sel.selected_index != expected:
        raise RuntimeError(f"selection order disagrees with the selection: {sel.selected_index} != {expected}")
    for i, _ in dropped[-1:] if exhausted else ():
        final[i] = False
    ids = [sel.candidates[i].id for i, _ in dropped] if dropped else []
    return sel, final, [(g, why) for g, (_, why) in zip(ids, dropped)]


def reachability_mask(
    lab,
    scene: CollisionScene,
    T_object_grasp: np.ndarray,
    vertices: np.ndarray,
    faces: np.ndarray,
    T_world_object_pick: np.ndarray,
    pose,
    hand,
    only: np.ndarray | None = None,
) -> ReachReport:
    """Reachability of every candidate `T_object_grasp` (N, 4, 4); `only` limits the work to a mask.

    Candidates outside `only` are reported reachable and not evaluated (their other
    rejection reasons already exclude them).
    """
    T = np.asarray(T_object_grasp, float).reshape(-1, 4, 4)
    n = len(T)
    todo = np.ones(n, bool) if only is None else np.asarray(only, bool)
    check = ReachChecker(lab, scene, vertices, faces, T_world_object_pick, pose, hand)
    ok = np.ones(n, bool)
    reasons: list[str | None] = [None] * n
    for i in np.flatnonzero(todo):
        ok[i], reasons[i] = check(T[i], int(i))
    return ReachReport(ok, todo, tuple(reasons), check.time_s)
