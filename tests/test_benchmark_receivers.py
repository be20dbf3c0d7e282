"""The benchmark's static receivers: the companion's reference-IK filter and the object presented
in front of an open hand, while the study's seated receivers are delivered to as before."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

import pipeline.grasp  # noqa: F401  (the hand predictor's package order)
from pipeline.delivery.frames import inv_T, make_T, rot_z
from pipeline.delivery.pose import DeliveryOptions, compute_delivery_pose
from pipeline.delivery.target import delivery_target
from pipeline.evaluation.receivers import (
    PRESENTATION_OFFSET_M, StaticReceiver, default_receivers_path, delivery_pose, draw_receivers, load_sampling,
)
from pipeline.evaluation.reference_ik import ReferenceIK, reference_tool_pose
from pipeline.lab import load_lab


@pytest.fixture(scope="module")
def lab():
    return load_lab()


@pytest.fixture(scope="module")
def reference(lab):
    return ReferenceIK(lab)


def _receiver(position, normal, finger, side="left") -> StaticReceiver:
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    f = np.asarray(finger, float) / np.linalg.norm(finger)
    return StaticReceiver(0, side, tuple(position), tuple(n), tuple(f), (0.0, 0.0, 0.0))


def _reaches_reference(lab, q, T_world_hand) -> bool:
    """FK of the Universal Robots closed form (ur-analytic-ik), not this project's DH chain."""
    from ur_analytic_ik import ur5e

    T_tool = lab.T_world_base() @ np.asarray(ur5e.forward_kinematics(*q)) @ lab.gripper.T_flange_grasp()
    ref = reference_tool_pose(T_world_hand)
    return any(np.allclose(T_tool, ref @ twin, atol=1e-5) for twin in (np.eye(4), make_T(rot_z(np.pi))))


# ---------------------------------------------------------------------- the reference pose and its IK
def test_the_reference_pose_is_the_tool_point_on_the_sphere_centre_pointing_into_the_palm():
    r = _receiver((-0.62, -0.35, 0.93), (0.3, 0.9, 0.2), (-0.9, 0.3, 0.0))
    T_wh = r.T_world_hand()
    T = reference_tool_pose(T_wh)
    n = T_wh[:3, 2]
    assert np.allclose(T[:3, 3], np.asarray(r.palm_position) + 0.12 * n, atol=1e-12)
    assert np.allclose(T[:3, 2], -n, atol=1e-12)  # approach axis into the palm
    assert np.allclose(T[:3, 1], T_wh[:3, 1], atol=1e-12)  # closing axis across the palm
    assert np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12) and np.linalg.det(T[:3, :3]) > 0


def test_a_hand_far_beyond_the_arm_has_no_reference_ik(reference):
    far = _receiver((-1.60, -0.40, 0.93), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0))
    assert not reference.exists(far.T_world_hand())


def test_a_reference_pose_the_arm_reaches_only_through_the_table_is_rejected(lab, reference):
    from pipeline.robot.kinematics import JointLimits, ik_wrapped

    # palm facing the robot, fingers up, 0.025 m over the table: the wrist and gripper body would be in it
    low = _receiver((-0.45, -0.20, 0.76), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))
    T = reference_tool_pose(low.T_world_hand())
    limits = JointLimits(np.array(lab.robot.joint_lower_rad), np.array(lab.robot.joint_upper_rad))
    assert len(ik_wrapped(inv_T(lab.T_world_base()) @ T @ inv_T(lab.gripper.T_flange_grasp()), limits, 1e-5))
    assert not reference.exists(low.T_world_hand())
    # the same hand 0.04 m higher clears the table
    assert reference.exists(_receiver((-0.45, -0.20, 0.80), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)).T_world_hand())


def test_a_hand_next_to_the_robot_facing_it_has_a_reference_ik_that_reaches_the_pose(lab, reference):
    near = _receiver((-0.45, -0.30, 0.98), (0.7, 0.6, 0.2), (-0.6, 0.7, 0.0))
    Q = reference.solutions(near.T_world_hand())
    assert len(Q) > 0
    for q in Q:
        assert np.all(q >= np.array(lab.robot.joint_lower_rad) - 1e-9)
        assert np.all(q <= np.array(lab.robot.joint_upper_rad) + 1e-9)
        assert _reaches_reference(lab, q, near.T_world_hand())


# ---------------------------------------------------------------------- rejection sampling
def test_the_shipped_file_requires_the_reference_ik_and_a_bad_flag_is_named(tmp_path):
    assert load_sampling().require_reference_ik is True
    data = json.loads(default_receivers_path().read_text())
    data["sampling"]["require_reference_ik"] = "yes"
    p = tmp_path / "receivers.json"
    p.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"receivers\.json: sampling\.require_reference_ik must be true or false"):
        load_sampling(p)


