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


def _object_on(lab, object_id: str, slot_name: str):
    spec = load_catalogue()[object_id]
    om = build_object_mesh(spec)
    V, F = np.asarray(om.mesh.vertices, float), np.asarray(om.mesh.faces)
    slot = lab.slot(slot_name)
    T_pick = resting_pose(V, F, slot.xy, np.radians(slot.yaw_deg), surface_height(lab, slot))
    T_all = object_candidates(spec).grasps.T
    keep = np.flatnonzero(pickable(lab, make_scene(lab), T_pick, T_all) & ~from_below(T_pick, T_all))
    return spec, V, F, T_pick, T_all[keep[::12][:14]]


@pytest.fixture(scope="module")
def pan_right(lab):
    """The pan on the right slot, beside the robot's base: most of its grasps cannot be lifted clear."""
    return _object_on(lab, "pan", "right")


@pytest.fixture(scope="module")
def mug_centre(lab):
    return _object_on(lab, "mug", "centre")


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
        assert pick_test.pick_known(runner, task, home) is None  # nothing remembered yet
        direct = any(runner._choose_variant(task, home, flip, [], pick_only=True) for flip in (False, True))
        runner._reset_hold()
        remembered = pick_test.pick_possible_without_receiver(runner, task, home)
        assert remembered == direct
        assert pick_test.pick_known(runner, task, home) is remembered  # and now known without computing
        answers.append(direct)
    assert not all(answers)  # some of the pan's grasps cannot be picked on this slot
    # a fresh runner and scene (the next trial) find the answers remembered
    assert [pick_test.pick_known(HandoverRunner(None, lab, make_scene(lab)), _task(lab, V, F, T_pick, T)[0], home)
            for T in grasps] == answers


def test_with_a_receiver_in_the_scene_nothing_is_remembered(lab, pan_right):
    spec, V, F, T_pick, grasps = pan_right
    scene = make_scene(lab)
    task, _, _ = _task(lab, V, F, T_pick, grasps[0])
    scene.set_hand(HandVolume.from_hand(task.target.T_world_hand))
    with pytest.raises(ValueError, match="without a receiver"):
        pick_test.pick_known(HandoverRunner(None, lab, scene), task, np.array(lab.robot.home_joints_rad))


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


def _pick_move_by_move(runner, task, home, flip, lifts, clear):
    """The key-pose search's pick as it reads without memory: pre-grasp branches valid with the
    receiver, each straight approach, then each lift, followed and checked one by one."""
    from pipeline.delivery.frames import inv_T, make_T, rot_z
    from pipeline.robot.execution import grasp_width
    from pipeline.robot.kinematics import ik_all

    T_og = task.T_object_grasp @ (make_T(rot_z(np.pi)) if flip else np.eye(4))
    T_pick = task.T_world_object_pick @ T_og
    T_pre = T_pick @ make_T(None, (0, 0, -lab_h(runner).pregrasp_distance_m))
    runner._reset_hold()
    pre = ik_all(runner._flange(T_pre), runner.limits, home)
    pre = [q for q, ok in zip(pre, runner._valid_many(np.array(pre), clear) if pre else []) if ok]
    opening = grasp_width(task.vertices, task.faces, T_og, runner.lab.gripper.max_opening_m)
    for q_pre in pre:
        Qa = runner._linear_ok(q_pre, T_pick, clear)
        if Qa is None:
            continue
        runner._set_held(task, inv_T(T_og))
        runner._set_opening(opening)
        for k, d, T_lift in lifts:
            Ql = runner._linear_ok(Qa[-1], T_lift, clear)
            if Ql is not None:
                runner._reset_hold()
                return bool(pre), (q_pre, Qa[-1], Ql[-1], None if k == 0 else tuple(float(x) for x in d))
        runner._reset_hold()
    return bool(pre), None


def lab_h(runner):
    return runner.lab.handover


