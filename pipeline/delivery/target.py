"""From the receiver's target hand frame and the chosen grasp to the robot's tool target.

The chain of design.md: the hand predictor gives `T_object_hand` (object frame); the
delivery pose gives `T_world_hand` (palm centre at P, axes from e_h and the roll
policy). Then

    T_world_object = T_world_hand @ inv(T_object_hand)
    T_world_grasp  = T_world_object @ T_object_grasp
    T_base_grasp   = inv(T_world_base) @ T_world_grasp

so the object sits in the receiver's hand exactly as the hand predictor imagined it.
With a presentation offset d (`DeliveryOptions.presentation_offset_m`, 0 by default) the
object is handed that far out along the palm normal n instead, the hand left where it is:

    T_world_object = Trans(d n) @ T_world_hand @ inv(T_object_hand)

(an open static hand that does not close on the object is handed it in front of the palm).
Under `DeliveryOptions.palm_side` a predicted hand whose palm faces away from the object
is first turned over about its finger axis (`object_hand`), so the object lies on the
side the palm faces.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pipeline.delivery.frames import axis_angle, inv_T
from pipeline.delivery.pose import DeliveryPose
from pipeline.records import HandPose


@dataclass(frozen=True)
class DeliveryTarget:
    """Everything the robot needs to present the object (4x4 arrays, metres).

    `approach_direction_world` is the unit direction the object travels along in the
    final approach (towards the palm, i.e. minus the palm normal).
    """

    pose: DeliveryPose
    hand: HandPose
    T_object_hand: np.ndarray
    T_object_grasp: np.ndarray
    T_world_hand: np.ndarray
    T_world_object: np.ndarray
    T_world_grasp: np.ndarray
    T_world_base: np.ndarray
    T_base_grasp: np.ndarray
    approach_direction_world: tuple[float, float, float]


def _check_T(T: np.ndarray, name: str) -> np.ndarray:
    T = np.asarray(T, float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"{name} must be a finite 4x4 matrix, got shape {T.shape}")
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ValueError(f"{name} rotation part is not a proper rotation")
    return T


def upright_roll(T_world_hand: np.ndarray, T_object_hand: np.ndarray) -> np.ndarray:
    """Turn the hand about its own X (e_h) so the object's +Z points as close to world up as possible."""
    e_h = T_world_hand[:3, 0]
    up_obj_in_hand = T_object_hand[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    w = T_world_hand[:3, :3] @ up_obj_in_hand
    z = np.array([0.0, 0.0, 1.0])
    w_p, z_p = w - e_h * (w @ e_h), z - e_h * (z @ e_h)
    if np.linalg.norm(w_p) < 1e-9 or np.linalg.norm(z_p) < 1e-9:
        return T_world_hand
    phi = np.arctan2(np.cross(w_p, z_p) @ e_h, w_p @ z_p)
    out = T_world_hand.copy()
    out[:3, :3] = axis_angle(e_h, phi) @ T_world_hand[:3, :3]
    return out


def presented_hand(pose: DeliveryPose, T_object_hand: np.ndarray) -> np.ndarray:
    """`T_world_hand` the object is delivered into: the pose's frame, its roll policy, then its roll offset."""
    T_wh = pose.T_world_hand()
    if pose.options.roll == "object_upright":
        T_wh = upright_roll(T_wh, T_object_hand)
    if pose.roll_offset_rad:
        T_wh = T_wh.copy()
        T_wh[:3, :3] = axis_angle(T_wh[:3, 0], pose.roll_offset_rad) @ T_wh[:3, :3]
    return T_wh


def roll_offsets(pose: DeliveryPose, hand: HandPose) -> np.ndarray:
    """Turns about e_h (rad) the reachability check may try, in order: the policy's roll first,
    then alternately either way in `roll_step_deg` steps up to the pose's `roll_search_deg`.

    Under `object_upright`, turns that tilt the object more than `upright_tolerance_deg`
    beyond the policy's tilt are left out (a mug stays upright). The turn moves hand and
    object together: the object stays in the hand as predicted.
    """
    o = pose.options
    step = float(o.roll_step_deg)
    if pose.roll_search_deg <= 0 or step <= 0:
        return np.zeros(1)
    k = np.arange(1, int(np.floor(min(pose.roll_search_deg, 180.0) / step + 1e-9)) + 1)
    degs = np.concatenate([[0.0], np.column_stack([k * step, -k * step]).ravel()])
    degs = degs[(degs > -180.0 + 1e-9) | (degs == 0)]  # +180 and -180 are the same turn
    out = np.radians(degs)
    if o.roll == "object_upright":
        T_oh = hand.matrix()
        T_wh = presented_hand(replace(pose, roll_offset_rad=0.0), T_oh)
        e_h, R0 = T_wh[:3, 0], T_wh[:3, :3]
        z_obj = R0 @ T_oh[:3, :3].T[:, 2]
        # the object's +Z after each turn about e_h (Rodrigues, all turns at once)
        c, s = np.cos(out)[:, None], np.sin(out)[:, None]
        z = c * z_obj + s * np.cross(e_h, z_obj) + (1 - c) * e_h * float(e_h @ z_obj)
        tilt = np.degrees(np.arccos(np.clip(z[:, 2], -1.0, 1.0)))
        out = out[tilt <= tilt[0] + o.upright_tolerance_deg + 1e-9]
    return out


def object_hand(pose: DeliveryPose, hand: HandPose) -> np.ndarray:
    """`T_object_hand` the object is placed with: the predicted hand, turned 180 deg about its
    finger axis under `palm_side` when the object frame's origin lies behind its palm plane."""
    T_oh = hand.matrix()
    if pose.options.palm_side and float((inv_T(T_oh) @ np.array([0.0, 0.0, 0.0, 1.0]))[2]) < 0.0:
        T_oh = T_oh @ np.diag([1.0, -1.0, -1.0, 1.0])
    return T_oh


def delivery_target(
    pose: DeliveryPose,
    hand: HandPose,
    T_object_grasp: np.ndarray,
    T_world_base: np.ndarray,
) -> DeliveryTarget:
    """Target object pose and tool pose (world and base) for one handover."""
    if hand.frame != "object":
        raise ValueError(f"hand pose must be in the object frame, got frame {hand.frame!r}")
    T_og = _check_T(T_object_grasp, "T_object_grasp")
    T_wb = _check_T(T_world_base, "T_world_base")
    T_oh = object_hand(pose, hand)
    T_wh = presented_hand(pose, T_oh)
    n = T_wh[:3, 2]
    T_wo = T_wh @ inv_T(T_oh)
    T_wo[:3, 3] += pose.options.presentation_offset_m * n
    T_wg = T_wo @ T_og
    T_bg = inv_T(T_wb) @ T_wg
    return DeliveryTarget(
        pose=pose,
        hand=hand,
        T_object_hand=T_oh,
        T_object_grasp=T_og,
        T_world_hand=T_wh,
        T_world_object=T_wo,
        T_world_grasp=T_wg,
        T_world_base=T_wb,
        T_base_grasp=T_bg,
        approach_direction_world=(float(-n[0]), float(-n[1]), float(-n[2])),
    )