def test_kept_receivers_have_a_reference_ik_and_the_same_seed_keeps_the_same_ones(lab, reference):
    a = draw_receivers(6, 3, lab=lab)
    assert a == draw_receivers(6, 3, lab=lab) and a.receivers != draw_receivers(6, 4, lab=lab).receivers
    assert a.require_reference_ik and a.rejected == a.draws - 6 and a.rejected > 0
    assert [r.side for r in a.receivers] == ["left", "right"] * 3
    assert [r.index for r in a.receivers] == list(range(6))
    draws = [r.draw for r in a.receivers]
    assert draws == sorted(draws) and draws[-1] == a.draws - 1
    s = load_sampling()
    for r in a.receivers:
        Q = reference.solutions(r.T_world_hand())
        assert len(Q) and all(_reaches_reference(lab, q, r.T_world_hand()) for q in Q)
        assert np.all(np.asarray(r.palm_position) >= s.position_min) and np.all(np.asarray(r.palm_position) <= s.position_max)


def test_every_rejected_draw_has_no_reference_ik(lab, reference):
    """Re-draw the stream as the sampler does (blocks of n: positions, then angles) and check each draw."""
    from pipeline.evaluation.receivers import receiver_from_draw as make

    n, seed = 4, 5
    a = draw_receivers(n, seed, lab=lab)
    s = load_sampling()
    rng = np.random.default_rng(seed)
    kept = {r.draw: r for r in a.receivers}
    k = 0
    for block in range((a.draws + n - 1) // n):
        pos = rng.uniform(s.position_min, s.position_max, size=(n, 3))
        rpy = rng.uniform(s.rpy_min_deg, s.rpy_max_deg, size=(n, 3))
        for j in range(n):
            d = block * n + j
            if d >= a.draws:
                break
            side = "left" if k % 2 == 0 else "right"
            r = make(k, d, side, pos[j], rpy[j], s)
            if d in kept:
                assert kept[d] == r
                k += 1
            else:
                assert not reference.exists(r.T_world_hand()), d
    assert k == n


def test_without_the_flag_every_draw_is_kept_as_before():
    s = replace(load_sampling(), require_reference_ik=False)
    a = draw_receivers(5, 2, s)
    assert a.draws == 5 and a.rejected == 0
    rng = np.random.default_rng(2)
    pos = rng.uniform(s.position_min, s.position_max, size=(5, 3))
    rpy = rng.uniform(s.rpy_min_deg, s.rpy_max_deg, size=(5, 3))
    assert np.allclose([r.palm_position for r in a.receivers], pos) and np.allclose([r.rpy_deg for r in a.receivers], rpy)


def test_a_filter_nothing_passes_stops_with_the_field_named():
    with pytest.raises(ValueError, match=r"require_reference_ik: only 0 of 1 receivers .* after 1000 draws"):
        draw_receivers(1, 1, accept=lambda r: False)


def test_a_custom_filter_decides_and_sides_still_alternate():
    a = draw_receivers(4, 1, accept=lambda r: r.palm_position[0] < -0.66)
    assert all(r.palm_position[0] < -0.66 for r in a.receivers)
    assert [r.side for r in a.receivers] == ["left", "right", "left", "right"]


# ---------------------------------------------------------------------- presentation in front of the palm
def _hand(object_id: str, side: str):
    from pipeline.grasp.candidates import object_candidates
    from pipeline.hand.predictor import DEFAULT_PREDICTOR
    from pipeline.objects import load_catalogue

    spec = load_catalogue()[object_id]
    g = object_candidates(spec).geometry
    return spec, g, DEFAULT_PREDICTOR.predict(g, (spec.human_part,), side).pose


def test_the_study_delivery_is_unchanged_by_the_presentation_options(lab):
    from pipeline.perception.keypoints import ReceiverKeypoints

    kp = ReceiverKeypoints(left_shoulder=(-0.64, -0.80, 1.25), right_shoulder=(-0.26, -0.80, 1.25),
                           elbow=(-0.30, -0.62, 1.00), wrist=(-0.32, -0.40, 0.98), side="right",
                           desk_height_m=0.735, source="test")
    assert DeliveryOptions().presentation_offset_m == 0.0 and DeliveryOptions().palm_side is False
    pose = compute_delivery_pose(kp, DeliveryOptions(roll="palm_up"), robot_position=lab.T_world_base()[:3, 3])
    for side in ("left", "right"):
        _, _, hand = _hand("mug", side)
        T_og = make_T(rot_z(0.3), (0.01, 0.02, 0.03))
        t = delivery_target(replace(pose, side=side), hand, T_og, lab.T_world_base())
        # the paper's chain, written out: T_wo = T_wh inv(T_oh), the object in the hand as predicted
        T_wo = pose.T_world_hand() @ inv_T(hand.matrix())
        assert np.allclose(t.T_world_object, T_wo, atol=1e-12)
        assert np.allclose(t.T_world_grasp, T_wo @ T_og, atol=1e-12)


def test_the_benchmark_presents_the_object_out_along_the_palm_normal(lab):
    r = draw_receivers(2, 1, lab=lab).receivers[1]  # a right hand
    robot = lab.T_world_base()[:3, 3]
    at_palm, offset = delivery_pose(r, robot, 0.0), delivery_pose(r, robot)
    assert offset.options.presentation_offset_m == PRESENTATION_OFFSET_M > 0
    _, _, hand = _hand("scissors", "right")
    T_og = make_T(None, (0.0, 0.0, 0.05))
    t0 = delivery_target(at_palm, hand, T_og, lab.T_world_base())
    t1 = delivery_target(offset, hand, T_og, lab.T_world_base())
    n = r.T_world_hand()[:3, 2]
    assert np.allclose(t1.T_world_hand, t0.T_world_hand, atol=1e-12)  # the hand stays where it is
    assert np.allclose(t1.T_world_object[:3, :3], t0.T_world_object[:3, :3], atol=1e-12)
    assert np.allclose(t1.T_world_object[:3, 3] - t0.T_world_object[:3, 3], PRESENTATION_OFFSET_M * n, atol=1e-12)
    assert np.allclose(t1.T_world_grasp[:3, 3] - t0.T_world_grasp[:3, 3], PRESENTATION_OFFSET_M * n, atol=1e-12)
    with pytest.raises(ValueError, match="presentation_offset_m must be a finite distance >= 0"):
        DeliveryOptions(presentation_offset_m=-0.01)


def test_a_left_hand_gets_the_object_on_its_palm_side(lab):
    r = draw_receivers(1, 1, lab=lab).receivers[0]  # a left hand
    pose = delivery_pose(r, lab.T_world_base()[:3, 3])
    spec, g, hand = _hand("knife", "left")
    V = np.asarray(g.mesh.vertices)
    # as predicted, the knife's blade lies behind the left palm (the mirror image keeps the thumb side)
    P = V @ inv_T(hand.matrix())[:3, :3].T + inv_T(hand.matrix())[:3, 3]
    assert P[:, 2].mean() < 0
    t = delivery_target(pose, hand, np.eye(4), lab.T_world_base())
    W = V @ t.T_world_object[:3, :3].T + t.T_world_object[:3, 3]
    above = (W - t.T_world_hand[:3, 3]) @ t.T_world_hand[:3, 2]  # along the palm normal
    assert above.mean() > PRESENTATION_OFFSET_M
    # the right hand's prediction already faces the object: placed as predicted, only offset
    _, _, right = _hand("knife", "right")
    pr = delivery_pose(draw_receivers(2, 1, lab=lab).receivers[1], lab.T_world_base()[:3, 3])
    t = delivery_target(pr, right, np.eye(4), lab.T_world_base())
    expect = make_T(None, PRESENTATION_OFFSET_M * t.T_world_hand[:3, 2]) @ t.T_world_hand @ inv_T(right.matrix())
    assert np.allclose(t.T_world_object, expect, atol=1e-12)


def test_every_object_meets_the_reach_sphere_with_margin_at_the_benchmark_offset(lab):
    """Closest points by trimesh (not the reach check's fcl): the sphere's centre within 0.08 m of the surface."""
    import trimesh

    from pipeline.objects import load_catalogue

    worst = {}
    for r in draw_receivers(2, 1, lab=lab).receivers:
        pose = delivery_pose(r, lab.T_world_base()[:3, 3])
        for spec in load_catalogue():
            _, g, hand = _hand(spec.id, r.side)
            t = delivery_target(pose, hand, np.eye(4), lab.T_world_base())
            mesh = trimesh.Trimesh(g.mesh.vertices, g.mesh.faces, process=False)
            centre = t.T_world_hand[:3, 3] + 0.12 * t.T_world_hand[:3, 2]
            c_obj = inv_T(t.T_world_object)[:3, :3] @ centre + inv_T(t.T_world_object)[:3, 3]
            _, dist, _ = trimesh.proximity.closest_point(mesh, c_obj[None])
            worst[(spec.id, r.side)] = 0.10 - float(dist[0])
    assert min(worst.values()) >= 0.02, sorted(worst.items(), key=lambda kv: kv[1])[:3]
