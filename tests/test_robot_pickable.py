"""Candidates the pick rules out for every receiver: masked out before the per-trial checks,
so the check budget goes to grasps a receiver could change, and a recorded choice re-runs."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.delivery import compute_delivery_pose, delivery_target
from pipeline.delivery.frames import make_T, rot_z
from pipeline.grasp import object_candidates
from pipeline.lab import load_lab
from pipeline.objects import build_object_mesh, load_catalogue
from pipeline.perception.keypoints import ReceiverKeypoints
from pipeline.records import Constraints
from pipeline.robot.collision import HandVolume
from pipeline.robot.execution import HandoverFailure, HandoverRunner, HandoverTask, resting_pose
from pipeline.robot.grasp_choice import MAX_REACH_CHECKS, choose_grasp, rerun_grasp_choice
from pipeline.robot.kinematics import ik_wrapped
from pipeline.robot.reach import UNPICKABLE_REASON, charged_drops, from_below, pickable
from pipeline.robot.simulated_trial import make_scene, surface_height

# A seated left-handed receiver (a simulated participant's pose); the toothbrush on the right
# slot, next to the robot's base, where most of its grasps have no IK branch at all.
RECEIVER = ReceiverKeypoints(
    left_shoulder=(-0.7688, -0.6322, 1.1395), right_shoulder=(-0.346, -0.6321, 1.1367),
    elbow=(-0.7636, -0.5503, 0.8552), wrist=(-0.7624, -0.2702, 0.8767), side="left", desk_height_m=0.735,
)


@pytest.fixture(scope="module")
def lab():
    return load_lab()


@pytest.fixture(scope="module")
def toothbrush(lab):
    spec = load_catalogue()["toothbrush"]
    om = build_object_mesh(spec)
    V, F = np.asarray(om.mesh.vertices, float), np.asarray(om.mesh.faces)
    slot = lab.slot("right")
    T_pick = resting_pose(V, F, slot.xy, np.radians(slot.yaw_deg), surface_height(lab, slot))
    return spec, V, F, T_pick


def _choose(lab, toothbrush):
    spec, V, F, T_pick = toothbrush
    pose = compute_delivery_pose(RECEIVER, robot_position=lab.T_world_base()[:3, 3])
    return choose_grasp(lab, spec, human_region=spec.human_part, side="left", condition="FS",
                        constraints=Constraints.for_condition("FS"), policy="quality", seed=0,
                        T_world_object_pick=T_pick, delivery_pose=pose, scene=make_scene(lab), vertices=V, faces=F)


@pytest.fixture(scope="module")
def hand():
    """The hand the FS selection predicts on the toothbrush's handle (left side)."""
    from pipeline.grasp import SelectionOptions, plan_grasp

    return plan_grasp(load_catalogue()["toothbrush"], human_region="handle", side="left", mode="FS",
                      constraints=Constraints.for_condition("FS"),
                      options=SelectionOptions(max_opening_m=0.085)).selection.hand


