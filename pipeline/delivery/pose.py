"""Where and how the seated receiver will take the object (paper Sec. III-B).

Position: shoulder midpoint c_sh, torso reference centre c_t (z halfway between the
shoulders and the desk), upper-arm and forearm lengths, comfortable radius
r* = sqrt(l_ua^2 + l_fa^2), horizontal facing direction e_f, P = c_t + r* e_f.
Orientation: e_h = R_ext(15 deg) e_fa, and R the minimum-angle rotation taking the
MANO wrist-to-middle-finger axis onto e_h.

The paper leaves some choices open; each is a named option whose default is the
paper's reading (see docs/execution.md). The roll about e_h, which the paper leaves
free, follows a palm-normal policy so the object is presented the same way every time.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from pipeline.delivery.frames import axis_angle, min_rotation, unit
from pipeline.perception.keypoints import ReceiverKeypoints

UpperArmFrom = Literal["midpoint", "anatomical"]
Facing = Literal["towards_robot", "anatomical", "hint"]
ExtensionPlane = Literal["auto", "vertical", "horizontal", "skeleton", "none"]
RollPolicy = Literal["palm_up", "palm_medial", "object_upright", "minimal"]

# Canonical MANO axes of the reference hand templates (wrist -> middle finger, palm
# normal), per side: the frame R rotates from.
MANO_DIRECTION = {"left": (1.0, 0.0, 0.0), "right": (-1.0, 0.0, 0.0)}
MANO_PALM_NORMAL = {"left": (0.0, -1.0, 0.0), "right": (0.0, -1.0, 0.0)}


@dataclass(frozen=True)
class DeliveryOptions:
    """The documented choices behind the delivery pose (defaults: the paper as printed).

    - `upper_arm`: `midpoint` measures l_ua from the shoulder midpoint (as printed and as
      the authors' reference computes); `anatomical` from the same-side shoulder.
    - `facing`: the sign of e_f. `towards_robot` points it at the robot base (the
      receiver faces the robot across the table); `anatomical` takes up x (right - left)
      from the shoulder labels; `hint` follows the keypoint record's facing hint.
    - `extension_plane`: the plane of the 15 deg wrist extension. `vertical` tilts the
      hand up in the vertical plane through the forearm, `horizontal` turns it towards
      the body midline, `skeleton` uses the axis recorded with the keypoints, `auto`
      uses the recorded axis when there is one and `vertical` otherwise, `none` keeps
      e_h = e_fa.
    - `roll`: the free rotation about e_h. `palm_up` turns the palm normal as close to
      world up as possible (the object rests above the palm), `palm_medial` towards the
      body midline, `object_upright` turns the object's own +Z as close to world up as
      possible (decided in `delivery_target`, where the hand-object transform is
      known; a mug stays upright), `minimal` keeps the paper's minimum-angle R applied
      to the canonical MANO frame.
    - `roll_search_deg`, `roll_step_deg`: how far (either way, in steps) the robot's
      reachability check may turn the presentation about e_h from the policy's roll when
      the arm cannot deliver at the policy's roll (0: never). The object stays where it is
      in the hand, so the hand still takes the part it was predicted on.
    - `upright_tolerance_deg`: under `object_upright`, a turned presentation may tilt the
      object's +Z at most this much further from world up than the policy's roll does.
    - `presentation_offset_m`: the object is delivered this far out along the palm normal
      from where the hand predictor puts it in the hand, the hand itself staying where it
      is (`delivery_target`). 0 (the paper: into the hand) for the study's seated receivers,
      who close their hand on it; the benchmark's static receivers, open hands that never
      close, are handed the object in front of the palm
      (`pipeline.evaluation.receivers.PRESENTATION_OFFSET_M`).
    - `palm_side`: deliver the object on the side the palm faces. The hand predictor's
      left hand is the mirror image that keeps the thumb on the same side of the region,
      so its palm faces away from the rest of the object; a hand that closes on the object
      does not mind, but an open static hand would have the object pushed through its back.
      With `palm_side`, a predicted hand whose palm faces away from the object (the object
      frame's origin behind the palm plane) is turned over about its own finger axis (180
      deg about e_h) before the object is placed. False (the paper's placement) for the
      study; True for the benchmark's static receivers.
    """

    upper_arm: UpperArmFrom = "midpoint"
    facing: Facing = "towards_robot"
    extension_plane: ExtensionPlane = "auto"
    wrist_extension_deg: float | None = None
    roll: RollPolicy = "object_upright"
    roll_search_deg: float = 90.0
    roll_step_deg: float = 30.0
    upright_tolerance_deg: float = 30.0
    presentation_offset_m: float = 0.0
    palm_side: bool = False

    def __post_init__(self) -> None:
        d = self.presentation_offset_m
        if not isinstance(d, (int, float)) or not np.isfinite(d) or d < 0:
            raise ValueError(f"presentation_offset_m must be a finite distance >= 0 (metres), got {d!r}")


@dataclass(frozen=True)
class DeliveryPose:
    """The paper's quantities for one receiver (world frame, metres, unit vectors).

    `rotation` is the paper's R (minimum-angle, MANO axis -> e_h); `hand_rotation`
    is the full orientation of the receiving hand (X = e_h, Z = palm normal) after
    the roll policy, which is what the robot delivers to. Under `object_upright` the
    roll depends on the object, so `palm_normal` and `hand_rotation` here are the
    palm-up start that `delivery_target` turns about e_h.

    `roll_offset_rad` is a further turn about e_h after the roll policy, chosen by the
    robot's reachability check (`pipeline.delivery.target.roll_offsets`), and
    `roll_search_deg` how far that check may turn (0 for a hand that is where it is,
    such as a static receiver's).
    """

    shoulder_midpoint: tuple[float, float, float]
    torso_center: tuple[float, float, float]
    upper_arm_length_m: float
    forearm_length_m: float
    comfortable_radius_m: float
    facing_direction: tuple[float, float, float]
    position: tuple[float, float, float]
    forearm_direction: tuple[float, float, float]
    extension_axis: tuple[float, float, float] | None
    wrist_extension_deg: float
    hand_direction: tuple[float, float, float]
    rotation: tuple[tuple[float, float, float], ...]
    palm_normal: tuple[float, float, float]
    hand_rotation: tuple[tuple[float, float, float], ...]
    side: str
    options: DeliveryOptions
    roll_offset_rad: float = 0.0
    roll_search_deg: float = 0.0

    def T_world_hand(self) -> np.ndarray:
        """The receiving hand's target frame in the world: origin at P."""
        T = np.eye(4)
        T[:3, :3] = np.asarray(self.hand_rotation, float)
        T[:3, 3] = self.position
        return T


def _tup(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _mat(R: np.ndarray) -> tuple[tuple[float, float, float], ...]:
    return tuple(_tup(r) for r in R)


def facing_direction(
    kp: ReceiverKeypoints, facing: Facing, robot_position: np.ndarray | None
) -> np.ndarray:
    """Unit horizontal vector perpendicular to the shoulder axis, signed per `facing`."""
    left, right = np.asarray(kp.left_shoulder, float), np.asarray(kp.right_shoulder, float)
    axis = right - left
    axis[2] = 0.0
    e = unit(np.cross([0.0, 0.0, 1.0], axis), "horizontal shoulder axis")
    if facing == "anatomical":
        return e
    if facing == "hint":
        if kp.facing_hint is None:
            raise ValueError("facing='hint' needs a facing_hint in the keypoint record")
        ref = np.asarray(kp.facing_hint, float)
    elif facing == "towards_robot":
        if robot_position is None:
            raise ValueError("facing='towards_robot' needs the robot base position")
        ref = np.asarray(robot_position, float) - (left + right) / 2.0
    else:
        raise ValueError(f"unknown facing option {facing!r}")
    ref = ref.copy()
    ref[2] = 0.0
    return e if float(e @ ref) >= 0.0 else -e


def _extension_axis(
    kp: ReceiverKeypoints, e_fa: np.ndarray, plane: ExtensionPlane, c_sh: np.ndarray
) -> np.ndarray | None:
    if plane == "none":
        return None
    if plane == "auto":
        plane = "skeleton" if kp.extension_axis is not None else "vertical"
    if plane == "skeleton":
        if kp.extension_axis is None:
            raise ValueError("extension_plane='skeleton' needs an extension_axis in the keypoints")
        return unit(kp.extension_axis, "extension_axis")
    up = np.array([0.0, 0.0, 1.0])
    if plane == "vertical":
        # rotating e_fa about (e_fa x up) by a positive angle tilts it upwards
        return unit(np.cross(e_fa, up), "forearm x up (forearm is vertical)")
    if plane == "horizontal":
        wrist = np.asarray(kp.wrist, float)
        to_mid = c_sh - wrist
        axis = up if float(np.cross(e_fa, to_mid) @ up) >= 0 else -up
        return axis
    raise ValueError(f"unknown extension_plane option {plane!r}")


def _roll_frame(
    e_h: np.ndarray, R_min: np.ndarray, kp: ReceiverKeypoints, roll: RollPolicy, c_sh: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Palm normal and full hand rotation (columns X = e_h, Y = Z x X, Z = palm normal)."""
    if roll == "minimal":
        n = R_min @ np.asarray(MANO_PALM_NORMAL[kp.side], float)
    else:
        if roll in ("palm_up", "object_upright"):  # object_upright re-rolls in delivery_target
            ref = np.array([0.0, 0.0, 1.0])
        elif roll == "palm_medial":
            ref = c_sh - np.asarray(kp.wrist, float)
        else:
            raise ValueError(f"unknown roll option {roll!r}")
        n = ref - e_h * float(ref @ e_h)
        if np.linalg.norm(n) < 1e-6:  # hand axis along the reference: fall back to facing
            n = np.cross(e_h, [1.0, 0.0, 0.0])
    n = unit(n - e_h * float(n @ e_h), "palm normal")
    y = np.cross(n, e_h)
    return n, np.column_stack([e_h, y, n])


def compute_delivery_pose(
    kp: ReceiverKeypoints,
    options: DeliveryOptions = DeliveryOptions(),
    robot_position: np.ndarray | tuple[float, float, float] | None = None,
) -> DeliveryPose:
    """The paper's delivery position P and orientation R for one receiver."""
    left, right = np.asarray(kp.left_shoulder, float), np.asarray(kp.right_shoulder, float)
    elbow, wrist = np.asarray(kp.elbow, float), np.asarray(kp.wrist, float)
    c_sh = (left + right) / 2.0
    c_t = np.array([c_sh[0], c_sh[1], (c_sh[2] + kp.desk_height_m) / 2.0])
    if options.upper_arm == "midpoint":
        shoulder = c_sh
    elif options.upper_arm == "anatomical":
        shoulder = left if kp.side == "left" else right
    else:
        raise ValueError(f"unknown upper_arm option {options.upper_arm!r}")
    l_ua = float(np.linalg.norm(elbow - shoulder))
    l_fa = float(np.linalg.norm(wrist - elbow))
    r_star = float(np.hypot(l_ua, l_fa))
    rp = None if robot_position is None else np.asarray(robot_position, float)
    e_f = facing_direction(kp, options.facing, rp)
    P = c_t + r_star * e_f

    e_fa = unit(wrist - elbow, "forearm (elbow -> wrist)")
    deg = options.wrist_extension_deg
    if deg is None:
        deg = kp.wrist_extension_deg if kp.wrist_extension_deg is not None else 15.0
    axis = _extension_axis(kp, e_fa, options.extension_plane, c_sh)
    e_h = e_fa if axis is None else axis_angle(axis, np.radians(deg)) @ e_fa
    e_h = unit(e_h, "hand direction")
    R = min_rotation(MANO_DIRECTION[kp.side], e_h)
    n, R_hand = _roll_frame(e_h, R, kp, options.roll, c_sh)
    return DeliveryPose(
        shoulder_midpoint=_tup(c_sh),
        torso_center=_tup(c_t),
        upper_arm_length_m=l_ua,
        forearm_length_m=l_fa,
        comfortable_radius_m=r_star,
        facing_direction=_tup(e_f),
        position=_tup(P),
        forearm_direction=_tup(e_fa),
        extension_axis=None if axis is None else _tup(axis),
        wrist_extension_deg=float(deg if axis is not None else 0.0),
        hand_direction=_tup(e_h),
        rotation=_mat(R),
        palm_normal=_tup(n),
        hand_rotation=_mat(R_hand),
        side=kp.side,
        options=options,
        roll_search_deg=float(options.roll_search_deg),
    )
