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

from pipeline.delivery.frames import inv_T, make_T


_UNKNOWN = object()  # not followed yet


@dataclass
class _Variant:
    """One variant (the grasp or its twin) of one grasp at one resting pose, no receiver.

    `pre`: the pre-grasp IK branches free of collisions, in the search's order (nearest the
    start first); `pick_ik`: whether the grasp pose has a collision-free IK branch;
    `approach[i]`: the configurations checked along the free straight approach from
    `pre[i]` (the last at the grasp), None where it is not free; `lifts[d][i]`: those along
    the free straight lift by d from the end of approach i, None where not free;
    `lift_ik[d]`: whether the lifted pose has a collision-free IK branch. Each move is
    followed when first asked for (`_UNKNOWN` until then), as the search would.
    """

    opening_m: float
    T_og: np.ndarray
    pre: list[np.ndarray]
    pick_ik: bool
    approach: list = field(default_factory=list)
    lifts: dict[bytes, list] = field(default_factory=dict)
    lift_ik: dict[bytes, bool] = field(default_factory=dict)


_MEMO: OrderedDict[tuple, _Variant] = OrderedDict()
_MEMO_SIZE = 8_000


def _checked(Q: np.ndarray) -> np.ndarray:
    """The configurations of a straight move that `HandoverRunner._linear_ok` checks."""
    return np.vstack([Q[::2], Q[-1:]])


def _variant_key(runner, task, flip: bool, q_home: np.ndarray) -> tuple:
    from pipeline.robot.execution import mesh_key

    return (runner.scene.static_key(), runner.lab_key, mesh_key(task.vertices, task.faces),
            np.ascontiguousarray(task.T_world_object_pick, float).tobytes(),
            np.ascontiguousarray(task.T_object_grasp, float).tobytes(), flip,
            np.ascontiguousarray(q_home, float).tobytes())


def _free_path(runner, q0: np.ndarray, T_world_tool: np.ndarray, clear: float) -> np.ndarray | None:
    """The checked configurations of a straight move if it is free in the scene as it is, else None."""
    Q = runner._linear_ok(q0, T_world_tool, clear)
    return None if Q is None else _checked(Q)


class _WithoutReceiver:
    """The scene with the receiver taken out for a moment (put back on exit)."""

    def __init__(self, runner):
        self.scene, self.state = runner.scene, runner.scene.receiver_state()

    def __enter__(self):
        self.scene.set_hand(None)

    def __exit__(self, *exc):
        self.scene.restore_receiver(self.state)


def _clear(runner) -> float:
    from pipeline.robot.execution import PLANNING_MARGIN_M

    return runner.h.min_hand_clearance_m + PLANNING_MARGIN_M


def _variant(runner, task, flip: bool, q_home: np.ndarray, compute: bool = True) -> _Variant | None:
    """One variant's pre-grasp branches (remembered); None when not known and `compute` is False."""
    from pipeline.robot.execution import grasp_variant, grasp_width
    from pipeline.robot.kinematics import ik_all

    key = _variant_key(runner, task, flip, q_home)
    hit = _MEMO.get(key)
    if hit is not None:
        _MEMO.move_to_end(key)
        return hit
    if not compute:
        return None
    clear = _clear(runner)
    T_og = grasp_variant(task.T_object_grasp, flip)
    opening = grasp_width(task.vertices, task.faces, T_og, runner.lab.gripper.max_opening_m)
    pre: list[np.ndarray] = []
    pick_ik = False
    if opening <= runner.lab.gripper.max_opening_m:
        T_pick = task.T_world_object_pick @ T_og
        T_pre = T_pick @ make_T(None, (0, 0, -runner.h.pregrasp_distance_m))
        with _WithoutReceiver(runner):
            runner._reset_hold()
            cands = ik_all(runner._flange(T_pre), runner.limits, q_home)
            pre = [q for q, ok in zip(cands, runner._valid_many(np.array(cands), clear) if cands else []) if ok]
            pick_ik = bool(pre) and runner._any_valid_ik(T_pick, clear)
    hit = _MEMO[key] = _Variant(float(opening), T_og, pre, pick_ik, [_UNKNOWN] * len(pre))
    if len(_MEMO) > _MEMO_SIZE:
        _MEMO.popitem(last=False)
    return hit


