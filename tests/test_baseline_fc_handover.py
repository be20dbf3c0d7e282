"""fc-handover (pipeline/grasp/baselines/fc_handover.py): far side from the hand, approach 180 deg
from the hand's direction, no usage regions; checked against its definition computed here."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.grasp.candidates import object_candidates
from pipeline.hand.predictor import DEFAULT_PREDICTOR
from tests._trial_inputs import trial_inputs

OBJECTS = trial_inputs().catalogue.ids


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("object_id", OBJECTS)
def test_never_grasps_on_the_receiving_hands_side_and_turns_its_approach_against_the_hand(object_id, side):
    ti = trial_inputs()
    mc = ti.choose("fc-handover", object_id, side)
    cands = object_candidates(ti.catalogue[object_id])
    g = cands.geometry
    # the hand is predicted from the shape alone: the whole object is its region
    expected_hand = DEFAULT_PREDICTOR.predict(g, tuple(g.region_names), side).pose
    assert mc.grasp.hand == expected_hand
    c = g.samples.mean(axis=0)
    v = np.asarray(expected_hand.direction) / np.linalg.norm(expected_hand.direction)
    T = cands.grasps.T
    far = (T[:, :3, 3] - c) @ v > 0
    m = cands.metrics
    feasible = m.ray_hit & (m.width_pad <= ti.lab.gripper.max_opening_m) & (m.width_pad > 0)
    # the side test has teeth: a good share of the feasible candidates are on the hand's side
    assert (feasible & ~far).sum() >= 0.2 * feasible.sum()
    assert mc.grasp.T_object_grasp is not None
    p = mc.grasp.T_object_grasp[:3, 3]
    assert (p - c) @ v > 0, "the tool point lies on the receiving hand's side"
    cos = (T[:, :3, 2] @ v) / np.linalg.norm(T[:, :3, 2], axis=1)
    idx = np.flatnonzero(feasible & far)
    best = idx[np.argmin(cos[idx])]
    assert mc.grasp.selected_id == cands.grasps.ids[best]
    assert mc.score == pytest.approx(cos[best])
    assert mc.grasp.selected.rejection_reasons == ()


@pytest.mark.parametrize("object_id", ["hammer", "mug", "knife"])
def test_takes_no_notice_of_the_usage_region(object_id):
    ti = trial_inputs()
    spec = ti.catalogue[object_id]
    chosen = {ti.choose("fc-handover", object_id, "right", human_region=part).grasp.selected_id for part in spec.parts}
    assert len(chosen) == 1
    # ... while the paper's method does: its choice moves with the region
    fs = {ti.choose("FS", object_id, "right", human_region=part).grasp.selected_id for part in spec.parts}
    assert len(fs) == len(spec.parts)


def test_candidates_on_the_hands_side_are_rejected_by_name():
    mc = trial_inputs().choose("fc-handover", "hammer", "right")
    assert mc.grasp.rejection_counts.get("on_hand_side", 0) > 0
    assert mc.grasp.policy == "fc-handover" and mc.grasp.condition == "fc-handover"
    assert mc.grasp.constraints.reachability is False and mc.grasp.reach_checks == 0
