"""Pick -> transfer -> hold -> release -> retreat on any Robot backend, with per-stage times.

Input is plain data: the grasp as `T_object_grasp` (4x4), the object mesh (object
frame), where the object rests, and the DeliveryTarget. IK picks a branch for every
key pose up front (both symmetric grasps of the parallel jaw are tried), the free
motions go straight in joint space when that is clear and are planned by OMPL when it
is not, straight moves do the approach, lift, final approach and retreat, and the
release follows the force rule: the gripper opens once the receiver's pull exceeds
`release_force_n`. Each stage reports a `StageEvent` as it starts, finishes or fails,
so a caller's log holds what happened even when a trial is cut short.
"""
from __future__ import annotations

import functools
import hashlib
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from pipeline.delivery.frames import inv_T, make_T, rot_z, transform_points
from pipeline.delivery.target import DeliveryTarget
from pipeline.robot.collision import CollisionScene, HandVolume
from pipeline.robot.interface import Robot, RobotFault
from pipeline.robot.kinematics import JointLimits, LinearPathError, fk, ik_all, ik_wrapped, linear_ik_path
from pipeline.robot.planner import JointPlanner, PlanResult, densify, seed_for
from pipeline.robot.safety import SafetyViolation

STAGES: tuple[str, ...] = ("pick", "transfer", "hold", "release", "retreat")
PLANNING_MARGIN_M = 0.01  # planned paths keep this much more than the envelope's clearance
HOLD_POLL_S = 0.008  # force-torque polling period while holding (UR control period)
VIA_DISTANCES_M = (0.15, 0.30)  # how far out a two-segment path may come in from
UP = (0.0, 0.0, 1.0)


@dataclass(frozen=True)
class StageTime:
    name: str
    start_s: float
    motion_s: float
    planning_s: float


StageStatus = Literal["started", "finished", "failed"]


@dataclass(frozen=True)
class StageEvent:
    """One step of a handover as it happens: a stage started, finished or failed.

    `robot_time_s` is the robot's clock since the handover began; `detail` holds what
    the stage measured (planning time and status, clearance so far, the failure).
    """

    stage: str
    status: StageStatus
    robot_time_s: float
    detail: dict


@dataclass(frozen=True)
class KeyPoses:
    """Chosen joint configurations of the key poses (rad), the grasp variant used, the
    unit direction (world) the final approach starts from and the lift's displacement
    (world, metres; None: straight up by the lab's `lift_height_m`)."""

    flipped_grasp: bool
    opening_m: float
    pregrasp: tuple[float, ...]
    grasp: tuple[float, ...]
    lift: tuple[float, ...]
    predelivery: tuple[float, ...]
    delivery: tuple[float, ...]
    approach_from_world: tuple[float, float, float] = (0.0, 0.0, 1.0)
    lift_world_m: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class Execution:
    """What the robot did in one handover (seconds, metres).

    `stage_times_s` holds each stage's robot time (motion, gripper, waiting);
    planning and IK times are measured separately on this computer.
    `min_clearance_m` is the smallest gripper-to-hand distance over the motion up to
    the release (the final approach included); `min_clearance_before_final_m` the
    same before the final approach starts. `planning_status` says per free motion
    whether it went straight ("direct") or how OMPL's query ended.
    """

    success: bool
    failure_stage: str | None
    failure: str | None
    backend: str
    stages: tuple[StageTime, ...]
    stage_times_s: dict[str, float]
    planning_time_s: float
    ik_time_s: float
    execution_time_s: float
    total_time_s: float
    min_clearance_m: float | None
    min_clearance_before_final_m: float | None
    release_force_n: float | None
    released_to_receiver: bool
    key_poses: KeyPoses | None
    joint_paths: dict[str, list[tuple[float, ...]]] = field(default_factory=dict)
    refused_commands: tuple[str, ...] = ()
    planning_status: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class HandoverTask:
    T_object_grasp: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray
    T_world_object_pick: np.ndarray
    target: DeliveryTarget


def upright_tip_angle_deg(vertices: np.ndarray, faces: np.ndarray) -> float:
    """How far (deg) the object, standing on its lowest face in its own frame, can tilt before it tips.

    0 when the centre of mass lies outside the support polygon (it falls over).
    """
    import trimesh
    from scipy.spatial import ConvexHull, QhullError

    mesh = trimesh.Trimesh(vertices, faces, process=False)
    v = np.asarray(vertices, float)
    zmin = float(v[:, 2].min())
    base = v[v[:, 2] <= zmin + 0.002, :2]
    try:
        hull = ConvexHull(base)
    except (QhullError, ValueError):
        return 0.0
    com = mesh.center_mass if mesh.is_watertight else v.mean(axis=0)
    inside = -(hull.equations[:, :2] @ com[:2] + hull.equations[:, 2])
    if inside.min() <= 0:
        return 0.0
    return float(np.degrees(np.arctan2(inside.min(), max(com[2] - zmin, 1e-6))))


def mesh_key(vertices: np.ndarray, faces: np.ndarray) -> bytes:
    """A digest of a mesh's arrays: what caches of per-object geometry are keyed by."""
    v = np.ascontiguousarray(vertices, float)
    f = np.ascontiguousarray(faces, np.int64)
    return hashlib.sha1(v.tobytes() + b"|" + f.tobytes()).digest()


_RESTING: OrderedDict[tuple, np.ndarray] = OrderedDict()


