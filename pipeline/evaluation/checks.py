"""The objective checks as pure functions over arrays (object frame, world frame, joint paths).

Geometry comes from `pipeline.grasp.geometry` (meshes or boxes with labelled surface
samples), distances from the collision scene of `pipeline.robot.collision` (python-fcl):
nothing here keeps a second model of the robot, the gripper or the hand.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from pipeline.gripper import ROBOTIQ_2F85, GripperModel

#: A surface sample within this distance of a closed finger counts as held by it.
FINGER_MARGIN_M = 0.002
#: The path clearance is certified to within this distance.
CLEARANCE_TOLERANCE_M = 1e-3


# ---------------------------------------------------------------------- stability
def closing_width(geometry, T_object_grasp: np.ndarray, max_opening_m: float,
                  gripper: GripperModel = ROBOTIQ_2F85) -> float:
    """Extent of the object between the pads along the closing axis (grasp +Y), metres.

    Box objects: exact (the boxes clipped to the pad window); meshes: rays from both
    open pads over the pad window. inf when the object is wider than the opening at the
    pads, 0 when nothing lies between them.
    """
    from pipeline.grasp.metrics import pad_width_boxes, pad_width_rays

    T = np.asarray(T_object_grasp, float)[None]
    if getattr(geometry, "boxes", ()):
        return float(pad_width_boxes(geometry, T, gripper.pad_window())[0])
    return float(pad_width_rays(geometry, T, gripper.pad_window(), max_opening_m)[0])


def stability_ok(width_m: float, max_opening_m: float) -> bool:
    """The gripper closes on something (width > 0) that fits its opening."""
    return bool(np.isfinite(width_m) and 0.0 < width_m <= max_opening_m + 1e-9)


# ---------------------------------------------------------------------- affordance
def finger_usage_share(
    samples: np.ndarray,
    usage: np.ndarray,
    T_object_grasp: np.ndarray,
    opening_m: float,
    gripper: GripperModel = ROBOTIQ_2F85,
    margin_m: float = FINGER_MARGIN_M,
) -> tuple[float, int]:
    """Of the object's surface samples the closed fingers enclose, the share on the usage region.

    `samples` (M, 3) object frame; `usage` (M,) bool. Returns (share, number of usage
    samples inside the fingers); share is 0 when the fingers enclose nothing.
    """
    T = np.asarray(T_object_grasp, float)
    local = (np.asarray(samples, float) - T[:3, 3]) @ T[:3, :3]  # grasp frame
    inside = np.zeros(len(local), bool)
    for box in gripper.finger_boxes(opening_m):
        half = np.asarray(box.extents) / 2.0 + margin_m
        inside |= np.all(np.abs(local - np.asarray(box.center)) <= half, axis=1)
    n_in = int(inside.sum())
    n_usage = int((inside & np.asarray(usage, bool)).sum())
    return (n_usage / n_in if n_in else 0.0), n_usage


# ---------------------------------------------------------------------- reach
def reach_gap(
    vertices: np.ndarray,
    faces: np.ndarray,
    T_world_object: np.ndarray,
    palm_center_world: np.ndarray,
    palm_normal_world: np.ndarray,
    offset_m: float,
    radius_m: float,
    solid_boxes: tuple = (),
) -> float:
    """Distance from the reach sphere (radius `radius_m`, centred `offset_m` along the palm
    normal from the palm centre) to the delivered object; 0 when they meet.

    The object is its surface mesh (fcl BVH); `solid_boxes` (object-frame OrientedBox)
    also count their inside, so a sphere swallowed by a large box still meets it.
    """
    import fcl

    from pipeline.robot.collision import mesh_volume

    n = np.asarray(palm_normal_world, float)
    n = n / np.linalg.norm(n)
    c_world = np.asarray(palm_center_world, float) + offset_m * n
    T = np.asarray(T_world_object, float)
    c_obj = (c_world - T[:3, 3]) @ T[:3, :3]
    for b in solid_boxes:
        if bool(b.contains(c_obj[None])[0]):
            return 0.0
    vol = mesh_volume(vertices, faces)
    obj = fcl.CollisionObject(vol.geometry, fcl.Transform(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3])))
    sphere = fcl.CollisionObject(fcl.Sphere(float(radius_m)), fcl.Transform(np.eye(3), c_world))
    if fcl.collide(obj, sphere, fcl.CollisionRequest(), fcl.CollisionResult()) > 0:
        return 0.0
    return max(float(fcl.distance(obj, sphere, fcl.DistanceRequest(), fcl.DistanceResult())), 0.0)


# ---------------------------------------------------------------------- safe
def joint_motion_radii(T_flange_grasp: np.ndarray, gripper: GripperModel = ROBOTIQ_2F85) -> np.ndarray:
    """(6,) metres: for each joint, a bound on how far any point of the arm links and the
    gripper beyond it lies from its axis.

    A joint-space step dq then moves no point of the robot by more than `radii @ |dq|`,
    which is what lets a sampled path be certified between its samples. The bound sums
    the DH link lengths beyond the joint, the shoulder offset, the thickest link capsule
    and the farthest gripper corner from the flange.
    """
    from pipeline.robot.collision import LINK_CAPSULES, SHOULDER_OFFSET_M
    from pipeline.robot.kinematics import link_frames

    o = link_frames(np.zeros(6))[:, :3, 3]  # (7, 3) DH origins
    seg = np.linalg.norm(np.diff(o, axis=0), axis=1)  # (6,)
    corners = []
    for b in gripper.collision_boxes(gripper.max_opening_m):
        s = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
        corners.append(np.asarray(b.center) + s * np.asarray(b.extents) / 2.0)
    pts = np.vstack(corners)
    T = np.asarray(T_flange_grasp, float)
    tool = float(np.max(np.linalg.norm(pts @ T[:3, :3].T + T[:3, 3], axis=1)))
    r_link = max(r for *_, r, _ in LINK_CAPSULES)
    # joint j (0-based) turns about the z axis of frame j, through origin o[j]
    return np.array([seg[j:].sum() + SHOULDER_OFFSET_M + r_link + tool for j in range(6)])


@dataclass(frozen=True)
class PathClearance:
    """Clearance along a joint path: the smallest sampled value, a certified lower bound
    over the continuous path, and how many configurations were measured."""

    min_m: float
    lower_bound_m: float
    samples: int


def path_clearance(
    clearance: Callable[[np.ndarray], np.ndarray],
    Q: np.ndarray,
    radii: np.ndarray,
    tolerance_m: float = CLEARANCE_TOLERANCE_M,
    max_samples: int = 50_000,
    ceiling_m: float = float("inf"),
) -> PathClearance:
    """Minimum clearance along the joint path through the rows of Q (N, 6), between samples too.

    The path is the straight joint segments between consecutive rows (how the robot
    interpolates them). Conservative advancement: between two measured points of the
    path no robot point moves more than the path's length L in the `radii`-weighted
    joint metric, so the clearance there is at least (d_a + d_b - L) / 2. Pieces whose
    bound falls below the smallest clearance found (minus the tolerance), or below zero
    while no contact was found, are halved (by path length) and measured again, in one
    batch per round: so a thin obstacle between two far-apart samples is found, the
    answer is within `tolerance_m` of the true minimum, and stretches far from the
    obstacle cost two measurements. Stops at the first contact, reported as 0.
    `ceiling_m` is a clearance known elsewhere (another piece of the same motion): this
    path is only resolved finely where it may come closer than that.
    """
    Q = np.asarray(Q, float).reshape(-1, 6)
    if len(Q) == 0:
        return PathClearance(float("inf"), float("inf"), 0)
    radii = np.asarray(radii, float)
    arc = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(Q, axis=0)) @ radii)])  # weighted length at each row
    total = float(arc[-1])

    def at(s: np.ndarray) -> np.ndarray:
        """Configurations at weighted path lengths s (piecewise-linear between the rows)."""
        k = np.clip(np.searchsorted(arc, s, side="right") - 1, 0, max(len(Q) - 2, 0))
        if len(Q) == 1:
            return np.repeat(Q, len(s), axis=0)
        span = np.maximum(arc[k + 1] - arc[k], 1e-15)
        w = np.clip((s - arc[k]) / span, 0.0, 1.0)[:, None]
        return Q[k] + w * (Q[k + 1] - Q[k])

    s = np.array([0.0, total]) if total > 0 else np.array([0.0])
    d = np.asarray(clearance(at(s)), float)
    n = len(s)
    while True:
        dmin = float(d.min())
        if dmin <= 0.0:  # contact (fcl's distance is not a penetration depth): clearance 0
            return PathClearance(0.0, 0.0, n)
        if len(s) < 2:
            return PathClearance(dmin, dmin, n)
        L = np.diff(s)
        lb = (d[:-1] + d[1:] - L) / 2.0
        need = ((lb < min(dmin, ceiling_m) - tolerance_m) | (lb <= 0.0)) & (L > 1e-7)
        if not need.any() or n >= max_samples:
            return PathClearance(dmin, float(min(dmin, lb.min())), n)
        idx = np.flatnonzero(need)
        mids = (s[idx] + s[idx + 1]) / 2.0
        dm = np.asarray(clearance(at(mids)), float)
        n += len(mids)
        s = np.insert(s, idx + 1, mids)
        d = np.insert(d, idx + 1, dm)


def rotation_error_rad(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Angle of the rotation taking R_a to R_b."""
    c = (np.trace(np.asarray(R_a, float).T @ np.asarray(R_b, float)) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))
