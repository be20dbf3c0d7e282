"""The remembered no-receiver pick test answers what the key-pose search's own pick half answers,
and a walk that uses it drops the same grasps as one that does not."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.delivery import compute_delivery_pose, delivery_target
from pipeline.grasp import object_candidates
from pipeline.lab import load_lab
from pipeline.objects import build_object_mesh, load_catalogue
from pipeline.robot import pick_test
from pipeline.robot.collision import HandVolume
from pipeline.robot.execution import HandoverRunner, HandoverTask, resting_pose
from pipeline.robot.reach import REMEMBERED_PICK_REASON, ReachChecker, from_below, pickable
from pipeline.robot.simulated_trial import make_scene, surface_height
from tests.test_robot_pickable import RECEIVER


@pytest.fixture(scope="module")
def lab():
    return load_lab()


@pytest.fixture(scope="module")
def pan_right(lab):
    """The pan on the right slot, beside the robot's base: most of its grasps cannot be lifted clear."""
    spec = load_catalogue()["pan"]
    om = build_object_mesh(spec)
    V, F = np.asarray(om.mesh.vertices, float), np.asarray(om.mesh.faces)
    slot = lab.slot("right")
    T_pick = resting_pose(V, F, slot.xy, np.radians(slot.yaw_deg), surface_height(lab, slot))
    T_all = object_candidates(spec).grasps.T
    keep = np.flatnonzero(pickable(lab, make_scene(lab), T_pick, T_all) & ~from_below(T_pick, T_all))
    return spec, V, F, T_pick, T_all[keep[::12][:14]]


def _task(lab, V, F, T_pick, T_og):
    pose = compute_delivery_pose(RECEIVER, robot_position=lab.T_world_base()[:3, 3])
    from pipeline.grasp import SelectionOptions, plan_grasp
    from pipeline.records import Constraints

    hand = plan_grasp(load_catalogue()["pan"], human_region="handle", side="left", mode="FS",
                      constraints=Constraints.for_condition("FS"),
                      options=SelectionOptions(max_opening_m=0.085)).selection.hand
    return HandoverTask(T_og, V, F, T_pick, delivery_target(pose, hand, T_og, lab.T_world_base())), pose, hand


def test_remembered_answers_equal_the_search_pick_half(lab, pan_right, monkeypatch):
    spec, V, F, T_pick, grasps = pan_right
    monkeypatch.setattr(pick_test, "_MEMO", type(pick_test._MEMO)())
    runner = HandoverRunner(None, lab, make_scene(lab))
    home = np.array(lab.robot.home_joints_rad)
    answers = []
    for T_og in grasps:
        task, _, _ = _task(lab, V, F, T_pick, T_og)
        assert pick_test.pick_known(runner, task) is None  # nothing remembered yet
        direct = any(runner._choose_variant(task, home, flip, [], pick_only=True) for flip in (False, True))
        runner._reset_hold()
        remembered = pick_test.pick_possible_without_receiver(runner, task)
        assert remembered == direct
        assert pick_test.pick_known(runner, task) is remembered  # and now known without computing
        answers.append(direct)
    assert not all(answers)  # some of the pan's grasps cannot be picked on this slot
    # a fresh runner and scene (the next trial) find the answers remembered
    assert [pick_test.pick_known(HandoverRunner(None, lab, make_scene(lab)), _task(lab, V, F, T_pick, T)[0])
            for T in grasps] == answers


def test_with_a_receiver_in_the_scene_nothing_is_remembered(lab, pan_right):
    spec, V, F, T_pick, grasps = pan_right
    scene = make_scene(lab)
    task, _, _ = _task(lab, V, F, T_pick, grasps[0])
    scene.set_hand(HandVolume.from_hand(task.target.T_world_hand))
    with pytest.raises(ValueError, match="without a receiver"):
        pick_test.pick_known(HandoverRunner(None, lab, scene), task)


def test_a_walk_using_the_remembered_test_drops_the_same_grasps(lab, pan_right, monkeypatch):
    spec, V, F, T_pick, grasps = pan_right
    _, pose, hand = _task(lab, V, F, T_pick, grasps[0])
    first = ReachChecker(lab, make_scene(lab), V, F, T_pick, pose, hand)
    fresh = [first(T)[0] for T in grasps]  # fills the memory
    again = ReachChecker(lab, make_scene(lab), V, F, T_pick, pose, hand)
    answers = [again(T) for T in grasps]
    assert [ok for ok, _ in answers] == fresh
    assert any(why == REMEMBERED_PICK_REASON for _, why in answers)  # settled from memory
    monkeypatch.setattr(ReachChecker, "_pick_known", lambda self, T: None)
    unaided = ReachChecker(lab, make_scene(lab), V, F, T_pick, pose, hand)
    assert [unaided(T)[0] for T in grasps] == fresh
