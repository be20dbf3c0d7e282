"""The pick half of the key-pose search with no receiver in the scene, remembered across trials.

Without a receiver, whether a grasp can be picked (a collision-free pre-grasp IK branch,
the straight approach, a straight lift) depends only on the lab's fixed volumes, the
object, where it rests and the grasp: the same for every participant who meets that
object on that slot. The reachability walk asks it for every grasp a receiver's hand
blocks, and a study asks it again for the same grasps trial after trial; here each
straight approach and each lift is followed once per process. The receiver only adds
obstacles, so a grasp these answers rule out is unreachable for every receiver and
every turn of the hand (`pipeline.robot.reach.ReachChecker`). The lifts are the
runner's (`HandoverRunner._lift_offsets`); one of them points away from the receiver's
palm along a compass direction, so a later receiver mostly finds its lifts answered.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from pipeline.delivery.frames import inv_T, make_T, rot_z


@dataclass
class _Variant:
    """One variant (the grasp or its twin) of one grasp at one resting pose, no receiver.

    `pre`: the pre-grasp IK branches free of collisions, in the search's order (nearest the
    start first); `approach[i]`: the configurations checked along the free straight
    approach from `pre[i]` (the last at the grasp), None where it is not free; `lifts[d][i]`:
    those along the free straight lift by d from the end of approach i, None where not free.
    """

    opening_m: float
    pre: list[np.ndarray]
    approach: list[np.ndarray | None]
    lifts: dict[bytes, list[np.ndarray | None]] = field(default_factory=dict)


_MEMO: OrderedDict[tuple, _Variant] = OrderedDict()
_MEMO_SIZE = 8_000


def _checked(Q: np.ndarray) -> np.ndarray:
    """The configurations of a straight move that `HandoverRunner._linear_ok` checks."""
    return np.vstack([Q[::2], Q[-1:]])


def _variant_key(runner, task, flip: bool, q_home: np.ndarray) -> tuple:
    from pipeline.robot.execution import mesh_key

    lab_key = getattr(runner, "_pick_test_lab_key", None)
    if lab_key is None:  # the lab's settings (clearances, distances, limits), hashed once per runner
        import hashlib

        lab_key = runner._pick_test_lab_key = hashlib.sha1(runner.lab.model_dump_json().encode()).digest()
    meshes = runner.__dict__.setdefault("_pick_test_mesh_keys", {})  # id -> (arrays kept alive, key)
    hit = meshes.get((id(task.vertices), id(task.faces)))
    if hit is None or hit[0] is not task.vertices or hit[1] is not task.faces:
        hit = meshes[(id(task.vertices), id(task.faces))] = (task.vertices, task.faces,
                                                             mesh_key(task.vertices, task.faces))
    return (runner.scene.static_key(), lab_key, hit[2],
            np.ascontiguousarray(task.T_world_object_pick, float).tobytes(),
            np.ascontiguousarray(task.T_object_grasp, float).tobytes(), flip,
            np.ascontiguousarray(q_home, float).tobytes())


def _free_path(runner, q0: np.ndarray, T_world_tool: np.ndarray, clear: float) -> np.ndarray | None:
    """The checked configurations of a straight move if it is free in the scene as it is, else None."""
    Q = runner._linear_ok(q0, T_world_tool, clear)
    return None if Q is None else _checked(Q)


def _without_receiver(runner):
    """The scene with the receiver taken out for a moment (put back on exit)."""
    from contextlib import contextmanager

    @contextmanager
    def cm():
        hand = runner.scene.hand
        runner.scene.set_hand(None)
        try:
            yield
        finally:
            runner.scene.set_hand(hand)
    return cm()


def _variant(runner, task, flip: bool, q_home: np.ndarray, compute: bool = True) -> _Variant | None:
    """The approach half of one variant (remembered); None when not known and `compute` is False.
    Computed with no receiver in the scene."""
    from pipeline.robot.execution import PLANNING_MARGIN_M, grasp_width
    from pipeline.robot.kinematics import ik_all

    key = _variant_key(runner, task, flip, q_home)
    hit = _MEMO.get(key)
    if hit is not None:
        _MEMO.move_to_end(key)
        return hit
    if not compute:
        return None
    h = runner.h
    clear = h.min_hand_clearance_m + PLANNING_MARGIN_M
    T_og = task.T_object_grasp @ (make_T(rot_z(np.pi)) if flip else np.eye(4))
    opening = grasp_width(task.vertices, task.faces, T_og, runner.lab.gripper.max_opening_m)
    pre: list[np.ndarray] = []
    approach: list[np.ndarray | None] = []
    if opening <= runner.lab.gripper.max_opening_m:
        T_pick = task.T_world_object_pick @ T_og
        T_pre = T_pick @ make_T(None, (0, 0, -h.pregrasp_distance_m))
        with _without_receiver(runner):
            runner._reset_hold()
            cands = ik_all(runner._flange(T_pre), runner.limits, q_home)
            pre = [q for q, ok in zip(cands, runner._valid_many(np.array(cands), clear) if cands else []) if ok]
            pick_ok = bool(pre) and runner._any_valid_ik(T_pick, clear)
            approach = [_free_path(runner, q, T_pick, clear) if pick_ok else None for q in pre]
    hit = _MEMO[key] = _Variant(float(opening), pre, approach)
    if len(_MEMO) > _MEMO_SIZE:
        _MEMO.popitem(last=False)
    return hit


def _lift_paths(runner, task, flip: bool, v: _Variant, d: np.ndarray, compute: bool = True
                ) -> list[np.ndarray | None] | None:
    """Per approach of the variant, the checked configurations of its free straight lift by d (no
    receiver; remembered), None where not free; None altogether when not known and not `compute`."""
    from pipeline.robot.execution import PLANNING_MARGIN_M

    k = np.round(np.asarray(d, float), 9).tobytes()
    if k in v.lifts:
        return v.lifts[k]
    if not compute:
        return None
    out: list[np.ndarray | None] = [None] * len(v.pre)
    if any(a is not None for a in v.approach):
        clear = runner.h.min_hand_clearance_m + PLANNING_MARGIN_M
        T_og = task.T_object_grasp @ (make_T(rot_z(np.pi)) if flip else np.eye(4))
        T_lift = make_T(None, d) @ (task.T_world_object_pick @ T_og)  # as the search writes it, to the last bit
        with _without_receiver(runner):
            runner._set_held(task, inv_T(T_og))
            runner._set_opening(v.opening_m)
            try:
                if runner._any_valid_ik(T_lift, clear):
                    out = [None if a is None else _free_path(runner, a[-1], T_lift, clear) for a in v.approach]
            finally:
                runner._reset_hold()
    v.lifts[k] = out
    return out


def _answer(runner, task, q_home: np.ndarray, compute: bool) -> bool | None:
    if runner.scene.has_receiver:
        raise ValueError("the remembered pick test is for a scene without a receiver")
    lifts = runner._lift_offsets(task.T_world_object_pick @ task.T_object_grasp, task.target)
    unknown = False
    for flip in (False, True):
        v = _variant(runner, task, flip, q_home, compute)
        if v is None:
            unknown = True
            continue
        for d in lifts:
            paths = _lift_paths(runner, task, flip, v, d, compute)
            if paths is None:
                unknown = True
            elif any(p is not None for p in paths):
                return True
    return None if unknown else False


def pick_possible_without_receiver(runner, task, q_home: np.ndarray) -> bool:
    """`HandoverRunner.pick_possible` in a scene without a receiver, each straight move followed once
    per process."""
    return bool(_answer(runner, task, q_home, compute=True))


def pick_known(runner, task, q_home: np.ndarray) -> bool | None:
    """The remembered answer for this grasp and this receiver's lifts, or None where not all of it
    is remembered (nothing is computed)."""
    return _answer(runner, task, q_home, compute=False)


def receiver_pick(runner, task, q_home: np.ndarray, flip: bool, lifts, clear: float):
    """The pick the key-pose search finds with the receiver in the scene, from the remembered paths.

    `lifts`: the search's (index, displacement, T_world_tool) in its order. The search takes
    the first pre-grasp branch (in order) valid with the receiver whose straight approach is
    free, then the first lift from it that is free: a straight move is free with the
    receiver when it is free without it and every configuration the search checks along it
    is valid with it, so the remembered paths are checked again in two batches (nothing
    held; then held) instead of move by move. Returns the search's
    `(whether a pre-grasp branch is valid with the receiver, the search's
    (q_pre, q_grasp, q_lift, lift displacement or None) or None)`.
    """
    if runner.scene.hand is None:
        raise ValueError("receiver_pick needs the receiver as a hand volume in the scene")
    v = _variant(runner, task, flip, q_home)
    if not v.pre:
        return False, None
    runner._reset_hold()
    rows = [np.asarray(v.pre)] + [a for a in v.approach if a is not None]
    ok = runner._valid_many(np.vstack(rows), clear)
    n = len(v.pre)
    pre_ok = ok[:n]
    start, appr_ok = n, np.zeros(n, bool)
    for i, a in enumerate(v.approach):
        if a is not None:
            appr_ok[i] = bool(np.all(ok[start:start + len(a)]))
            start += len(a)
    usable = pre_ok & appr_ok
    if not np.any(usable):
        return bool(np.any(pre_ok)), None
    paths = [_lift_paths(runner, task, flip, v, d) for _, d, _ in lifts]
    T_og = task.T_object_grasp @ (make_T(rot_z(np.pi)) if flip else np.eye(4))
    batch, where = [], []
    for j, per in enumerate(paths):
        for i in np.flatnonzero(usable):
            if per[i] is not None:
                batch.append(per[i])
                where.append((i, j, len(per[i])))
    if not batch:
        return True, None
    runner._set_held(task, inv_T(T_og))
    runner._set_opening(v.opening_m)
    try:
        ok = runner._valid_many(np.vstack(batch), clear)
    finally:
        runner._reset_hold()
    lift_ok = np.zeros((n, len(lifts)), bool)
    start = 0
    for i, j, m in where:
        lift_ok[i, j] = bool(np.all(ok[start:start + m]))
        start += m
    for i in np.flatnonzero(usable):
        for j in np.flatnonzero(lift_ok[i]):
            k, d, _ = lifts[j]
            return True, (v.pre[i], v.approach[i][-1], paths[j][i][-1], None if k == 0 else tuple(float(x) for x in d))
    return True, None
