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
    """One variant (the grasp or its twin) of one grasp at one resting pose, no receiver."""

    opening_m: float
    ends: list[np.ndarray]  # joint configurations at the grasp, after a free straight approach
    lifts: dict[bytes, bool] = field(default_factory=dict)  # lift displacement -> some end lifts free


_MEMO: OrderedDict[tuple, _Variant] = OrderedDict()
_MEMO_SIZE = 50_000


def _variant_key(runner, task, flip: bool) -> tuple:
    from pipeline.robot.execution import mesh_key

    lab_key = getattr(runner, "_pick_test_lab_key", None)
    if lab_key is None:  # the lab's settings (clearances, distances, limits), hashed once per runner
        import hashlib

        lab_key = runner._pick_test_lab_key = hashlib.sha1(runner.lab.model_dump_json().encode()).digest()
    return (runner.scene.static_key(), lab_key, mesh_key(task.vertices, task.faces),
            np.ascontiguousarray(task.T_world_object_pick, float).tobytes(),
            np.ascontiguousarray(task.T_object_grasp, float).tobytes(), flip)


def _variant(runner, task, flip: bool, compute: bool = True) -> _Variant | None:
    """The approach half of one variant (remembered); None when not known and `compute` is False."""
    from pipeline.robot.execution import PLANNING_MARGIN_M, grasp_width
    from pipeline.robot.kinematics import ik_all

    key = _variant_key(runner, task, flip)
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
    ends: list[np.ndarray] = []
    if opening <= runner.lab.gripper.max_opening_m:
        T_pick = task.T_world_object_pick @ T_og
        T_pre = T_pick @ make_T(None, (0, 0, -h.pregrasp_distance_m))
        runner._reset_hold()
        pre = ik_all(runner._flange(T_pre), runner.limits, np.zeros(6))
        pre = [q for q, ok in zip(pre, runner._valid_many(np.array(pre), clear) if pre else []) if ok]
        if pre and runner._any_valid_ik(T_pick, clear):
            for q_pre in pre:
                Qa = runner._linear_ok(q_pre, T_pick, clear)
                if Qa is not None:
                    ends.append(np.array(Qa[-1]))
    hit = _MEMO[key] = _Variant(float(opening), ends)
    if len(_MEMO) > _MEMO_SIZE:
        _MEMO.popitem(last=False)
    return hit


def _lift_free(runner, task, flip: bool, v: _Variant, d: np.ndarray, compute: bool = True) -> bool | None:
    """Whether some approach end of the variant lifts by d along a free straight move (remembered)."""
    from pipeline.robot.execution import PLANNING_MARGIN_M

    k = np.round(np.asarray(d, float), 9).tobytes()
    if k in v.lifts:
        return v.lifts[k]
    if not compute:
        return None
    ok = False
    if v.ends:
        clear = runner.h.min_hand_clearance_m + PLANNING_MARGIN_M
        T_og = task.T_object_grasp @ (make_T(rot_z(np.pi)) if flip else np.eye(4))
        T_lift = make_T(None, d) @ task.T_world_object_pick @ T_og
        runner._set_held(task, inv_T(T_og))
        runner._set_opening(v.opening_m)
        try:
            ok = runner._any_valid_ik(T_lift, clear) and any(
                runner._linear_ok(q, T_lift, clear) is not None for q in v.ends)
        finally:
            runner._reset_hold()
    v.lifts[k] = bool(ok)
    return bool(ok)


def _answer(runner, task, compute: bool) -> bool | None:
    if runner.scene.has_receiver:
        raise ValueError("the remembered pick test is for a scene without a receiver")
    T_pick = task.T_world_object_pick @ task.T_object_grasp
    lifts = runner._lift_offsets(T_pick, task.target)
    unknown = False
    for flip in (False, True):
        v = _variant(runner, task, flip, compute)
        if v is None:
            unknown = True
            continue
        for d in lifts:
            ok = _lift_free(runner, task, flip, v, d, compute)
            if ok:
                return True
            unknown |= ok is None
    return None if unknown else False


def pick_possible_without_receiver(runner, task) -> bool:
    """`HandoverRunner.pick_possible` in a scene without a receiver, each straight move followed once
    per process."""
    return bool(_answer(runner, task, compute=True))


def pick_known(runner, task) -> bool | None:
    """The remembered answer for this grasp and this receiver's lifts, or None where not all of it
    is remembered (nothing is computed)."""
    return _answer(runner, task, compute=False)
