"""handover-va (pipeline/grasp/baselines/handover_va.py, pipeline/delivery/present.py): the grasp lies
inside the static functional part, nearest its centre, and the delivered handle points at the receiver."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.delivery import delivery_target
from pipeline.delivery.present import chain_object_pose
from pipeline.grasp.candidates import object_candidates
from pipeline.hand.predictor import DEFAULT_PREDICTOR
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


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("object_id", ["hammer", "knife", "mug", "screwdriver", "pan", "scissors"])
def test_the_delivered_handle_points_at_the_receiver_from_where_the_chain_puts_it(object_id, side):
    ti = trial_inputs()
    spec = ti.catalogue[object_id]
    pose = ti.poses[side]
    mc = ti.choose("handover-va", object_id, side)
    target = mc.target(ti.lab.T_world_base())
    g = object_candidates(spec).geometry
    handle, functional = _centroid(g, spec.human_part), _centroid(g, spec.robot_part)
    R = target.T_world_object[:3, :3]
    u = R @ (handle - functional)
    towards_receiver = -np.asarray(pose.facing_direction) * np.array([1.0, 1.0, 0.0])
    cos = u @ towards_receiver / (np.linalg.norm(u) * np.linalg.norm(towards_receiver))
    assert cos == pytest.approx(1.0, abs=1e-9)
    # the handle's centre lies opposite the palm centre, as far out along the palm normal as the
    # hand predicted on the handle holds it
    on_handle = DEFAULT_PREDICTOR.predict(g, (spec.human_part,), side).pose
    T_wh = pose.T_world_hand()
    standoff = np.linalg.norm(np.asarray(on_handle.center) - handle)
    assert np.allclose(target.T_world_object[:3, :3] @ handle + target.T_world_object[:3, 3],
                       T_wh[:3, 3] + standoff * T_wh[:3, 2], atol=1e-9)
    T_chain = chain_object_pose(pose, on_handle)
    # the receiver's hand stays where the delivery pose puts it (palm up, no object-dependent roll)
    assert mc.delivery.options.roll == "palm_up"
    assert np.allclose(target.T_world_hand, pose.T_world_hand(), atol=1e-9)
    # the chain's own placement does not present the handle: the turn is the method's doing
    u0 = T_chain[:3, :3] @ (handle - functional)
    assert u0 @ towards_receiver / (np.linalg.norm(u0) * np.linalg.norm(towards_receiver)) < 0.99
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
