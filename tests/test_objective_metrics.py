"""pipeline/evaluation: each objective check on constructed cases that pass and fail it, and the
companion benchmark's twelve recorded trials (tests/fixtures/r2handoversim/trials/)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pipeline.delivery.frames import make_T
from pipeline.evaluation.checks import (
    closing_width, finger_usage_share, joint_motion_radii, path_clearance, reach_gap, stability_ok,
)
from pipeline.evaluation.records import CHECKS, first_failure, make_metrics
from pipeline.evaluation.recorded import (
    RecordedTrialError, evaluate_recorded, load_recorded_trial, parse_recorded_trial,
)
from pipeline.grasp.geometry import BoxGeometry, OrientedBox
from pipeline.lab import GripperConfig
from pipeline.robot.collision import CollisionScene
from pipeline.robot.kinematics import fk

TRIALS = Path(__file__).parent / "fixtures" / "r2handoversim" / "trials"
T_FG = GripperConfig().T_flange_grasp()


def _box(center, half, label="part"):
    return OrientedBox(np.asarray(center, float), np.asarray(half, float), np.eye(3), label)


def _grasp_down(z=0.0):
    """A grasp closing along object Y, approaching from above (+Z of the grasp = -Z of the object)."""
    return np.array([[1.0, 0, 0, 0], [0, -1.0, 0, 0], [0, 0, -1.0, z], [0, 0, 0, 1.0]])


# ---------------------------------------------------------------------- first failure
def test_first_failure_follows_the_benchmark_order_and_skips_checks_that_do_not_apply():
    assert CHECKS == ("stability", "plan", "reach", "affordance", "safe")
    assert first_failure({"stability": True, "plan": None, "reach": False, "safe": False}) == "reach"
    assert first_failure({c: True for c in CHECKS}) is None
    m = make_metrics({"stability": True, "plan": True, "reach": True, "affordance": None, "safe": True})
    assert m.success and m.first_failure is None
    # a trial whose reach was never decided is not a success even though nothing failed
    assert not make_metrics({"stability": True, "plan": True, "reach": None, "safe": True}).success


# ---------------------------------------------------------------------- stability
def test_width_along_the_closing_axis_decides_stability():
    # a 0.06 m wide handle (along Y) under the pads, a 0.12 m wide head above them
    g = BoxGeometry("t", [_box((0, 0, -0.05), (0.02, 0.03, 0.05), "handle"), _box((0, 0, 0.05), (0.02, 0.06, 0.02), "head")],
                    {"usage": [_box((0, 0, 0.05), (0.02, 0.06, 0.02))]})
    w_handle = closing_width(g, _grasp_down(-0.05), 0.085)
    assert w_handle == pytest.approx(0.06, abs=1e-6)
    assert stability_ok(w_handle, 0.085)
    w_head = closing_width(g, _grasp_down(0.05), 0.085)
    assert w_head == pytest.approx(0.12, abs=1e-6)
    assert not stability_ok(w_head, 0.085)
    # pads closing beside the object: nothing to hold
    off = _grasp_down(-0.05)
    off[0, 3] = 0.2
    assert closing_width(g, off, 0.085) == 0.0 and not stability_ok(0.0, 0.085)


# ---------------------------------------------------------------------- affordance
def test_fingers_on_the_usage_region_fail_affordance_and_off_it_pass():
    handle, head = _box((0, 0, -0.06), (0.015, 0.015, 0.06), "handle"), _box((0, 0, 0.03), (0.05, 0.02, 0.03), "head")
    g = BoxGeometry("t", [handle, head], {"usage": [handle]}, n_samples=20000)
    usage = g.sample_regions[:, 0]
    share_on, n_on = finger_usage_share(g.samples, usage, _grasp_down(-0.09), 0.03)
    assert n_on > 0 and share_on == pytest.approx(1.0)
    share_off, n_off = finger_usage_share(g.samples, usage, _grasp_down(0.01), 0.04)
    assert n_off == 0 and share_off == 0.0
    # straddling both parts: the share is between the two (the fingers span 0.058 m along z)
    share_mid, n_mid = finger_usage_share(g.samples, usage, _grasp_down(-0.03), 0.03)
    assert 0.0 < share_mid < 1.0 and n_mid > 0


# ---------------------------------------------------------------------- reach
def test_reach_gap_is_the_distance_from_the_sphere_to_the_object():
    box = _box((0, 0, 0), (0.02, 0.02, 0.05))
    g = BoxGeometry("t", [box], {"usage": []})
    V, F = g.mesh.vertices, g.mesh.faces
    palm, normal = np.array([0.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    # sphere centre 0.12 m along +Y from the palm, radius 0.10: object at the palm meets it
    assert reach_gap(V, F, make_T(None, (0, 0, 0)), palm, normal, 0.12, 0.10) == 0.0
    # object moved 0.30 m along -Y: the box face at y=-0.28 is 0.40 m from the centre -> gap 0.30
    gap = reach_gap(V, F, make_T(None, (0, -0.30, 0)), palm, normal, 0.12, 0.10)
    assert gap == pytest.approx(0.12 + 0.30 - 0.02 - 0.10, abs=1e-4)
    # a sphere deep inside a large solid box still meets it
    big = _box((0, 0, 0), (0.5, 0.5, 0.5))
    gb = BoxGeometry("big", [big], {"usage": []})
    assert reach_gap(gb.mesh.vertices, gb.mesh.faces, np.eye(4), palm, normal, 0.12, 0.10, solid_boxes=(big,)) == 0.0


# ---------------------------------------------------------------------- safe: continuous clearance
def _plate_scene(y: float, thickness: float = 0.002):
    """A thin vertical plate (world) the gripper sweeps through when the base turns."""
    scene = CollisionScene(np.eye(4), T_FG, np.full(3, -1e3), np.full(3, -1e3 + 1e-3))
    T = make_T(None, (-0.58, y, 0.19))
    scene.set_hand_boxes([(T, np.array([0.25, thickness, 0.4]))])
    return scene


def _sweep():
    q0 = np.array([-0.6, -1.3, 1.6, -1.87, -1.57, 0.0])
    q1 = q0.copy()
    q1[0] = 0.6
    return np.vstack([q0, q1])


def test_a_thin_contact_between_two_path_samples_is_found():
    Q = _sweep()
    scene = _plate_scene(-0.13)
    parts = scene.tool_parts
    d_ends = scene.clearances(Q, parts)
    assert np.all(d_ends > 0.05)  # both samples are well clear of the plate
    tool = (fk(Q) @ T_FG)[:, :3, 3]
    assert (tool[0, 1] + 0.13) * (tool[1, 1] + 0.13) < 0  # ... but the tool crosses the plate's plane between them
    pc = path_clearance(lambda X: scene.clearances(X, parts), Q, joint_motion_radii(T_FG))
    assert pc.lower_bound_m == 0.0 and pc.min_m == 0.0


def test_a_clear_path_is_certified_and_its_minimum_matches_dense_sampling():
    Q = _sweep()
    scene = _plate_scene(-0.13)
    # move the plate out of the way: to the other side of the robot
    scene.set_hand_boxes([(make_T(None, (0.45, 0.0, 0.19)), np.array([0.25, 0.002, 0.4]))])
    parts = scene.robot_parts()
    pc = path_clearance(lambda X: scene.clearances(X, parts), Q, joint_motion_radii(T_FG), tolerance_m=1e-3)
    t = np.linspace(0, 1, 2001)[:, None]
    dense = scene.clearances(Q[0] + t * (Q[1] - Q[0]), parts)
    assert pc.lower_bound_m > 0
    assert pc.lower_bound_m <= dense.min() + 1e-9
    assert pc.min_m == pytest.approx(dense.min(), abs=1e-3)
    assert pc.samples < 2001  # far from the obstacle the path is not sampled finely


def test_joint_motion_bounds_hold_for_random_steps():
    rng = np.random.default_rng(3)
    radii = joint_motion_radii(T_FG)
    from pipeline.gripper import ROBOTIQ_2F85

    pts = np.array([b.center for b in ROBOTIQ_2F85.collision_boxes(0.085)] + [[0, 0, 0]])
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 6)
        dq = rng.normal(0, 0.05, 6)
        P0 = (fk(q) @ T_FG)[:3, :3] @ pts.T
        P0 = P0.T + (fk(q) @ T_FG)[:3, 3]
        P1 = (fk(q + dq) @ T_FG)[:3, :3] @ pts.T
        P1 = P1.T + (fk(q + dq) @ T_FG)[:3, 3]
        assert np.max(np.linalg.norm(P1 - P0, axis=1)) <= radii @ np.abs(dq) + 1e-12


# ---------------------------------------------------------------------- the recorded trials
EXPECTED = {"intent_aware": None, "region_agnostic": "affordance", "execution_deviation": "safe",
            "missed_delivery": "reach"}


@pytest.mark.parametrize("path", sorted(TRIALS.glob("*.json")), ids=lambda p: p.stem)
def test_each_recorded_trial_fails_what_its_name_says(path):
    trial = load_recorded_trial(path)
    m = evaluate_recorded(trial)
    want = EXPECTED[trial.variant]
    assert m.first_failure == want, m.reasons
    assert m.success == (want is None)
    failed = [c for c in CHECKS if m.flags[c] is False]
    assert failed == ([] if want is None else [want])  # every other check passes on its own
    if trial.variant == "region_agnostic":
        assert m.finger_usage_share > 0.5
    if trial.variant == "execution_deviation":
        assert m.min_gripper_hand_clearance_m == 0.0
    if trial.variant == "missed_delivery":
        assert m.reach_gap_m > 0.03


def test_there_are_twelve_recorded_trials():
    assert len(list(TRIALS.glob("*.json"))) == 12


def test_a_bad_recorded_trial_names_its_field(tmp_path):
    data = json.loads((TRIALS / "hammer_intent_aware.json").read_text())
    bad = dict(data, executed_joints=[[0.0, 1.0, 2.0]])
    with pytest.raises(RecordedTrialError, match="executed_joints.*N x 6"):
        parse_recorded_trial(bad, "t.json")
    bad = dict(data, hand_boxes_world=[dict(data["hand_boxes_world"][0], half_extents=[0.1, -0.1, 0.1])])
    with pytest.raises(RecordedTrialError, match=r"hand_boxes_world\[0\].*half_extents"):
        parse_recorded_trial(bad, "t.json")
    with pytest.raises(RecordedTrialError, match="reach_radius_m"):
        parse_recorded_trial(dict(data, reach_radius_m="far"), "t.json")
