"""The five checks on a trial of this harness (`TrialResult`), live or loaded from a log.

The executed path is rebuilt from the record the same way the runner commanded it:
the free motions' joint waypoints (`Execution.joint_paths`) and the straight moves
(approach, lift, final approach, retreat) re-solved with the same IK path from the
recorded key poses, so a logged trial evaluates offline to the same numbers. The
gripper's opening follows the sequence (open on the way in, closed on the object
until the release, open on the way out). The receiver is the runner's hand volume at
the delivery target.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from pipeline.evaluation.checks import (
    CLEARANCE_TOLERANCE_M, closing_width, finger_usage_share, joint_motion_radii, path_clearance, reach_gap,
    stability_ok,
)
from pipeline.evaluation.records import TrialMetrics, make_metrics

#: The companion benchmark's reach sphere: radius and offset along the palm normal (metres).
REACH_RADIUS_M = 0.10
REACH_OFFSET_M = 0.12

_GEOMETRY: OrderedDict[tuple, object] = OrderedDict()


def object_geometry(spec):
    """The catalogue object's labelled geometry (mesh, surface samples), built once per recipe."""
    from pipeline.grasp.geometry import MeshGeometry
    from pipeline.objects import build_object_mesh

    om = build_object_mesh(spec)
    key = (spec.id, om.recipe_hash)
    g = _GEOMETRY.get(key)
    if g is None:
        g = _GEOMETRY[key] = MeshGeometry(om)
        if len(_GEOMETRY) > 64:
            _GEOMETRY.popitem(last=False)
    return g


@dataclass(frozen=True)
class PathSegment:
    """Joint configurations (N, 6) the robot passed through in order, at one gripper opening."""

    stage: str
    Q: np.ndarray
    opening_m: float


def _lift(keys, lift_height_m: float) -> tuple[float, float, float]:
    """The lift's displacement (world) as the runner recorded it; straight up when it did not."""
    d = getattr(keys, "lift_world_m", None)
    return (0.0, 0.0, lift_height_m) if d is None else tuple(float(x) for x in d)


def executed_segments(res, lab) -> list[PathSegment]:
    """The commanded joint path of a trial's execution, stage by stage, up to the stage that failed."""
    from pipeline.delivery.frames import inv_T, make_T
    from pipeline.robot.execution import grasp_variant
    from pipeline.robot.kinematics import JointLimits, LinearPathError, linear_ik_path

    e, choice, target = res.execution, res.grasp, res.target
    if e is None or e.key_poses is None or choice is None or target is None:
        return []
    keys = e.key_poses
    r, h = lab.robot, lab.handover
    limits = JointLimits(np.array(r.joint_lower_rad), np.array(r.joint_upper_rad))
    T_wb = lab.T_world_base()
    T_bw = inv_T(T_wb)
    T_fg = lab.gripper.T_flange_grasp()
    T_og = grasp_variant(np.asarray(choice.T_object_grasp, float), keys.flipped_grasp)
    T_pick = np.asarray(choice.T_world_object_pick, float)
    T_del_w = np.asarray(target.T_world_object, float) @ T_og
    targets = {
        "approach": T_bw @ T_pick @ T_og,
        "lift": T_bw @ make_T(None, _lift(keys, h.lift_height_m)) @ T_pick @ T_og,
        "final_approach": T_bw @ T_del_w,
        "retreat_move": T_bw @ make_T(None, h.retreat_distance_m * np.asarray(keys.approach_from_world)) @ T_del_w,
    }
    open_m, held_m = lab.gripper.max_opening_m, keys.opening_m

    def linear(q0, name):
        try:
            Q, _ = linear_ik_path(np.asarray(q0, float), targets[name] @ inv_T(T_fg), limits)
        except LinearPathError:
            return np.asarray(q0, float)[None]
        return np.vstack([np.asarray(q0, float)[None], Q])

    def joints(q0, stage):
        W = np.asarray(e.joint_paths.get(stage, []), float).reshape(-1, 6)
        return np.vstack([np.asarray(q0, float)[None], W])

    home = np.array(r.home_joints_rad, float)
    failed = e.failure_stage
    out: list[PathSegment] = []
    if failed == "plan" or "pick" not in e.joint_paths:
        return out
    out.append(PathSegment("pick", joints(home, "pick"), open_m))
    out.append(PathSegment("pick", linear(keys.pregrasp, "approach"), open_m))
    out.append(PathSegment("pick", linear(keys.grasp, "lift"), held_m))
    if failed == "pick" or "transfer" not in e.joint_paths:
        return out
    out.append(PathSegment("transfer", joints(keys.lift, "transfer"), held_m))
    out.append(PathSegment("transfer", linear(keys.predelivery, "final_approach"), held_m))
    if failed in ("transfer", "hold"):
        return out
    out.append(PathSegment("retreat", linear(keys.delivery, "retreat_move"), open_m))
    if "retreat" in e.joint_paths:
        start = out[-1].Q[-1]
        out.append(PathSegment("retreat", joints(start, "retreat"), open_m))
    return out