def _approach(runner, task, v: _Variant, i: int, compute: bool = True):
    """The free straight approach from pre-grasp branch i (checked configurations) or None;
    `_UNKNOWN` when not followed yet and not `compute`."""
    a = v.approach[i]
    if a is _UNKNOWN and compute:
        if not v.pick_ik:
            a = None
        else:
            with _WithoutReceiver(runner):
                runner._reset_hold()
                a = _free_path(runner, v.pre[i], task.T_world_object_pick @ v.T_og, _clear(runner))
        v.approach[i] = a
    return a


def _lift(runner, task, v: _Variant, i: int, d: np.ndarray, compute: bool = True):
    """The free straight lift by d from the end of approach i (checked configurations) or None;
    `_UNKNOWN` when not followed yet and not `compute`."""
    k = np.round(np.asarray(d, float), 9).tobytes()
    per = v.lifts.setdefault(k, [_UNKNOWN] * len(v.pre))
    if per[i] is not _UNKNOWN or not compute:
        return per[i]
    a = _approach(runner, task, v, i)
    if a is None:
        per[i] = None
        return None
    T_lift = make_T(None, d) @ (task.T_world_object_pick @ v.T_og)  # as the search writes it, to the last bit
    clear = _clear(runner)
    with _WithoutReceiver(runner):
        runner._set_held(task, inv_T(v.T_og))
        runner._set_opening(v.opening_m)
        try:
            if k not in v.lift_ik:
                v.lift_ik[k] = runner._any_valid_ik(T_lift, clear)
            per[i] = _free_path(runner, a[-1], T_lift, clear) if v.lift_ik[k] else None
        finally:
            runner._reset_hold()
    return per[i]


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
        for i in range(len(v.pre)):
            for d in lifts:
                path = _lift(runner, task, v, i, d, compute)
                if path is _UNKNOWN:
                    unknown = True
                elif path is not None:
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
    """The pick the key-pose search finds with the receiver in the scene, from the remembered moves.

    `lifts`: the search's (index, displacement, T_world_tool) in its order. The search takes
    the first pre-grasp branch (in order) valid with the receiver whose straight approach is
    free, then the first lift from it that is free: a straight move is free with the
    receiver when it is free without it and every configuration the search checks along it
    is valid with it. So branch by branch, the remembered approach is checked again with
    the receiver in one batch (with its pre-grasp), then the remembered lifts in one.
    Returns `(whether a pre-grasp branch is valid with the receiver, the search's
    (q_pre, q_grasp, q_lift, lift displacement or None) or None)`.
    """
    if runner.scene.hand is None:
        raise ValueError("receiver_pick needs the receiver as a hand volume in the scene")
    v = _variant(runner, task, flip, q_home)
    if not v.pre:
        return False, None
    runner._reset_hold()
    pre_ok = runner._valid_many(np.asarray(v.pre), clear)
    if not np.any(pre_ok):
        return False, None
    for i in np.flatnonzero(pre_ok):
        a = _approach(runner, task, v, i)
        if a is None:
            continue
        runner._reset_hold()
        if not np.all(runner._valid_many(a, clear)):
            continue
        paths = [_lift(runner, task, v, i, d) for _, d, _ in lifts]
        todo = [j for j, p in enumerate(paths) if p is not None]
        if not todo:
            continue
        runner._set_held(task, inv_T(v.T_og))
        runner._set_opening(v.opening_m)
        try:
            ok = runner._valid_many(np.vstack([paths[j] for j in todo]), clear)
        finally:
            runner._reset_hold()
        start = 0
        for j in todo:
            m = len(paths[j])
            if np.all(ok[start:start + m]):
                k, d, _ = lifts[j]
                return True, (v.pre[i], a[-1], paths[j][-1], None if k == 0 else tuple(float(x) for x in d))
            start += m
    return True, None
