"""The lift off the slot: straight up when that keeps clear of the receiver's hand, otherwise
up and away from it (or towards the robot), checked like every straight move."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pipeline.backends import deliver_object
from pipeline.delivery import compute_delivery_pose, delivery_target
from pipeline.delivery.frames import make_T, rot_z
from pipeline.lab import load_lab
from pipeline.objects import build_object_mesh, load_catalogue
from pipeline.perception.keypoints import ReceiverKeypoints
from pipeline.records import Constraints
from pipeline.robot.collision import HandVolume
from pipeline.robot.execution import HandoverFailure, HandoverRunner, HandoverTask, resting_pose
from pipeline.robot.grasp_choice import choose_grasp
from pipeline.robot.simulated_trial import make_scene, surface_height

# A seated left-handed receiver (a simulated participant's pose) whose hand, held out at the
# delivery pose, is next to the left slot: lifting the hammer straight up brings the gripper
# within the hand clearance for every grasp the selection prefers.
HAMMER_RECEIVER = ReceiverKeypoints(
    left_shoulder=(-0.7365, -0.6281, 1.0313), right_shoulder=(-0.2922, -0.6400, 1.0409),
    elbow=(-0.7392, -0.4628, 0.7781), wrist=(-0.7343, -0.2200, 0.8989), side="left", desk_height_m=0.735,
)


@pytest.fixture(scope="module")
def lab():
    return load_lab()


@pytest.fixture(scope="module")
def hammer(lab):
    cat = load_catalogue()
    om = build_object_mesh(cat["hammer"])
    V, F = np.asarray(om.mesh.vertices, float), np.asarray(om.mesh.faces)
    slot = lab.slot("left")
    T_pick = resting_pose(V, F, slot.xy, np.radians(slot.yaw_deg), surface_height(lab, slot))
    return cat, V, F, T_pick


def _choice(lab, hammer):
    cat, V, F, T_pick = hammer
    spec = cat["hammer"]
    pose = compute_delivery_pose(HAMMER_RECEIVER, robot_position=lab.T_world_base()[:3, 3])
    return pose, choose_grasp(lab, spec, human_region=spec.human_part, side="left", condition="FS",
                              constraints=Constraints.for_condition("FS"), policy="quality", seed=0,
                              T_world_object_pick=T_pick, delivery_pose=pose, scene=make_scene(lab), vertices=V, faces=F)


def test_lift_goes_away_from_the_hand_when_straight_up_is_too_close(lab, hammer, monkeypatch):
    cat, V, F, T_pick = hammer
    pose, choice = _choice(lab, hammer)
    assert choice.T_object_grasp is not None
    pose = replace(pose, roll_offset_rad=choice.delivery_roll_rad)  # as the chain delivers it
    target = delivery_target(pose, choice.hand, choice.T_object_grasp, lab.T_world_base())
    task = HandoverTask(choice.T_object_grasp, V, F, T_pick, target)
    home = np.array(lab.robot.home_joints_rad)
    scene = make_scene(lab)
    scene.set_hand(HandVolume.from_hand(target.T_world_hand))  # the receiver's hand held out, as the runner sees it
    keys = HandoverRunner(None, lab, scene).choose_key_poses(task, home)
    h = lab.handover
    lift = np.asarray(keys.lift_world_m)
    assert lift[2] == pytest.approx(h.lift_height_m)  # as high as the straight lift
    T_og = choice.T_object_grasp @ (make_T(rot_z(np.pi)) if keys.flipped_grasp else np.eye(4))
    p = (T_pick @ T_og)[:3, 3]
    away = p - target.T_world_hand[:3, 3]
    towards_base = lab.T_world_base()[:3, 3] - p
    assert max(lift[:2] @ away[:2], lift[:2] @ towards_base[:2]) > 0.9 * h.lift_height_m * min(
        np.linalg.norm(away[:2]), np.linalg.norm(towards_base[:2]))
    # the lifted configuration keeps the clearance from the receiver's hand and forearm
    assert scene.robot_clearance(np.array(keys.lift)) >= h.min_hand_clearance_m
    # with the straight lift only, the same grasp is refused at the pick
    monkeypatch.setattr(HandoverRunner, "_lift_offsets", lambda self, T, tgt: [np.array([0.0, 0.0, h.lift_height_m])])
    with pytest.raises(HandoverFailure, match="pick: no straight approach and lift"):
        HandoverRunner(None, lab, scene).choose_key_poses(task, home)
    _, straight_only = _choice(lab, hammer)
    assert straight_only.T_object_grasp is None and straight_only.exhausted


@pytest.mark.slow
def test_the_trial_runs_with_the_lift_away_from_the_hand(lab, hammer):
    cat, *_ = hammer
    trial, _ = deliver_object(lab, cat, "hammer", HAMMER_RECEIVER, "FS", seed=1, slot="left")
    e = trial.execution
    assert trial.success, trial.failure
    assert e.key_poses.lift_world_m is not None
    assert e.min_clearance_before_final_m >= lab.handover.min_hand_clearance_m
    assert not e.refused_commands