def segment_clearances(scene, segments: list[PathSegment], parts: tuple[str, ...], radii: np.ndarray,
                       tolerance_m: float = CLEARANCE_TOLERANCE_M):
    """(min, certified lower bound, samples) of the parts' clearance to the receiver over all segments.

    The segments' end configurations are measured first and the segments resolved
    closest first, so each is refined only where it may beat the minimum found so far.
    """
    ends = []
    for seg in segments:
        scene.set_opening(seg.opening_m)
        ends.append(float(np.min(scene.clearances(seg.Q[[0, -1]], parts))))
    ceiling = min(ends, default=float("inf"))
    lo = best = float("inf")
    n = 0
    for k in np.argsort(ends, kind="stable"):
        seg = segments[k]
        scene.set_opening(seg.opening_m)
        pc = path_clearance(lambda Q: scene.clearances(Q, parts), seg.Q, radii, tolerance_m, ceiling_m=ceiling)
        best, lo, n = min(best, pc.min_m), min(lo, pc.lower_bound_m), n + pc.samples
        ceiling = min(ceiling, pc.min_m)
        if best <= 0.0:
            break
    return best, lo, n


def _plan_flag(res) -> tuple[bool | None, str | None]:
    e = res.execution
    if res.failure_stage in ("plan", "grasp"):
        return False, res.failure
    if e is None:
        return None, None
    if e.key_poses is None:
        return False, e.failure
    fs = e.failure_stage
    if fs is not None and fs in e.planning_status and fs not in e.joint_paths:
        return False, e.failure
    return True, None


def evaluate_trial(res, lab, catalogue) -> TrialMetrics | None:
    """The five checks of one harness trial; None when no object reached grasp selection."""
    from pipeline.delivery.frames import inv_T, make_T, rot_z
    from pipeline.robot.collision import HandVolume
    from pipeline.robot.kinematics import fk
    from pipeline.robot.simulated_trial import make_scene

    choice = res.grasp
    if choice is None or res.object_id is None:
        return None
    reasons: dict[str, str] = {}
    flags: dict[str, bool | None] = {c: None for c in ("stability", "plan", "reach", "affordance", "safe")}
    e = res.execution
    max_open = float(lab.gripper.max_opening_m)
    plan_s = float(res.reasoning_s) + (0.0 if e is None else float(e.planning_time_s + e.ik_time_s))
    numbers: dict = {"max_opening_m": max_open, "plan_s": plan_s,
                     "exec_s": None if e is None else float(e.execution_time_s)}
    flags["plan"], why = _plan_flag(res)
    if why:
        reasons["plan"] = why
    if choice.T_object_grasp is None:
        return make_metrics(flags, reasons=reasons, **numbers)

    spec = catalogue[res.object_id]
    geometry = object_geometry(spec)
    T_og = np.asarray(choice.T_object_grasp, float)
    width = closing_width(geometry, T_og, max_open)
    flags["stability"] = stability_ok(width, max_open)
    if not flags["stability"]:
        reasons["stability"] = ("nothing between the pads" if width == 0 else
                                f"the object is {'wider than the opening' if not np.isfinite(width) else f'{width:.3f} m'}"
                                f" at the pads (gripper opens {max_open:.3f} m)")
    numbers["width_m"] = width
    region = choice.human_region
    if region in geometry.region_names:
        usage = geometry.sample_regions[:, geometry.region_names.index(region)]
        share, n_usage = finger_usage_share(geometry.samples, usage, T_og, min(width, max_open) if width > 0 else max_open)
        flags["affordance"] = n_usage == 0
        numbers["finger_usage_share"] = share
        if n_usage:
            reasons["affordance"] = f"the fingers hold the {region} ({share:.0%} of what they enclose)"

    target = res.target
    if e is not None and target is not None and e.key_poses is not None:
        keys = e.key_poses
        scene = make_scene(lab)
        scene.set_hand(HandVolume.from_hand(target.T_world_hand))
        segments = executed_segments(res, lab)
        if segments:
            radii = joint_motion_radii(lab.gripper.T_flange_grasp())
            g_min, g_lo, n_g = segment_clearances(scene, segments, scene.tool_parts, radii)
            arm = tuple(p for p in scene.robot_parts() if p not in scene.tool_parts)
            a_min, a_lo, n_a = segment_clearances(scene, segments, arm, radii)
            flags["safe"] = min(g_lo, a_lo) > 0.0
            numbers.update(min_gripper_hand_clearance_m=g_min, min_arm_hand_clearance_m=a_min,
                           clearance_lower_bound_m=min(g_lo, a_lo), clearance_tolerance_m=CLEARANCE_TOLERANCE_M,
                           path_samples=n_g + n_a)
            if not flags["safe"]:
                reasons["safe"] = (f"{'the gripper' if g_lo <= a_lo else 'the arm'} touches the receiver's hand or "
                                   f"forearm (clearance {min(g_min, a_min):.3f} m)")
        delivered = flags["plan"] and e.failure_stage not in ("pick", "transfer") and "transfer" in e.stage_times_s
        if delivered:
            flip = make_T(rot_z(np.pi)) if keys.flipped_grasp else np.eye(4)
            T_wo = (lab.T_world_base() @ fk(np.asarray(keys.delivery)) @ lab.gripper.T_flange_grasp()
                    @ inv_T(T_og @ flip))
            T_wh = np.asarray(target.T_world_hand, float)
            gap = reach_gap(geometry.mesh.vertices, geometry.mesh.faces, T_wo, T_wh[:3, 3], T_wh[:3, 2],
                            REACH_OFFSET_M, REACH_RADIUS_M)
            flags["reach"] = gap <= 0.0
            numbers["reach_gap_m"] = gap
            if gap > 0:
                reasons["reach"] = f"the delivered object is {gap:.3f} m from the reach sphere"
        elif flags["plan"]:
            flags["reach"] = False
            reasons["reach"] = f"the object was not delivered ({e.failure})"
    return make_metrics(flags, reasons=reasons, **numbers)
