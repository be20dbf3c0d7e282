"""The five checks on a recorded `handover.trial.v1` trial of the companion benchmark (R2HandoverSim).

Such a record gives the object and usage volumes as boxes (object frame), the hand as
boxes (world), the palm centre and normal, the grasp `T_object_gripper`, the target
tool pose, and the planned and executed UR5e joint paths. The robot is this project's
UR5e model with the lab's 2F-85 tool frame. The records place the robot base above
their world origin without saying where: the mounting is solved as the translation
that puts the planned path's last tool pose on the target pose, so on these records
the plan check tests the orientation reached, the IK and the path, not the position.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.evaluation.checks import (
    CLEARANCE_TOLERANCE_M, closing_width, finger_usage_share, joint_motion_radii, path_clearance, reach_gap,
    rotation_error_rad, stability_ok,
)
from pipeline.evaluation.records import TrialMetrics, make_metrics

RECORDED_SCHEMA = "handover.trial.v1"
#: The planned path's last tool orientation must be within this of the target.
PLAN_ROTATION_TOLERANCE_RAD = np.radians(2.0)


class RecordedTrialError(ValueError):
    """A recorded trial that cannot be read; the message names the file and the field."""


@dataclass(frozen=True)
class RecordedBox:
    center: np.ndarray
    half_extents: np.ndarray
    rotation: np.ndarray
    label: str

    def matrix(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = self.rotation, self.center
        return T


@dataclass(frozen=True)
class RecordedTrial:
    """One `handover.trial.v1` record (metres, seconds, radians)."""

    id: str
    object_id: str
    variant: str
    split: str | None
    T_object_gripper: np.ndarray
    target_T_world_gripper: np.ndarray
    object_boxes: tuple[RecordedBox, ...]
    usage_boxes: tuple[RecordedBox, ...]
    hand_boxes_world: tuple[RecordedBox, ...]
    palm_position_world: np.ndarray
    palm_normal_world: np.ndarray
    reach_offset_m: float
    reach_radius_m: float
    max_opening_m: float
    dt_s: float
    planned_joints: np.ndarray
    executed_joints: np.ndarray


def is_recorded_trial(data: object) -> bool:
    """Whether parsed JSON is a companion-benchmark trial (as opposed to a TrialResult)."""
    return isinstance(data, dict) and data.get("schema_version") == RECORDED_SCHEMA and "executed_joints" in data


def _array(data: dict, key: str, shape: tuple, where: str) -> np.ndarray:
    if key not in data:
        raise RecordedTrialError(f"{where}: missing field {key!r}")
    try:
        a = np.asarray(data[key], float)
    except (TypeError, ValueError):
        raise RecordedTrialError(f"{where}: field {key!r} is not an array of numbers") from None
    if len(shape) != a.ndim or any(s is not None and s != n for s, n in zip(shape, a.shape)):
        want = " x ".join("N" if s is None else str(s) for s in shape)
        raise RecordedTrialError(f"{where}: field {key!r} must be {want}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise RecordedTrialError(f"{where}: field {key!r} holds a non-finite number")
    return a


def _number(data: dict, key: str, where: str, positive: bool = True) -> float:
    v = data.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or (positive and v <= 0):
        raise RecordedTrialError(f"{where}: field {key!r} must be a {'positive ' if positive else ''}number, got {v!r}")
    return float(v)


def _boxes(data: dict, key: str, where: str) -> tuple[RecordedBox, ...]:
    items = data.get(key)
    if not isinstance(items, list):
        raise RecordedTrialError(f"{where}: field {key!r} must be a list of boxes")
    out = []
    for i, b in enumerate(items):
        w = f"{where}: {key}[{i}]"
        if not isinstance(b, dict):
            raise RecordedTrialError(f"{w} must be an object")
        R = _array(b, "rotation", (3, 3), w)
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-5) or np.linalg.det(R) < 0:
            raise RecordedTrialError(f"{w}: field 'rotation' is not a proper rotation")
        h = _array(b, "half_extents", (3,), w)
        if np.any(h <= 0):
            raise RecordedTrialError(f"{w}: field 'half_extents' must be positive")
        out.append(RecordedBox(_array(b, "center", (3,), w), h, R, str(b.get("label", ""))))
    return tuple(out)


def parse_recorded_trial(data: dict, where: str = "trial") -> RecordedTrial:
    """Validate and read a parsed `handover.trial.v1` record; errors name the field."""
    if not isinstance(data, dict):
        raise RecordedTrialError(f"{where}: expected a JSON object")
    if data.get("schema_version") != RECORDED_SCHEMA:
        raise RecordedTrialError(f"{where}: field 'schema_version' must be {RECORDED_SCHEMA!r}, "
                                 f"got {data.get('schema_version')!r}")
    if data.get("units", "m") != "m":
        raise RecordedTrialError(f"{where}: field 'units' must be 'm', got {data.get('units')!r}")
    planned = _array(data, "planned_joints", (None, 6), where)
    executed = _array(data, "executed_joints", (None, 6), where)
    if len(planned) == 0 or len(executed) == 0:
        raise RecordedTrialError(f"{where}: planned_joints and executed_joints need at least one configuration")
    return RecordedTrial(
        id=str(data.get("id", Path(where).stem)),
        object_id=str(data.get("object_id", "")),
        variant=str(data.get("variant", "")),
        split=data.get("split"),
        T_object_gripper=_array(data, "T_object_gripper", (4, 4), where),
        target_T_world_gripper=_array(data, "target_T_world_gripper", (4, 4), where),
        object_boxes=_boxes(data, "object_boxes", where),
        usage_boxes=_boxes(data, "usage_boxes", where),
        hand_boxes_world=_boxes(data, "hand_boxes_world", where),
        palm_position_world=_array(data, "palm_position_world", (3,), where),
        palm_normal_world=_array(data, "palm_normal_world", (3,), where),
        reach_offset_m=_number(data, "reach_offset_m", where, positive=False),
        reach_radius_m=_number(data, "reach_radius_m", where),
        max_opening_m=_number(data, "max_opening_m", where),
        dt_s=_number(data, "dt_s", where),
        planned_joints=planned,
        executed_joints=executed,
    )


def load_recorded_trial(path: str | Path) -> RecordedTrial:
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise RecordedTrialError(f"{p}: cannot read the trial ({exc})") from None
    return parse_recorded_trial(data, str(p))


def _geometry(trial: RecordedTrial):
    from pipeline.grasp.geometry import BoxGeometry, OrientedBox

    boxes = [OrientedBox(b.center, b.half_extents, b.rotation, b.label or f"box{i}")
             for i, b in enumerate(trial.object_boxes)]
    usage = [OrientedBox(b.center, b.half_extents, b.rotation, b.label) for b in trial.usage_boxes]
    return BoxGeometry(trial.object_id or trial.id, boxes, {"usage": usage}, n_samples=20000)


def evaluate_recorded(trial: RecordedTrial, T_flange_grasp: np.ndarray | None = None) -> TrialMetrics:
    """The five checks of a recorded companion-benchmark trial (see the module docstring)."""
    from pipeline.delivery.frames import inv_T
    from pipeline.lab import GripperConfig
    from pipeline.robot.collision import CollisionScene
    from pipeline.robot.kinematics import HARDWARE_LIMIT, JointLimits, fk, ik_all

    T_fg = GripperConfig().T_flange_grasp() if T_flange_grasp is None else np.asarray(T_flange_grasp, float)
    flags: dict[str, bool | None] = {}
    reasons: dict[str, str] = {}
    numbers: dict = {"max_opening_m": trial.max_opening_m, "source": RECORDED_SCHEMA,
                     "exec_s": (len(trial.executed_joints) - 1) * trial.dt_s}
    geometry = _geometry(trial)
    T_og = trial.T_object_gripper

    # stability
    width = closing_width(geometry, T_og, trial.max_opening_m)
    numbers["width_m"] = width
    flags["stability"] = stability_ok(width, trial.max_opening_m)
    if not flags["stability"]:
        reasons["stability"] = f"width at the pads {width:.3f} m (gripper opens {trial.max_opening_m:.3f} m)"
    opening = min(width, trial.max_opening_m) if width > 0 else trial.max_opening_m

    # the robot's mounting, from the planned path's end and its target
    T_target = trial.target_T_world_gripper
    T_base_tool_end = fk(trial.planned_joints[-1]) @ T_fg
    T_world_base = np.eye(4)
    T_world_base[:3, 3] = T_target[:3, 3] - T_base_tool_end[:3, 3]

    scene = CollisionScene(T_world_base, T_fg, np.full(3, -1e3), np.full(3, -1e3 + 1e-3), opening_m=opening)
    scene.set_hand_boxes([(b.matrix(), 2 * b.half_extents) for b in trial.hand_boxes_world])
    radii = joint_motion_radii(T_fg)
    parts = scene.robot_parts()

    # plan: full-pose IK of the target, the planned path ends there and stays clear of the hand
    limits = JointLimits(np.full(6, -HARDWARE_LIMIT), np.full(6, HARDWARE_LIMIT))
    T_base_flange = inv_T(T_world_base) @ T_target @ inv_T(T_fg)
    has_ik = len(ik_all(T_base_flange, limits, trial.planned_joints[-1])) > 0
    rot_err = rotation_error_rad(T_base_tool_end[:3, :3], T_target[:3, :3])
    in_limits = bool(np.all(limits.contains(trial.planned_joints)))
    planned = path_clearance(lambda Q: scene.clearances(Q, parts), trial.planned_joints, radii)
    flags["plan"] = has_ik and rot_err <= PLAN_ROTATION_TOLERANCE_RAD and in_limits and planned.lower_bound_m > 0
    if not flags["plan"]:
        why = [w for w, bad in (("no IK for the target pose", not has_ik),
                                (f"the path ends {np.degrees(rot_err):.1f} deg off the target", rot_err > PLAN_ROTATION_TOLERANCE_RAD),
                                ("the path leaves the joint limits", not in_limits),
                                ("the planned path touches the hand", planned.lower_bound_m <= 0)) if bad]
        reasons["plan"] = "; ".join(why)

    # reach: the object where the executed path ends
    T_wo = T_world_base @ fk(trial.executed_joints[-1]) @ T_fg @ inv_T(T_og)
    gap = reach_gap(geometry.mesh.vertices, geometry.mesh.faces, T_wo, trial.palm_position_world,
                    trial.palm_normal_world, trial.reach_offset_m, trial.reach_radius_m, solid_boxes=geometry.boxes)
    flags["reach"] = gap <= 0.0
    numbers["reach_gap_m"] = gap
    if gap > 0:
        reasons["reach"] = f"the delivered object is {gap:.3f} m from the reach sphere"

    # affordance
    usage = geometry.sample_regions[:, 0]
    share, n_usage = finger_usage_share(geometry.samples, usage, T_og, opening)
    flags["affordance"] = n_usage == 0 if trial.usage_boxes else None
    numbers["finger_usage_share"] = share
    if n_usage:
        reasons["affordance"] = f"the fingers hold the usage region ({share:.0%} of what they enclose)"

    # safe: gripper and arm along the executed path
    g = path_clearance(lambda Q: scene.clearances(Q, scene.tool_parts), trial.executed_joints, radii)
    arm = tuple(p for p in parts if p not in scene.tool_parts)
    a = path_clearance(lambda Q: scene.clearances(Q, arm), trial.executed_joints, radii)
    flags["safe"] = min(g.lower_bound_m, a.lower_bound_m) > 0.0
    numbers.update(min_gripper_hand_clearance_m=g.min_m, min_arm_hand_clearance_m=a.min_m,
                   clearance_lower_bound_m=min(g.lower_bound_m, a.lower_bound_m),
                   clearance_tolerance_m=CLEARANCE_TOLERANCE_M, path_samples=g.samples + a.samples)
    if not flags["safe"]:
        reasons["safe"] = f"the robot touches the hand along the executed path (clearance {min(g.min_m, a.min_m):.3f} m)"
    return make_metrics(flags, reasons=reasons, **numbers)