def test_unpickable_candidates_fail_the_runner_for_a_receiver_and_pickable_ones_have_ik(lab, toothbrush, hand):
    spec, V, F, T_pick = toothbrush
    T_all = object_candidates(spec).grasps.T
    ok = pickable(lab, make_scene(lab), T_pick, T_all)
    below = from_below(T_pick, T_all)
    out = np.flatnonzero(~ok & ~below)
    assert len(out) > 100  # most of the toothbrush's grasps, beside the base
    pose = compute_delivery_pose(RECEIVER, robot_position=lab.T_world_base()[:3, 3])
    scene = make_scene(lab)
    runner = HandoverRunner(None, lab, scene)
    home = np.array(lab.robot.home_joints_rad)
    for i in out[:: max(1, len(out) // 12)]:  # the runner's own search refuses them at the pick
        target = delivery_target(pose, hand, T_all[i], lab.T_world_base())
        scene.set_hand(HandVolume.from_hand(target.T_world_hand))
        with pytest.raises(HandoverFailure) as e:
            runner.choose_key_poses(HandoverTask(T_all[i], V, F, T_pick, target), home)
        assert "delivery" not in str(e.value), str(e.value)
    scene.set_hand(None)
    h = lab.handover
    for i in np.flatnonzero(ok & ~below)[::25]:  # a kept one: pre-grasp and grasp IK, free of the table and post
        has = []
        for flip in (np.eye(4), make_T(rot_z(np.pi))):
            T_g = T_pick @ T_all[i] @ flip
            both = True
            for T in (T_g @ make_T(None, (0, 0, -h.pregrasp_distance_m)), T_g):
                W = ik_wrapped(runner._flange(T), runner.limits, tol=1e-5)
                both &= any(scene.is_valid(q) and runner._in_workspace(q) for q in W)
            has.append(both)
        assert any(has), i


def test_the_budget_goes_to_grasps_a_receiver_could_change(lab, toothbrush, monkeypatch):
    choice = _choose(lab, toothbrush)
    assert choice.T_object_grasp is not None and not choice.exhausted
    free = [g for g, why in choice.unreachable if why == UNPICKABLE_REASON]
    assert len(free) > 50 and len(choice.unreachable) > MAX_REACH_CHECKS  # more dropped than the budget allows
    assert charged_drops(choice.unreachable) == choice.reach_checks - 1 < MAX_REACH_CHECKS
    assert rerun_grasp_choice(choice, toothbrush[0]) == choice.selected_id
    # without the mask, the same trial spends its checks on them and finds nothing
    monkeypatch.setattr("pipeline.robot.reach.pickable", lambda lab, scene, T_pick, T: np.ones(len(T), bool))
    blind = _choose(lab, toothbrush)
    assert blind.T_object_grasp is None and blind.exhausted and len(blind.unreachable) == MAX_REACH_CHECKS
    # every grasp the blind walk dropped is dropped by the masked walk too; the ones masked out
    # failed the runner's own checks at the pick, never at the delivery
    blind_why = dict(blind.unreachable)
    assert set(blind_why) <= {g for g, _ in choice.unreachable}
    assert set(free) & set(blind_why)
    assert all("delivery" not in blind_why[g] for g in set(free) & set(blind_why))


@pytest.mark.slow
def test_turns_are_skipped_only_for_grasps_no_turn_can_make_reachable(lab, toothbrush, hand, monkeypatch):
    """Both shortcuts of the walk (no turn tried for a grasp the arm cannot pick without a receiver;
    no key-pose search at a presentation whose delivery pose has no collision-free IK) answer
    what the full search answers, turn by turn."""
    from pipeline.robot.execution import HandoverRunner
    from pipeline.robot.reach import ReachChecker

    spec, V, F, T_pick = toothbrush
    T_all = object_candidates(spec).grasps.T
    pose = compute_delivery_pose(RECEIVER, robot_position=lab.T_world_base()[:3, 3])
    keep = np.flatnonzero(pickable(lab, make_scene(lab), T_pick, T_all) & ~from_below(T_pick, T_all))[:40]
    fast = ReachChecker(lab, make_scene(lab), V, F, T_pick, pose, hand)
    taken = {"pick": 0, "delivery": 0}
    real_pick, real_delivery = ReachChecker._pick_possible, HandoverRunner.delivery_ik_possible

    def pick_possible(self, T, pose=None):
        if self is not fast:
            return True  # the full search: every turn tried
        ok = real_pick(self, T, pose)
        taken["pick"] += not ok
        return ok

    def delivery_ik_possible(self, task):
        if self is not fast.runner:
            return True, True  # the full search: every variant searched
        ok = real_delivery(self, task)
        taken["delivery"] += not any(ok)
        return ok

    monkeypatch.setattr(ReachChecker, "_pick_possible", pick_possible)
    monkeypatch.setattr(HandoverRunner, "delivery_ik_possible", delivery_ik_possible)
    full = ReachChecker(lab, make_scene(lab), V, F, T_pick, pose, hand)
    assert len(fast.offsets) > 1
    for i in keep:
        assert fast(T_all[i], int(i))[0] == full(T_all[i], int(i))[0], i
    assert fast.roll_of == full.roll_of  # found at the same turn
    assert taken["delivery"] > 0  # the shortcut was taken for some, and changed no answer


def test_a_trial_whose_feasible_grasps_are_all_unreachable_is_a_plan_failure(lab, monkeypatch):
    from pipeline.backends import deliver_object

    # every candidate ruled out at the pick: fewer drops than the budget, none reachable
    monkeypatch.setattr("pipeline.robot.reach.pickable", lambda lab, scene, T_pick, T: np.zeros(len(T), bool))
    trial, _ = deliver_object(lab, load_catalogue(), "toothbrush", RECEIVER, "FS", seed=1, slot="right")
    g = trial.grasp
    assert g.T_object_grasp is None and not g.exhausted and g.unreachable
    assert trial.failure_stage == "plan" and trial.failure.startswith(f"plan: none of the {len(g.unreachable)} feasible")