def resting_pose(
    vertices: np.ndarray,
    faces: np.ndarray,
    xy: tuple[float, float],
    yaw_rad: float,
    table_height_m: float,
    min_tip_deg: float = 12.0,
) -> np.ndarray:
    """`T_world_object` of the object lying on the table at a slot.

    Stands in the catalogue's own orientation (+Z up) when that is stable enough to be
    set down (it tips only beyond `min_tip_deg`), otherwise in its most probable stable
    pose (trimesh); then turned by the slot's yaw, centred on the slot, lowest point on
    the table top. Remembered per mesh and slot (the stable-pose search is the slow part).
    """
    key = (mesh_key(vertices, faces), float(xy[0]), float(xy[1]), float(yaw_rad), float(table_height_m), float(min_tip_deg))
    hit = _RESTING.get(key)
    if hit is None:
        hit = _resting_pose(vertices, faces, xy, yaw_rad, table_height_m, min_tip_deg)
        _RESTING[key] = hit
        if len(_RESTING) > 256:
            _RESTING.popitem(last=False)
    return hit.copy()


def _resting_pose(vertices, faces, xy, yaw_rad, table_height_m, min_tip_deg) -> np.ndarray:
    import trimesh

    v = np.asarray(vertices, float)
    if upright_tip_angle_deg(v, faces) >= min_tip_deg:
        T_rest = np.eye(4)
    else:
        poses, prob = trimesh.Trimesh(v, faces, process=False).compute_stable_poses(sigma=0.0, n_samples=1)
        T_rest = poses[int(np.argmax(prob))] if len(poses) else np.eye(4)
        T_rest = make_T(T_rest[:3, :3])
    T = make_T(rot_z(yaw_rad)) @ T_rest
    w = transform_points(T, v)
    centre = (w[:, :2].min(axis=0) + w[:, :2].max(axis=0)) / 2.0
    T[:3, 3] = (xy[0] - centre[0], xy[1] - centre[1], table_height_m - float(w[:, 2].min()) + 1e-4)
    return T


_RAY_MESHES: OrderedDict[bytes, object] = OrderedDict()


def _ray_mesh(vertices: np.ndarray, faces: np.ndarray):
    """The object's trimesh (object frame) with its ray intersector, built once per mesh."""
    import trimesh

    key = mesh_key(vertices, faces)
    mesh = _RAY_MESHES.get(key)
    if mesh is None:
        mesh = trimesh.Trimesh(np.asarray(vertices, float), np.asarray(faces), process=False)
        _RAY_MESHES[key] = mesh
        if len(_RAY_MESHES) > 32:
            _RAY_MESHES.popitem(last=False)
    else:
        _RAY_MESHES.move_to_end(key)
    return mesh


def pad_contact_width(vertices: np.ndarray, faces: np.ndarray, T_object_grasp: np.ndarray, opening_m: float) -> float | None:
    """Where the closing pads meet the object: rays from both pads inwards over the pad window.

    Returns the distance between the innermost contacts along the closing axis (the
    opening the fingers stop at), or None when the pads close on nothing. The rays are
    cast in the object frame against a mesh built once per object.
    """
    from pipeline.gripper import ROBOTIQ_2F85

    mesh = _ray_mesh(vertices, faces)
    T_og = np.asarray(T_object_grasp, float)
    x0, x1, z0, z1 = ROBOTIQ_2F85.pad_window()
    xs, zs = np.meshgrid(np.linspace(x0, x1, 7), np.linspace(z0, z1, 9))
    n = xs.size
    half = opening_m / 2.0
    origins = np.vstack([
        np.column_stack([xs.ravel(), np.full(n, half), zs.ravel()]),
        np.column_stack([xs.ravel(), np.full(n, -half), zs.ravel()]),
    ])
    dirs = np.vstack([np.tile([0.0, -1.0, 0.0], (n, 1)), np.tile([0.0, 1.0, 0.0], (n, 1))])
    locs, idx, _ = mesh.ray.intersects_location(transform_points(T_og, origins), dirs @ T_og[:3, :3].T,
                                                multiple_hits=False)
    if len(idx) == 0:
        return None
    y = transform_points(inv_T(T_og), locs)[:, 1]
    top, bottom = y[idx < n], y[idx >= n]
    if top.size == 0 or bottom.size == 0:
        return None
    top, bottom = top[top > -half], bottom[bottom < half]
    if top.size == 0 or bottom.size == 0:
        return None
    return float(np.max(top) - np.min(bottom))


_WIDTHS: OrderedDict[tuple, float] = OrderedDict()


def grasp_width(vertices: np.ndarray, faces: np.ndarray, T_object_grasp: np.ndarray, max_opening_m: float) -> float:
    """Opening the fingers stop at when closing on the object (the maximum if they miss it).

    Remembered per mesh, grasp and opening: the same candidates come back trial after trial.
    """
    key = (mesh_key(vertices, faces), np.ascontiguousarray(T_object_grasp, float).tobytes(), float(max_opening_m))
    hit = _WIDTHS.get(key)
    if hit is None:
        w = pad_contact_width(vertices, faces, T_object_grasp, max_opening_m)
        hit = _WIDTHS[key] = max_opening_m if w is None else w
        if len(_WIDTHS) > 20000:
            _WIDTHS.popitem(last=False)
    return hit


