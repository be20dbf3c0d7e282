"""A delivery that presents the object's handle to the receiver (handover-va's orientation).

The chain's delivery puts the object in the receiving hand as the hand predictor imagined
it (`delivery_target`). A method that instead presents a handle keeps the receiver's hand
where the delivery pose puts it (under `object_upright`, the palm-up start the pose stores,
recorded as `roll="palm_up"`: no object-dependent roll) and turns the object, by the least
rotation from where the chain would have put it, until its axis from the functional part to
the handle points horizontally at the receiver (`-e_f`, the facing direction reversed). The
handle's centre is placed opposite the palm centre: along the palm normal, as far from the
palm as the predicted hand holds it (so the handle lies over the palm, not through the hand).
The hand's pose in the object frame then follows from the two, so
`delivery_target(pose, hand, ...)` reproduces exactly this object pose.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from pipeline.delivery.frames import inv_T, min_rotation, unit
from pipeline.delivery.pose import DeliveryPose
from pipeline.delivery.target import upright_roll
from pipeline.records import HandPose


def chain_object_pose(pose: DeliveryPose, hand: HandPose) -> np.ndarray:
    """`T_world_object` where the chain's delivery puts the object for this hand."""
    T_oh = hand.matrix()
    T_wh = pose.T_world_hand()
    if pose.options.roll == "object_upright":
        T_wh = upright_roll(T_wh, T_oh)
    return T_wh @ inv_T(T_oh)


def handle_towards_receiver(
    pose: DeliveryPose,
    hand: HandPose,
    handle_point: np.ndarray,
    functional_point: np.ndarray,
) -> tuple[DeliveryPose, HandPose, np.ndarray]:
    """`(pose, hand, T_world_object)` presenting the handle to the receiver.

    `hand` is the predicted hand on the handle (object frame); `handle_point` and
    `functional_point` (object frame, metres) define the utility axis. The returned pose's
    `hand_rotation` is used as given (an `object_upright` pose comes back as `palm_up`) and
    the returned hand is the receiver's hand expressed in the turned object's frame.
    """
    h = np.asarray(handle_point, float)
    u_obj = unit(h - np.asarray(functional_point, float), "functional part -> handle axis")
    r = -np.asarray(pose.facing_direction, float)
    r[2] = 0.0
    r = unit(r, "direction to the receiver")
    T0 = chain_object_pose(pose, hand)
    R = min_rotation(T0[:3, :3] @ u_obj, r) @ T0[:3, :3]
    presented = pose
    if pose.options.roll == "object_upright":  # its stored hand_rotation is the palm-up start
        presented = replace(pose, options=replace(pose.options, roll="palm_up"))
    T_wh = presented.T_world_hand()
    standoff = float(np.linalg.norm(np.asarray(hand.center, float) - h))
    T_wo = np.eye(4)
    T_wo[:3, :3] = R
    T_wo[:3, 3] = T_wh[:3, 3] + standoff * T_wh[:3, 2] - R @ h
    T_oh = inv_T(T_wo) @ T_wh
    new_hand = HandPose(
        center=tuple(float(x) for x in T_oh[:3, 3]),
        direction=tuple(float(x) for x in T_oh[:3, 0]),
        palm_normal=tuple(float(x) for x in T_oh[:3, 2]),
        side=hand.side,
    )
    return presented, new_hand, T_wo