def test_the_batched_pick_with_a_receiver_finds_what_the_move_by_move_search_finds(lab, pan_right, mug_centre):
    from pipeline.delivery.frames import make_T, rot_z
    from pipeline.robot.execution import PLANNING_MARGIN_M

    home = np.array(lab.robot.home_joints_rad)
    clear = lab.handover.min_hand_clearance_m + PLANNING_MARGIN_M
    found_any = blocked = 0
    # the study's seated receiver, and a hand held out right beside the slot
    cases = [(obj, shift) for obj in (pan_right, mug_centre) for shift in (None, (0.12, 0.0, 0.10))]
    for (spec, V, F, T_pick, grasps), shift in cases:
        for T_og in grasps:
            task, _, _ = _task(lab, V, F, T_pick, T_og)
            T_wh = task.target.T_world_hand.copy()
            if shift is not None:
                T_wh[:3, 3] = (T_pick @ T_og)[:3, 3] + np.asarray(shift)
            scene = make_scene(lab)
            scene.set_hand(HandVolume.from_hand(T_wh))
            runner = HandoverRunner(None, lab, scene)
            for flip in (False, True):
                T_tool = T_pick @ (T_og @ (make_T(rot_z(np.pi)) if flip else np.eye(4)))  # as the search writes it
                lifts = [(k, d, make_T(None, d) @ T_tool) for k, d in enumerate(runner._lift_offsets(T_tool, task.target))]
                batched = pick_test.receiver_pick(runner, task, home, flip, lifts, clear)
                reference = _pick_move_by_move(runner, task, home, flip, lifts, clear)
                assert batched[0] == reference[0]
                assert (batched[1] is None) == (reference[1] is None)
                if reference[1] is not None:
                    found_any += 1
                    for a, b in zip(batched[1][:3], reference[1][:3]):
                        np.testing.assert_array_equal(a, b)
                    assert batched[1][3] == reference[1][3]
                elif reference[0]:
                    blocked += 1
    assert found_any and blocked  # both outcomes met


def test_the_hand_core_lies_inside_the_hand_at_every_turn_about_its_axis():
    from pipeline.delivery.frames import axis_angle
    from pipeline.robot.collision import CollisionScene

    T_wh = np.eye(4)
    T_wh[:3, :3] = axis_angle(np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8]), 0.7)
    T_wh[:3, 3] = (-0.6, -0.3, 0.95)
    hand = HandVolume.from_hand(T_wh)
    scene = CollisionScene(np.eye(4), np.eye(4), np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 0.7]))
    scene.set_hand_core(hand)
    core = scene._hand_vols[0]
    # points on the core capsule's surface, in the hand frame, must be inside the box at every turn
    rng = np.random.default_rng(0)
    t = rng.uniform(0, 1, 400)[:, None]
    dirs = rng.normal(size=(400, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    pts = core.a + t * (core.b - core.a) + core.radius * dirs * 0.999
    lo, hi = np.asarray(hand.box_min), np.asarray(hand.box_max)
    for turn in np.radians([0, 30, 90, 150, 180, -60]):
        T = T_wh.copy()
        T[:3, :3] = axis_angle(T_wh[:3, 0], turn) @ T_wh[:3, :3]
        local = (pts - T[:3, 3]) @ T[:3, :3]
        assert np.all((local >= lo - 1e-12) & (local <= hi + 1e-12)), np.degrees(turn)
    assert core.radius == pytest.approx(min(-lo[1], hi[1], -lo[2], hi[2]))
    assert scene._hand_vols[1].radius == hand.forearm_radius_m  # the forearm as it is


@pytest.mark.parametrize("which", ["mug_centre", "hammer_left"])
def test_the_core_shortcut_changes_no_answer(lab, which, request, monkeypatch):
    """No turn is tried for a grasp the receiver's turn-invariant part blocks, and the walk
    answers (reachable, and at which turn) as it does trying every turn."""
    spec, V, F, T_pick, grasps = (_object_on(lab, "hammer", "left") if which == "hammer_left"
                                  else request.getfixturevalue(which))
    _, pose, hand = _task(lab, V, F, T_pick, grasps[0])
    taken = []
    real = ReachChecker._pick_possible

    def core(self, T, p=None):
        ok = real(self, T, p)
        if p is not None:
            taken.append(not ok)
        return ok

    monkeypatch.setattr(ReachChecker, "_pick_possible", core)
    fast = ReachChecker(lab, make_scene(lab), V, F, T_pick, pose, hand)
    answers = [fast(T, i) for i, T in enumerate(grasps)]
    monkeypatch.setattr(ReachChecker, "_pick_possible", lambda self, T, p=None: True if p is not None else real(self, T))
    full = ReachChecker(lab, make_scene(lab), V, F, T_pick, pose, hand)
    assert [full(T, i)[0] for i, T in enumerate(grasps)] == [ok for ok, _ in answers]
    assert fast.roll_of == full.roll_of
    if which == "hammer_left":
        assert any(taken)  # the shortcut was taken
