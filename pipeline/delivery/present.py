"""A delivery that presents the object's handle to the receiver (handover-va's orientation).

The chain's delivery puts the object in the receiving hand as the hand predictor imagined
it (`delivery_target`). A method that instead presents a handle keeps the receiver's hand
where the delivery pose puts it (under `object_upright`, the palm-up start the pose stores,
recorded as `roll="palm_up"`: no object-dependent roll) and turns the object, by the least
rotation from where the chain would have put it, until its axis from the functional part to
the handle points horizontally at the receiver (`-e_f`, the facing direction reversed), then
about that axis (in `ROLL_STEP_DEG` steps) so the object lies as low over the palm as it can. It is
placed opposite the palm centre, handle first: the handle's axis runs through the point
`q = P + s n` (P the palm centre, n the palm normal) and the object's end on the receiver's
side lies in the plane through q across that axis. `s` is as far from the palm as the
predicted hand holds the handle, or more if needed so every point of the object lies at least
`PALM_CLEARANCE_M` out along n: the hand's boxes lie within 0.012 m of the palm plane
(`pipeline.hand.volume`), so the presented object never passes through the hand, whether the
palm faces up (the study's delivery) or the robot (a static receiver). The hand's pose in
the object frame then follows, so `delivery_target(pose, hand, ...)` reproduces exactly this
object pose.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from pipeline.delivery.frames import axis_angle, inv_T, min_rotation, unit
from pipeline.delivery.pose import DeliveryPose
from pipeline.delivery.target import upright_roll
from pipeline.records import HandPose

#: Every point of a presented object lies at least this far out along the palm normal.
PALM_CLEARANCE_M = 0.02
#: The turns about the presented axis tried, in degrees.
ROLL_STEP_DEG = 5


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
    points: np.ndarray,
) -> tuple[DeliveryPose, HandPose, np.ndarray]:
    """`(pose, hand, T_world_object)` presenting the handle to the receiver.

    `hand` is the predicted hand on the handle (object frame); `handle_point` and
    `functional_point` (object frame, metres) define the utility axis; `points (K, 3)` are
    the object's vertices (object frame), whose extent along the axis fixes where the
    handle's end is. The returned pose's
    `hand_rotation` is used as given (an `object_upright` pose comes back as `palm_up`) and
    the returned hand is the receiver's hand expressed in the turned object's frame.
    """
    h = np.asarray(handle_point, float)
    u_obj = unit(h - np.asarray(functional_point, float), "functional part -> handle axis")
    r = -np.asarray(pose.facing_direction, float)
    r[2] = 0.0
    r = unit(r, "direction to the receiver")
    presented = pose
    if pose.options.roll == "object_upright":  # its stored hand_rotation is the palm-up start
        presented = replace(pose, options=replace(pose.options, roll="palm_up"))
    T_wh = presented.T_world_hand()
    n = T_wh[:3, 2]
    T0 = chain_object_pose(pose, hand)
    R0 = min_rotation(T0[:3, :3] @ u_obj, r) @ T0[:3, :3]
    # the turn about the axis itself: the one that keeps the object lowest over the palm
    rel0 = (np.asarray(points, float) - h) @ R0.T  # object points about the handle centre, world axes
    end = float(np.max(rel0 @ r))  # the handle's end beyond its centre, towards the receiver (turn-invariant)
    turns = [axis_angle(r, a) for a in np.radians(np.arange(0, 360, ROLL_STEP_DEG))]
    n_turned = np.stack([Rt.T @ n for Rt in turns], axis=1)  # (3, T): n seen from each turned object
    lowest = (rel0 @ n_turned).min(axis=0) - end * float(r @ n)  # lowest point along n when s = 0
    k = int(np.argmax(lowest))  # ties: the smallest turn
    R = turns[k] @ R0
    s = max(float(np.linalg.norm(np.asarray(hand.center, float) - h)), PALM_CLEARANCE_M - float(lowest[k]))
    T_wo = np.eye(4)
    T_wo[:3, :3] = R
    T_wo[:3, 3] = T_wh[:3, 3] + s * n - end * r - R @ h
    T_oh = inv_T(T_wo) @ T_wh
    new_hand = HandPose(
        center=tuple(float(x) for x in T_oh[:3, 3]),
        direction=tuple(float(x) for x in T_oh[:3, 0]),
        palm_normal=tuple(float(x) for x in T_oh[:3, 2]),
        side=hand.side,
    )
    return presented, new_hand, T_wo
