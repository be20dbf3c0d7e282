"""handover-va (pipeline/grasp/baselines/handover_va.py, pipeline/delivery/present.py): the grasp lies
inside the static functional part, nearest its centre, and the delivered handle points at the receiver."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh

from pipeline.delivery import DeliveryOptions, delivery_target
from pipeline.delivery.present import PALM_CLEARANCE_M, chain_object_pose
from pipeline.grasp.candidates import object_candidates
from pipeline.hand.predictor import DEFAULT_PREDICTOR
from pipeline.hand.volume import hand_volume
from pipeline.methods import choose_for_method
from pipeline.records import HandPose
from tests._trial_inputs import trial_inputs

OBJECTS = trial_inputs().catalogue.ids


def _centroid(g, part):
    return g.samples[g.sample_regions[:, g.region_names.index(part)]].mean(axis=0)


@pytest.mark.parametrize("object_id", OBJECTS)
def test_the_grasp_lies_in_the_static_functional_part_nearest_its_centre(object_id):
    ti = trial_inputs()
    spec = ti.catalogue[object_id]
    mc = ti.choose("handover-va", object_id, "right")
    cands = object_candidates(spec)
    m = cands.metrics
    sel = mc.grasp.selected
    assert sel is not None
    assert sel.part_hit == spec.robot_part
    assert set(sel.fingers_parts) <= {spec.robot_part}
    # independent: feasible, approach point on the functional part, fingers nowhere else
    others = [i for i, r in enumerate(m.region_names) if r != spec.robot_part]
    ok = (m.ray_hit & (m.width_pad <= ti.lab.gripper.max_opening_m) & (m.width_pad > 0)
          & (m.part_hit == m.labels.index(spec.robot_part)) & ~m.finger_regions[:, others].any(axis=1))
    d = np.linalg.norm(cands.grasps.T[:, :3, 3] - _centroid(cands.geometry, spec.robot_part), axis=1)
    idx = np.flatnonzero(ok)
    assert mc.grasp.selected_id == cands.grasps.ids[idx[np.argmin(d[idx])]]
    assert mc.grasp.n_valid == len(idx)


def _palm_towards_robot(pose):
    """A static receiver's pose: the palm faces the robot, fingers up, no roll policy."""
    n = np.asarray(pose.facing_direction, float)
    x = np.array([0.0, 0.0, 1.0])
    R = np.column_stack([x, np.cross(n, x), n])
    mat = tuple(tuple(float(v) for v in row) for row in R)
    return replace(pose, hand_rotation=mat, palm_normal=tuple(float(v) for v in n),
                   options=DeliveryOptions(roll="minimal"))


@pytest.mark.parametrize("receiver", ["seated", "static"])
@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("object_id", ["hammer", "knife", "mug", "screwdriver", "pan", "scissors"])
def test_the_delivered_handle_points_at_the_receiver_handle_first_clear_of_the_hand(object_id, side, receiver):
    ti = trial_inputs()
    spec = ti.catalogue[object_id]
    pose = ti.poses[side] if receiver == "seated" else _palm_towards_robot(ti.poses[side])
    kw = ti.object_inputs(object_id)
    mc = choose_for_method("handover-va", ti.lab, spec, human_region=spec.human_part, side=side,
                           delivery_pose=pose, **kw)
    target = mc.target(ti.lab.T_world_base())
    g = object_candidates(spec).geometry
    handle, functional = _centroid(g, spec.human_part), _centroid(g, spec.robot_part)
    T_wo = target.T_world_object
    u = T_wo[:3, :3] @ (handle - functional)
    towards_receiver = -np.asarray(pose.facing_direction) * np.array([1.0, 1.0, 0.0])
    r = towards_receiver / np.linalg.norm(towards_receiver)
    assert u @ r / np.linalg.norm(u) == pytest.approx(1.0, abs=1e-9)
    # the receiver's hand stays where the delivery pose puts it
    T_wh = pose.T_world_hand()
    assert np.allclose(target.T_world_hand, T_wh, atol=1e-9)
    assert mc.delivery.options.roll == ("palm_up" if receiver == "seated" else "minimal")
    # handle first, opposite the palm: the receiver-side end of the object lies on the line from
    # the palm centre along the palm normal, at least as far out as the predicted hand holds the handle
    P, n = T_wh[:3, 3], T_wh[:3, 2]
    V = np.asarray(g.mesh.vertices) @ T_wo[:3, :3].T + T_wo[:3, 3]
    c = T_wo[:3, :3] @ handle + T_wo[:3, 3]
    q = c + np.max((V - c) @ r) * r
    assert np.linalg.norm(np.cross(q - P, n)) < 1e-9
    on_handle = DEFAULT_PREDICTOR.predict(g, (spec.human_part,), side).pose
    assert (q - P) @ n >= np.linalg.norm(np.asarray(on_handle.center) - handle) - 1e-9
    # every point of the object is out past the hand's boxes, and fcl agrees it misses the hand
    assert ((V - P) @ n).min() >= PALM_CLEARANCE_M - 1e-9
    obj = trimesh.Trimesh(V, g.mesh.faces)
    hand = HandPose(tuple(P), tuple(T_wh[:3, 0]), tuple(n), side, frame="world")
    cm = trimesh.collision.CollisionManager()
    cm.add_object("object", obj)
    assert cm.min_distance_single(hand_volume(hand).mesh()) > 0.005
    if receiver == "seated":  # the chain's own placement does not present the handle: the turn is the method's
        u0 = chain_object_pose(pose, on_handle)[:3, :3] @ (handle - functional)
        assert u0 @ r / np.linalg.norm(u0) < 0.99
    # and the same object pose comes back from the recorded hand through delivery_target
    again = delivery_target(mc.delivery, mc.grasp.hand, mc.grasp.T_object_grasp, ti.lab.T_world_base())
    assert np.allclose(again.T_world_grasp, target.T_world_grasp)


def test_static_labels_ignore_the_request():
    ti = trial_inputs()
    spec = ti.catalogue["knife"]
    ids = {ti.choose("handover-va", "knife", "right", human_region=p).grasp.selected_id for p in spec.parts}
    assert len(ids) == 1
    mc = ti.choose("handover-va", "knife", "right", human_region="blade")
    # the trial's region is recorded (the affordance check reads it) although the method ignored it
    assert mc.grasp.human_region == "blade" and mc.grasp.usage_region_covered is True
    assert mc.hand_region == spec.human_part
