"""The presentation's free turn about the hand axis: the reachability check tries it before
declaring a grasp unreachable, the chain delivers at the turn it found, and the object stays
in the hand as predicted."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pipeline.delivery import DeliveryOptions, compute_delivery_pose, delivery_target
from pipeline.delivery.frames import axis_angle
from pipeline.delivery.target import roll_offsets
from pipeline.lab import load_lab
from pipeline.objects import build_object_mesh, load_catalogue
from pipeline.perception.keypoints import ReceiverKeypoints
from pipeline.records import Constraints, HandPose
from pipeline.robot.execution import HandoverRunner, HandoverTask, resting_pose
from pipeline.robot.grasp_choice import choose_grasp
from pipeline.robot.simulated_trial import make_scene, surface_height

# A seated right-handed receiver (a simulated participant's pose) for whom none of the
# pan's first 100 grasps can be delivered at the object-upright roll.
PAN_RECEIVER = ReceiverKeypoints(
    left_shoulder=(-0.8901, -0.6622, 1.0808), right_shoulder=(-0.481, -0.6286, 1.0835),
    elbow=(-0.4833, -0.4793, 0.7682), wrist=(-0.5056, -0.2719, 0.9), side="right", desk_height_m=0.735,
)


@pytest.fixture(scope="module")
def lab():
    return load_lab()


@pytest.fixture(scope="module")
def pan(lab):
    cat = load_catalogue()
    om = build_object_mesh(cat["pan"])
    V, F = np.asarray(om.mesh.vertices, float), np.asarray(om.mesh.faces)
    slot = lab.slot("centre")
    T_pick = resting_pose(V, F, slot.xy, np.radians(slot.yaw_deg), surface_height(lab, slot))
    return cat["pan"], V, F, T_pick


def _choose(lab, pan, options: DeliveryOptions):
    spec, V, F, T_pick = pan
    pose = compute_delivery_pose(PAN_RECEIVER, options, robot_position=lab.T_world_base()[:3, 3])
    choice = choose_grasp(lab, spec, human_region=spec.human_part, side="right", condition="FS",
                          constraints=Constraints.for_condition("FS"), policy="quality", seed=0,
                          T_world_object_pick=T_pick, delivery_pose=pose, scene=make_scene(lab), vertices=V, faces=F)
    return pose, choice


@pytest.mark.slow
def test_turned_presentation_makes_the_pan_deliverable(lab, pan):
    _, fixed = _choose(lab, pan, DeliveryOptions(roll_search_deg=0.0))
    assert fixed.T_object_grasp is None and fixed.exhausted
    pose, choice = _choose(lab, pan, DeliveryOptions())
    assert choice.T_object_grasp is not None and choice.delivery_roll_rad != 0.0
    # FS's own preference among the grasps the arm can now execute: the first it would pick
    assert choice.selected_id == fixed.unreachable[len(choice.unreachable)][0]
    spec, V, F, T_pick = pan
    turned = replace(pose, roll_offset_rad=choice.delivery_roll_rad)
    nominal = delivery_target(pose, choice.hand, choice.T_object_grasp, lab.T_world_base())
    target = delivery_target(turned, choice.hand, choice.T_object_grasp, lab.T_world_base())
    # the hand keeps its palm centre and its wrist -> finger axis; only its roll about that axis changes,
    # and the object stays in it exactly as predicted (the hand takes the handle)
    assert target.T_world_hand[:3, 3] == pytest.approx(nominal.T_world_hand[:3, 3])
    e_h = nominal.T_world_hand[:3, 0]
    assert target.T_world_hand[:3, 0] == pytest.approx(e_h)
    R_turn = axis_angle(e_h, choice.delivery_roll_rad)
    assert target.T_world_hand[:3, :3] == pytest.approx(R_turn @ nominal.T_world_hand[:3, :3], abs=1e-9)
    assert target.T_world_object @ choice.hand.matrix() == pytest.approx(target.T_world_hand, abs=1e-9)
    # and the runner itself finds every key pose at that presentation (and none at the policy's roll)
    runner = HandoverRunner(None, lab, make_scene(lab))
    keys = runner.choose_key_poses(HandoverTask(choice.T_object_grasp, V, F, T_pick, target),
                                   np.array(lab.robot.home_joints_rad))
    assert keys.delivery is not None


def test_roll_offsets_keep_a_mug_upright(lab):
    cat = load_catalogue()
    from pipeline.grasp import SelectionOptions, plan_grasp

    spec = cat["mug"]
    hand = plan_grasp(spec, human_region=spec.human_part, side="right", mode="FS",
                      constraints=Constraints.for_condition("FS"),
                      options=SelectionOptions(max_opening_m=0.085)).selection.hand
    pose = compute_delivery_pose(PAN_RECEIVER, DeliveryOptions(roll_search_deg=180.0, upright_tolerance_deg=20.0),
                                 robot_position=lab.T_world_base()[:3, 3])
    offs = roll_offsets(pose, hand)
    assert offs[0] == 0.0 and len(set(np.round(np.degrees(offs)).tolist())) == len(offs)

    def tilt_deg(off):
        T = delivery_target(replace(pose, roll_offset_rad=float(off)), hand, np.eye(4), lab.T_world_base())
        return np.degrees(np.arccos(np.clip(T.T_world_object[2, 2], -1, 1)))

    base = tilt_deg(0.0)
    allowed = {round(float(np.degrees(o))) for o in offs}
    for deg in range(-150, 181, 30):  # every step the search could take: kept iff within the tolerance
        assert (deg in allowed) == (tilt_deg(np.radians(deg)) <= base + 20.0 + 1e-6), deg


def test_no_turn_for_a_hand_that_is_where_it_is(lab):
    hand = HandPose(center=(0.0, 0.0, 0.0), direction=(1.0, 0.0, 0.0), palm_normal=(0.0, 0.0, 1.0), side="right")
    pose = compute_delivery_pose(PAN_RECEIVER, DeliveryOptions(roll="minimal"), robot_position=(0.0, 0.0, 0.735))
    assert len(roll_offsets(pose, hand)) == 1 + 2 * 3  # +-30, +-60, +-90
    static = replace(pose, roll_search_deg=0.0)  # a static receiver's pose: the hand does not turn
    assert roll_offsets(static, hand).tolist() == [0.0]
    assert roll_offsets(compute_delivery_pose(PAN_RECEIVER, DeliveryOptions(roll_search_deg=0.0),
                                              robot_position=(0.0, 0.0, 0.735)), hand).tolist() == [0.0]


@pytest.mark.slow
def test_the_chain_delivers_at_the_turn_and_the_record_keeps_it(lab):
    import json

    from pipeline.backends import deliver_object
    from pipeline.handover import TrialResult
    from pipeline.jsonable import from_jsonable, to_jsonable
    from pipeline.robot.grasp_choice import rerun_grasp_choice

    cat = load_catalogue()
    trial, _ = deliver_object(lab, cat, "pan", PAN_RECEIVER, "FS", seed=0)
    assert trial.success, trial.failure
    assert trial.grasp.delivery_roll_rad != 0.0
    assert trial.delivery.roll_offset_rad == trial.grasp.delivery_roll_rad
    # the target the robot delivered to is the turned presentation
    turned = delivery_target(trial.delivery, trial.grasp.hand, trial.grasp.T_object_grasp, lab.T_world_base())
    assert trial.target.T_world_hand == pytest.approx(turned.T_world_hand)
    back = from_jsonable(TrialResult, json.loads(json.dumps(to_jsonable(trial))))
    assert back.delivery.roll_offset_rad == trial.delivery.roll_offset_rad
    assert rerun_grasp_choice(back.grasp, cat["pan"]) == trial.grasp.selected_id


@pytest.mark.slow
def test_a_methods_target_is_delivered_at_the_turn_its_choice_found(lab, pan):
    """`handover benchmark` delivers a method's choice through `MethodChoice.target`: for FS+reach
    it must be the turned presentation the reachability check found, as the chain delivers."""
    from pipeline.methods import choose_for_method

    spec, V, F, T_pick = pan
    pose = compute_delivery_pose(PAN_RECEIVER, DeliveryOptions(), robot_position=lab.T_world_base()[:3, 3])
    mc = choose_for_method("FS+reach", lab, spec, human_region=spec.human_part, side="right",
                           T_world_object_pick=T_pick, delivery_pose=pose, scene=make_scene(lab),
                           vertices=V, faces=F, seed=0, policy="quality")
    assert mc.grasp.T_object_grasp is not None and mc.grasp.delivery_roll_rad != 0.0
    turned = replace(pose, roll_offset_rad=mc.grasp.delivery_roll_rad)
    expected = delivery_target(turned, mc.grasp.hand, mc.grasp.T_object_grasp, lab.T_world_base())
    assert mc.target(lab.T_world_base()).T_world_grasp == pytest.approx(expected.T_world_grasp, abs=1e-12)