# Folded arm postures (elbow, wrist 1, wrist 2; shoulder straight up) from which a full
# turn of the base keeps the tool inside the lab's workspace box and clear of the table:
# the long base turns that IK branches at the slots ask for go through them.
TUCKED_POSTURES_RAD: tuple[tuple[float, float, float], ...] = (
    (2.0, -0.5, -1.57), (1.8, 0.0, -1.57), (2.2, -1.0, -1.57), (2.2, -3.5, 1.57),
)
SHOULDER_UP_RAD = -1.57


def joint_detours(q_start, q_goal, home=None, ends=(), starts=()) -> list[np.ndarray]:
    """Joint-space intermediate configurations (K, 6) for paths the straight line and the
    tool-space detours miss, in order of preference.

    The midpoint with the shoulder raised, the base turned first or last, the home
    configuration, and the arm folded (`TUCKED_POSTURES_RAD`) while the base turns, also
    followed by the goal approached from further out (`ends`) or preceded by the raised
    start (`starts`). Only candidates: the planner checks each like any path.
    """
    q0, q1 = np.asarray(q_start, float), np.asarray(q_goal, float)
    out: list[np.ndarray] = []
    for lift in (0.4, 0.8):
        m = (q0 + q1) / 2.0
        m[1] -= lift  # shoulder up, elbow turned back by as much
        m[2] += lift
        out.append(m[None])
    out += [np.array([[q1[0], *q0[1:]]]), np.array([[q0[0], *q1[1:]]])]
    if home is not None:
        h = np.asarray(home, float)
        if np.max(np.abs(h - q0)) > 1e-6 and np.max(np.abs(h - q1)) > 1e-6:
            out.append(h[None])
    tucks = [np.array([[q0[0], SHOULDER_UP_RAD, e, w1, w2, q0[5]], [q1[0], SHOULDER_UP_RAD, e, w1, w2, q1[5]]])
             for e, w1, w2 in TUCKED_POSTURES_RAD]
    out += tucks
    out += [np.vstack([t, e[None]]) for t in tucks for e in ends]
    out += [np.vstack([s_[None], t]) for t in tucks for s_ in starts]
    return out


def grasp_variant(T_object_grasp: np.ndarray, flip: bool) -> np.ndarray:
    """The grasp (`flip` False) or its parallel-jaw twin, turned 180 deg about the approach axis."""
    return T_object_grasp @ (make_T(rot_z(np.pi)) if flip else np.eye(4))


class HandoverFailure(RuntimeError):
    """A stage that cannot be done; `past_pick` (key-pose search only): some variant's pick was found,
    so the failure lies in the delivery."""

    def __init__(self, stage: str, message: str, past_pick: bool = False):
        self.stage = stage
        self.past_pick = past_pick
        super().__init__(message)


class ClearanceTracker:
    """Gripper-to-hand distances along the commanded motions, up to and during the final approach.

    Samples every other configuration of a motion (and its end), as densely as the
    joint paths the backend follows; the final approach counts only towards `min_m`.
    """

    def __init__(self, scene: CollisionScene, T_flange_grasp: np.ndarray, limits: JointLimits):
        self.scene, self.T_fg, self.limits = scene, T_flange_grasp, limits
        self.all_m: list[float] = []
        self.before_final_m: list[float] = []

    def joint(self, q_now: np.ndarray, waypoints: np.ndarray) -> None:
        self._add(densify(np.vstack([np.asarray(q_now, float)[None], np.asarray(waypoints)]), 0.03), False)

    def linear(self, q_now: np.ndarray, T_base_tool: np.ndarray, final: bool = False) -> None:
        try:
            Q, _ = linear_ik_path(np.asarray(q_now, float), T_base_tool @ inv_T(self.T_fg), self.limits)
        except LinearPathError:
            return
        self._add(Q, final)

    def _add(self, Q: np.ndarray, final: bool) -> None:
        d = self.scene.clearances(np.vstack([Q[::2], Q[-1:]])).tolist()
        self.all_m.extend(d)
        if not final:
            self.before_final_m.extend(d)

    @property
    def min_m(self) -> float | None:
        return min(self.all_m) if self.all_m else None

    @property
    def min_before_final_m(self) -> float | None:
        return min(self.before_final_m) if self.before_final_m else None


@dataclass
class _Trial:
    """What one run of the sequence knows so far (poses, outcome, stage bookkeeping)."""

    task: HandoverTask
    t_start: float
    q_home: np.ndarray
    clearance: ClearanceTracker
    on_event: Callable[[StageEvent], None] | None
    keys: KeyPoses | None = None
    T_grasp_object: np.ndarray | None = None
    T_pick_b: np.ndarray | None = None
    T_lift_b: np.ndarray | None = None
    T_del_b: np.ndarray | None = None
    T_ret_b: np.ndarray | None = None
    stages: list[StageTime] = field(default_factory=list)
    stage_t0: float = 0.0
    release_force_n: float | None = None
    released: bool = False


_SEQUENCE: tuple[str, ...] = ("plan", *STAGES)


@dataclass
class HandoverRunner:
    """Plans and runs one handover on `robot`, keeping the planning scene in step.

    `seed` makes the OMPL queries reproducible (each is reseeded from it and its
    stage); without it OMPL's process-wide generator runs on.
    """

    robot: Robot
    lab: object
    scene: CollisionScene
    envelope_scene: CollisionScene | None = None
    planning_time_s: float | None = None
    seed: int | None = None

    def __post_init__(self) -> None:
        r = self.lab.robot
        self.limits = JointLimits(np.array(r.joint_lower_rad), np.array(r.joint_upper_rad))
        self.h = self.lab.handover
        self.T_wb = self.lab.T_world_base()
        self.T_bw = inv_T(self.T_wb)
        self.T_fg = self.lab.gripper.T_flange_grasp()
        # a small margin inside the envelope's box so planned paths pass it between samples
        self._ws_min = np.asarray(r.workspace.min) + 0.005
        self._ws_max = np.asarray(r.workspace.max) - 0.005
        self.budget = self.planning_time_s or self.h.planning_time_s
        self._plan_s: dict[str, float] = {s: 0.0 for s in STAGES}
        self._plan_status: dict[str, str] = {}
        self._ik_s = 0.0
        self.paths: dict[str, list[tuple[float, ...]]] = {}

    @functools.cached_property
    def lab_key(self) -> bytes:
        """A digest of the lab's settings (clearances, distances, limits): what remembered answers
        that depend on the lab are keyed by."""
        return hashlib.sha1(self.lab.model_dump_json().encode()).digest()

    # ------------------------------------------------------------------ helpers
    def _scenes(self):
        return [s for s in (self.scene, self.envelope_scene) if s is not None]

    def _set_held(self, task: HandoverTask | None, T_grasp_object: np.ndarray | None) -> None:
        for s in self._scenes():
            if task is None:
                s.set_held(None, None, None)
            else:
                s.set_held(task.vertices, task.faces, T_grasp_object)

    def _set_opening(self, w: float) -> None:
        for s in self._scenes():
            s.set_opening(w)

    def _flange(self, T_world_tool: np.ndarray) -> np.ndarray:
        return self.T_bw @ T_world_tool @ inv_T(self.T_fg)

    def _in_workspace_many(self, Q: np.ndarray) -> np.ndarray:
        p = (self.T_wb @ fk(Q) @ self.T_fg)[..., :3, 3]
        return np.all((p >= self._ws_min) & (p <= self._ws_max), axis=-1)

    def _in_workspace(self, q: np.ndarray) -> bool:
        return bool(self._in_workspace_many(np.asarray(q, float)))

    def _valid(self, q: np.ndarray, clearance: float, touch: bool = False) -> bool:
        held = PLANNING_MARGIN_M if clearance > 0 else 0.0  # keep the object off the hand between checks
        return self._in_workspace(q) and self.scene.is_valid(q, clearance, object_may_touch_hand=touch, held_clearance_m=held)

    def _valid_many(self, Q: np.ndarray, clearance: float, touch: bool = False) -> np.ndarray:
        """`_valid` at every row of Q (N, 6), the collision checks placed in one batch."""
        Q = np.asarray(Q, float).reshape(-1, 6)
        ok = self._in_workspace_many(Q)
        if np.any(ok):
            held = PLANNING_MARGIN_M if clearance > 0 else 0.0
            ok[ok] = self.scene.valid_many(Q[ok], clearance, object_may_touch_hand=touch, held_clearance_m=held)
        return ok

    def _explain(self, q: np.ndarray, clearance: float) -> list[str]:
        hits = [] if self._in_workspace(q) else ["tool point outside the workspace box"]
        return hits + self.scene.collisions(q, clearance, held_clearance_m=PLANNING_MARGIN_M if clearance > 0 else 0.0)

    def _any_valid_ik(self, T_world_tool: np.ndarray, clearance: float, touch: bool = False) -> bool:
        """Whether some IK branch of the pose, wrapped into the limits, is valid (`_valid`).

        Validity does not depend on how a joint is wrapped (2 pi turns move nothing), so
        this holds whenever any path can end at the pose; the FK check is looser than
        `ik_all`'s so it never refuses a branch that one accepts.
        """
        W = ik_wrapped(self._flange(T_world_tool), self.limits, tol=1e-5)
        return bool(len(W)) and bool(np.any(self._valid_many(W, clearance, touch)))

    def _linear_ok(self, q0: np.ndarray, T_world_tool: np.ndarray, clearance: float, touch: bool = False):
        try:
            Q, _ = linear_ik_path(q0, self._flange(T_world_tool), self.limits)
        except LinearPathError:
            return None
        if bool(np.all(self._valid_many(np.vstack([Q[::2], Q[-1:]]), clearance, touch))):
            return Q
        return None

    # ------------------------------------------------------------------ IK of the key poses
    def choose_key_poses(self, task: HandoverTask, q_home: np.ndarray, flips: tuple[bool, ...] = (False, True),
                         delivery_ik_known: bool = False) -> KeyPoses:
        """Key poses for the grasp or its twin (`flips`: the variants to try, in order;
        `delivery_ik_known`: their delivery poses are known to have a collision-free IK branch,
        `delivery_ik_possible`, and are not checked again)."""
        t0 = time.perf_counter()
        try:
            return self._choose(task, q_home, flips, delivery_ik_known)
        finally:
            self._ik_s += time.perf_counter() - t0

    def _choose(self, task: HandoverTask, q_home: np.ndarray, flips: tuple[bool, ...] = (False, True),
                delivery_ik_known: bool = False) -> KeyPoses:
        reasons: list[str] = []
        self._past_pick = False
        try:
            for flip in flips:
                keys = self._choose_variant(task, q_home, flip, reasons, delivery_ik_known=delivery_ik_known)
                if keys is not None:
                    return keys
        except BaseException:
            self._reset_hold()
            raise
        self._reset_hold()
        raise HandoverFailure("plan", "; ".join(reasons), past_pick=self._past_pick)

    def delivery_ik_possible(self, task: HandoverTask) -> tuple[bool, bool]:
        """Per variant (the grasp, its twin): whether the delivery pose has a collision-free IK branch,
        the object held and the receiver in the scene: the condition the key-pose search checks
        after the pick's, here alone and first (a few IK calls where the pick costs straight moves).
        A grasp wider than the gripper opens is left to the search, which says so."""
        out = []
        try:
            for flip in (False, True):
                T_og = grasp_variant(task.T_object_grasp, flip)
                opening = grasp_width(task.vertices, task.faces, T_og, self.lab.gripper.max_opening_m)
                if opening > self.lab.gripper.max_opening_m:
                    out.append(True)
                    continue
                self._set_held(task, inv_T(T_og))
                self._set_opening(opening)
                out.append(self._any_valid_ik(task.target.T_world_object @ T_og, 0.0, touch=True))
        finally:
            self._reset_hold()
        return out[0], out[1]

    def _reset_hold(self) -> None:
        self._set_held(None, None)
        self._set_opening(self.lab.gripper.max_opening_m)

    def pick_possible(self, task: HandoverTask, q_home: np.ndarray) -> bool:
        """Whether the grasp or its twin can be picked (pre-grasp, straight approach, a straight
        lift) in the scene as it is, the delivery not looked at: the pick half of `choose_key_poses`.
        With no receiver in the scene the answers are remembered (`pipeline.robot.pick_test`)."""
        from pipeline.robot.pick_test import pick_possible_without_receiver

        if not self.scene.has_receiver:
            return pick_possible_without_receiver(self, task, q_home)
        try:
            return any(self._choose_variant(task, q_home, flip, [], pick_only=True) for flip in (False, True))
        finally:
            self._reset_hold()

    def _choose_variant(self, task: HandoverTask, q_home: np.ndarray, flip: bool, reasons: list[str],
                        pick_only: bool = False, delivery_ik_known: bool = False) -> KeyPoses | bool | None:
        """Key poses for the grasp (or its twin turned about the approach axis), or None with a reason
        (`pick_only`: True once the pick's poses and straight moves are found)."""
        h, tgt = self.h, task.target
        n = -np.asarray(tgt.approach_direction_world, float)  # palm normal after the roll policy
        clear = h.min_hand_clearance_m + PLANNING_MARGIN_M
        tag = "flipped " if flip else ""
        T_og = grasp_variant(task.T_object_grasp, flip)
        opening = grasp_width(task.vertices, task.faces, T_og, self.lab.gripper.max_opening_m)
        if opening > self.lab.gripper.max_opening_m:
            raise HandoverFailure("pick", f"object is {opening:.3f} m wide at the grasp, wider than the gripper opens")
        T_pick = task.T_world_object_pick @ T_og
        T_pre = T_pick @ make_T(None, (0, 0, -h.pregrasp_distance_m))
        lifts = [(k, d, make_T(None, d) @ T_pick) for k, d in enumerate(self._lift_offsets(T_pick, tgt))]
        T_del = tgt.T_world_object @ T_og
        T_grasp_object = inv_T(T_og)

        self._reset_hold()
        if self.scene.hand is not None:
            # the remembered no-receiver moves, checked again with the receiver in two batches
            from pipeline.robot.pick_test import receiver_pick

            any_pre, found = receiver_pick(self, task, q_home, flip, lifts, clear)
            if not any_pre:
                reasons.append(f"{tag}pre-grasp: no collision-free IK")
                return None
            if found is None:
                reasons.append(f"{tag}pick: no straight approach and lift free of collisions")
                return None
            if pick_only:
                return True
            if not delivery_ik_known:
                self._set_held(task, T_grasp_object)
                self._set_opening(opening)
                ok = self._any_valid_ik(T_del, 0.0, touch=True)
                self._reset_hold()
                if not ok:
                    reasons.append(f"{tag}delivery: no collision-free IK with a straight final approach")
                    return None
            return self._deliver_from(task, flip, T_og, opening, found, T_del, n, clear, tag, reasons)
        pre = ik_all(self._flange(T_pre), self.limits, q_home)
        pre = [q for q, ok in zip(pre, self._valid_many(np.array(pre), clear) if pre else []) if ok]
        if not pre:
            reasons.append(f"{tag}pre-grasp: no collision-free IK")
            return None
        # necessary conditions first (a straight move ends in an IK branch of its target):
        # a few IK calls settle most unreachable grasps before any straight move is followed
        pick_ok = self._any_valid_ik(T_pick, clear)
        self._set_held(task, T_grasp_object)
        self._set_opening(opening)
        lifts = [x for x in lifts if self._any_valid_ik(x[2], clear)] if pick_ok else []
        lift_ok = bool(lifts)
        del_ok = lift_ok and (pick_only or delivery_ik_known or self._any_valid_ik(T_del, 0.0, touch=True))
        self._reset_hold()
        if not lift_ok:
            reasons.append(f"{tag}pick: no straight approach and lift free of collisions")
            return None
        if not del_ok:
            reasons.append(f"{tag}delivery: no collision-free IK with a straight final approach")
            return None
        found = None
        for q_pre in pre:
            Qa = self._linear_ok(q_pre, T_pick, clear)
            if Qa is None:
                continue
            self._set_held(task, T_grasp_object)
            self._set_opening(opening)
            for k, d, T_lift in lifts:
                Ql = self._linear_ok(Qa[-1], T_lift, clear)
                if Ql is not None:
                    found = (q_pre, Qa[-1], Ql[-1], None if k == 0 else tuple(float(x) for x in d))
                    break
            if found is not None:
                break
            self._reset_hold()
        if found is None:
            reasons.append(f"{tag}pick: no straight approach and lift free of collisions")
            return None
        if pick_only:
            return True
        return self._deliver_from(task, flip, T_og, opening, found, T_del, n, clear, tag, reasons)

    def _deliver_from(self, task: HandoverTask, flip: bool, T_og: np.ndarray, opening: float, found: tuple,
                      T_del: np.ndarray, n: np.ndarray, clear: float, tag: str, reasons: list[str]) -> KeyPoses | None:
        """The delivery half of the key-pose search from a found pick `(q_pre, q_grasp, q_lift, lift)`."""
        h = self.h
        self._past_pick = True
        self._set_held(task, inv_T(T_og))
        self._set_opening(opening)
        dels = ik_all(self._flange(T_del), self.limits, found[2])
        dels = [q for q, ok in zip(dels, self._valid_many(np.array(dels), 0.0, True) if dels else []) if ok]
        for u in self._approach_directions(n, T_del):
            T_predel = make_T(None, h.approach_distance_m * u) @ T_del
            for q_del in dels:
                near = [q for q in ik_all(self._flange(T_predel), self.limits, q_del) if np.max(np.abs(q - q_del)) < 1.0]
                q_predels = [q for q, ok in zip(near, self._valid_many(np.array(near), clear) if near else []) if ok]
                for q_predel in q_predels:
                    Qf = self._linear_ok(q_predel, T_del, 0.0, touch=True)
                    if Qf is not None and np.max(np.abs(Qf[-1] - q_del)) < 0.05:
                        qs = (found[0], found[1], found[2], q_predel, Qf[-1])
                        return KeyPoses(flip, opening, *(tuple(float(x) for x in q) for q in qs),
                                        approach_from_world=tuple(float(x) for x in u), lift_world_m=found[3])
        reasons.append(f"{tag}delivery: no collision-free IK with a straight final approach")
        return None

    def _lift_offsets(self, T_world_tool_pick: np.ndarray, target: DeliveryTarget) -> list[np.ndarray]:
        """Where the lift may take the object (world displacements, metres), in order of preference.

        Straight up by `lift_height_m`; then as high, and as far again horizontally away from
        the receiver's palm centre (along the nearest of eight compass directions, so that the
        pick's answers can be remembered across receivers: `pipeline.robot.pick_test`), and
        towards the robot's base: a hand held out next to the slot need not block a grasp the
        straight lift would bring the gripper too close to it. Every lift is a checked
        straight move like the vertical one.
        """
        h = self.h.lift_height_m
        up = np.array([0.0, 0.0, h])
        p = T_world_tool_pick[:3, 3]
        out = [up]
        for k, away in enumerate((p - np.asarray(target.T_world_hand, float)[:3, 3], self.T_wb[:3, 3] - p)):
            away = away.copy()
            away[2] = 0.0
            nrm = float(np.linalg.norm(away))
            if nrm < 1e-9:
                continue
            if k == 0:
                a = np.round(np.arctan2(away[1], away[0]) / (np.pi / 4)) * (np.pi / 4)
                away, nrm = np.array([np.cos(a), np.sin(a), 0.0]), 1.0
            d = up + h * away / nrm
            if all(float(d @ o) / (np.linalg.norm(d) * np.linalg.norm(o)) < 0.97 for o in out):
                out.append(d)
        return out

    def _approach_directions(self, palm_normal: np.ndarray, T_world_tool_delivery: np.ndarray) -> list[np.ndarray]:
        """Where the final approach may start from, in order of preference (unit, world).

        Along the palm normal (the object comes straight into the palm), back along the
        tool's own approach axis, from above, from the robot's side. The first whose
        start keeps the clearance is used.
        """
        p = T_world_tool_delivery[:3, 3]
        towards_robot = self.T_wb[:3, 3] - p
        towards_robot[2] = 0.0
        cands = [palm_normal, -T_world_tool_delivery[:3, 2], np.array([0.0, 0.0, 1.0]), towards_robot]
        out: list[np.ndarray] = []
        for c in cands:
            nrm = float(np.linalg.norm(c))
            if nrm < 1e-9:
                continue
            c = c / nrm
            if all(float(c @ o) < 0.97 for o in out):
                out.append(c)
        return out

    # ------------------------------------------------------------------ planning
    def via_configurations(self, q_anchor, directions_world, distances_m=VIA_DISTANCES_M) -> list[np.ndarray]:
        """Configurations with the tool moved from FK(q_anchor) along each world direction.

        Candidates for a two-segment path that reaches a pose near the hand from further
        out (IK branch nearest the anchor, no joint turning more than 1 rad).
        """
        q_anchor = np.asarray(q_anchor, float)
        T_wt = self.T_wb @ fk(q_anchor) @ self.T_fg
        out = []
        for d in distances_m:
            for u in directions_world:
                T = make_T(None, d * np.asarray(u, float)) @ T_wt
                sols = ik_all(self._flange(T), self.limits, q_anchor)
                if sols and np.max(np.abs(sols[0] - q_anchor)) < 1.0:
                    out.append(sols[0])
        return out

    def via_paths(self, q_start, q_goal, out_world, home=None) -> list[np.ndarray]:
        """Intermediate configurations (K, 6) to try before OMPL, in order: the goal
        approached from further out, the start raised, both; then joint-space detours
        (`joint_detours`), alone and joined to the raised start or goal."""
        ends = self.via_configurations(q_goal, out_world)
        starts = self.via_configurations(q_start, [UP])
        return ([e[None] for e in ends] + [s_[None] for s_ in starts]
                + [np.array([s_, e]) for s_ in starts for e in ends]
                + joint_detours(q_start, q_goal, home, ends, starts))

    def plan(self, stage: str, q0, q1, clearance: float, via=()) -> PlanResult:
        """Straight or OMPL path keeping `clearance` plus a margin (the envelope re-checks more densely).

        The margin shrinks (never below `clearance`) when the start itself is closer, as
        after the retreat from the hand.
        """
        if self.scene.hand is not None:
            start_clear = self.scene.robot_clearance(np.asarray(q0, float))
            clearance = max(clearance, min(clearance + PLANNING_MARGIN_M, start_clear - 1e-3))
        planner = JointPlanner(self.limits, lambda q: self._valid(q, clearance), lambda q: self._explain(q, clearance),
                               valid_many=lambda Q: self._valid_many(Q, clearance))
        seed = None if self.seed is None else seed_for(self.seed, stage)
        res = planner.plan(np.asarray(q0), np.asarray(q1), self.budget, seed=seed, via=via)
        self._plan_s[stage] += res.planning_time_s
        self._plan_status[stage] = res.status
        if not res.ok:
            raise HandoverFailure(stage, f"{stage}: {res.reason}")
        self.paths[stage] = [tuple(float(x) for x in w) for w in res.waypoints]
        return res

    # ------------------------------------------------------------------ events
    def _now(self, t: _Trial) -> float:
        return self.robot.state().time_s - t.t_start

    def _emit(self, t: _Trial, stage: str, status: StageStatus, **detail) -> None:
        if t.on_event is not None:
            t.on_event(StageEvent(stage, status, self._now(t), detail))

    def _close_stage(self, t: _Trial, name: str) -> StageTime:
        now = self.robot.state().time_s
        st = StageTime(name, t.stage_t0 - t.t_start, now - t.stage_t0, self._plan_s[name])
        t.stages.append(st)
        t.stage_t0 = now
        return st

    def _stage_detail(self, t: _Trial, name: str) -> dict:
        d: dict = {"min_clearance_m": t.clearance.min_m}
        if name in self._plan_status:
            d["planning_s"] = self._plan_s[name]
            d["planning_status"] = self._plan_status[name]
        return d

    # ------------------------------------------------------------------ stages
    def _stage_plan(self, t: _Trial) -> dict:
        """Key poses by IK and the base-frame targets of every straight move."""
        h, task = self.h, t.task
        ik0 = self._ik_s
        t.keys = keys = self.choose_key_poses(task, t.q_home)
        T_og = grasp_variant(task.T_object_grasp, keys.flipped_grasp)
        t.T_grasp_object = inv_T(T_og)
        t.T_pick_b = self.T_bw @ task.T_world_object_pick @ T_og
        lift = keys.lift_world_m if keys.lift_world_m is not None else (0.0, 0.0, h.lift_height_m)
        t.T_lift_b = self.T_bw @ make_T(None, lift) @ task.T_world_object_pick @ T_og
        T_del_w = task.target.T_world_object @ T_og
        t.T_del_b = self.T_bw @ T_del_w
        # retreat: back out the way the final approach came in (it was clear of the hand)
        t.T_ret_b = self.T_bw @ make_T(None, h.retreat_distance_m * np.asarray(keys.approach_from_world)) @ T_del_w
        return {"ik_s": self._ik_s - ik0, "flipped_grasp": keys.flipped_grasp, "opening_m": keys.opening_m}

    def _speeds(self) -> tuple[float, float, float, float]:
        r = self.lab.robot
        return r.max_joint_speed_rad_s, r.max_joint_accel_rad_s2, r.max_tool_speed_m_s, r.max_tool_accel_m_s2

    def _stage_pick(self, t: _Trial) -> dict:
        robot, (v, a, vt, at) = self.robot, self._speeds()
        self._reset_hold()
        robot.gripper_open()
        res = self.plan("pick", t.q_home, t.keys.pregrasp, self.h.min_hand_clearance_m,
                        via=self.via_paths(t.q_home, t.keys.pregrasp, [UP], home=t.q_home))
        t.clearance.joint(robot.state().q, res.waypoints)
        robot.move_joints(res.waypoints, v, a)
        t.clearance.linear(robot.state().q, t.T_pick_b)
        robot.move_linear(t.T_pick_b, vt, at)
        g = robot.gripper_close()
        if not g.object_detected:
            raise HandoverFailure("pick", "gripper closed without detecting the object")
        self._set_held(t.task, t.T_grasp_object)
        self._set_opening(g.opening_m)
        t.clearance.linear(robot.state().q, t.T_lift_b)
        robot.move_linear(t.T_lift_b, vt, at)
        return {"opening_m": g.opening_m}

    def _stage_transfer(self, t: _Trial) -> dict:
        robot, (v, a, vt, at) = self.robot, self._speeds()
        q0 = robot.state().q
        res = self.plan("transfer", q0, t.keys.predelivery, self.h.min_hand_clearance_m,
                        via=self.via_paths(q0, t.keys.predelivery, (t.keys.approach_from_world, UP), home=t.q_home))
        t.clearance.joint(robot.state().q, res.waypoints)
        robot.move_joints(res.waypoints, v, a)
        t.clearance.linear(robot.state().q, t.T_del_b, final=True)
        robot.move_linear(t.T_del_b, vt * 0.5, at, final_approach=True)
        return {"min_clearance_before_final_m": t.clearance.min_before_final_m}

    def _stage_hold(self, t: _Trial) -> dict:
        """Wait for the receiver's pull."""
        robot, h = self.robot, self.h
        robot.zero_force_torque()
        t_hold = robot.state().time_s
        polls = 0
        while True:
            f = float(np.linalg.norm(robot.force_torque()[:3]))
            if f > h.release_force_n:
                t.release_force_n = f
                return {"release_force_n": f}
            polls += 1
            # the clock is read every 25 polls: a real backend's state() costs several calls
            if polls % 25 == 0 and robot.state().time_s - t_hold > h.hold_timeout_s:
                raise HandoverFailure("hold", f"the receiver did not take the object within {h.hold_timeout_s:.1f} s")
            robot.wait(HOLD_POLL_S)

    def _stage_release(self, t: _Trial) -> dict:
        self.robot.gripper_open()
        self._reset_hold()
        t.released = True
        return {}

    def _stage_retreat(self, t: _Trial) -> dict:
        robot, (v, a, vt, at) = self.robot, self._speeds()
        robot.move_linear(t.T_ret_b, vt, at, retreat=True)
        q0 = np.array(robot.state().q)
        starts = self.via_configurations(q0, (t.keys.approach_from_world, UP))
        out = [e[None] for e in starts] + joint_detours(q0, t.q_home, starts=starts)
        res = self.plan("retreat", q0, t.q_home, self.h.min_hand_clearance_m, via=out)
        robot.move_joints(res.waypoints, v, a)
        return {}

    # ------------------------------------------------------------------ run
    def run(self, task: HandoverTask, on_event: Callable[[StageEvent], None] | None = None) -> Execution:
        """Plan and run the whole sequence; `on_event` hears each stage start, finish or fail as it happens."""
        hand = HandVolume.from_hand(task.target.T_world_hand)
        for s in self._scenes():
            s.set_hand(hand)
        state = self.robot.state()
        t = _Trial(task, state.time_s, np.array(state.q), ClearanceTracker(self.scene, self.T_fg, self.limits),
                   on_event, stage_t0=state.time_s)
        failure_stage = failure = None
        stage = "plan"
        try:
            for stage in _SEQUENCE:
                self._emit(t, stage, "started")
                detail = getattr(self, f"_stage_{stage}")(t)
                if stage in STAGES:
                    st = self._close_stage(t, stage)
                    detail = {"motion_s": st.motion_s, **self._stage_detail(t, stage), **detail}
                self._emit(t, stage, "finished", **detail)
        except HandoverFailure as e:
            failure_stage, failure = e.stage, str(e)
        except (RobotFault, SafetyViolation) as e:
            failure_stage, failure = stage, f"{stage}: {e}"
        if failure_stage is not None:
            self._fail(t, stage, failure_stage, failure)
        return self._record(t, failure_stage, failure)

    def _fail(self, t: _Trial, stage: str, failure_stage: str, failure: str) -> None:
        """Stop the robot, close the stage that failed and report it."""
        try:
            self.robot.stop()
        except RobotFault:
            pass
        name = failure_stage if failure_stage in STAGES else ("pick" if stage == "plan" else stage)
        if not t.stages or t.stages[-1].name != name:
            try:
                self._close_stage(t, name)
            except RobotFault:
                pass
        try:
            self._emit(t, stage, "failed", failure_stage=failure_stage, failure=failure, **self._stage_detail(t, stage))
        except RobotFault:
            if t.on_event is not None:
                t.on_event(StageEvent(stage, "failed", float("nan"), {"failure_stage": failure_stage, "failure": failure}))

    def _record(self, t: _Trial, failure_stage: str | None, failure: str | None) -> Execution:
        robot = self.robot
        stage_times = {s.name: s.motion_s for s in t.stages}
        exec_s = sum(stage_times.values())
        plan_s = sum(self._plan_s.values())
        backend = getattr(robot, "backend", robot)
        handed = getattr(backend, "handed_over", None)
        return Execution(
            success=failure_stage is None,
            failure_stage=failure_stage,
            failure=failure,
            backend=type(backend).__name__,
            stages=tuple(t.stages),
            stage_times_s=stage_times,
            planning_time_s=plan_s,
            ik_time_s=self._ik_s,
            execution_time_s=exec_s,
            total_time_s=exec_s + plan_s + self._ik_s,
            min_clearance_m=t.clearance.min_m,
            min_clearance_before_final_m=t.clearance.min_before_final_m,
            release_force_n=t.release_force_n,
            released_to_receiver=t.released and (handed is None or bool(handed)),
            key_poses=t.keys,
            joint_paths=dict(self.paths),
            refused_commands=tuple(getattr(robot, "refused", ())),
            planning_status=dict(self._plan_status),
        )
