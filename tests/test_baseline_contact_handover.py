"""contact-handover (pipeline/grasp/baselines/contact_handover.py): no gripper within the contact
clearance of the predicted hand contacts, and the least hand-collision cost among the rest, checked
against a per-candidate computation from the gripper's own collision boxes and against trimesh."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from pipeline.grasp.baselines.contact_handover import (
    CONTACT_CLEARANCE_M,
    CONTACT_SIGMA_M,
    MAX_CONTACT_POINTS,
    contact_distances,
)
from pipeline.grasp.candidates import object_candidates
from tests._trial_inputs import trial_inputs


def _contacts(g, part):
    pts = g.samples[g.sample_regions[:, g.region_names.index(part)]]
    return pts[:: int(np.ceil(len(pts) / MAX_CONTACT_POINTS))]


def _distances_one_by_one(T, opening, gripper, pts):
    """Distance from each point to the gripper at pose T: boxes moved into the object frame, points clamped."""
    best = np.full(len(pts), np.inf)
    for b in gripper.collision_boxes(opening):
        centre = T[:3, :3] @ np.asarray(b.center) + T[:3, 3]
        local = (pts - centre) @ T[:3, :3]  # box axes are the grasp frame's
        half = np.asarray(b.extents) / 2
        best = np.minimum(best, np.linalg.norm(local - np.clip(local, -half, half), axis=1))
    return best


def _trimesh_distances(T, opening, gripper, pts):
    best = np.full(len(pts), np.inf)
    for b in gripper.collision_boxes(opening):
        box = trimesh.creation.box(extents=b.extents)
        box.apply_translation(b.center)
        box.apply_transform(T)
        _, d, _ = trimesh.proximity.closest_point(box, pts)
        best = np.minimum(best, np.where(box.contains(pts), 0.0, d))
    return best


@pytest.mark.parametrize("object_id", ["hammer", "mug", "knife", "controller", "toothbrush"])
def test_the_choice_has_the_least_hand_collision_cost_among_candidates_clear_of_the_contacts(object_id):
    ti = trial_inputs()
    spec = ti.catalogue[object_id]
    mc = ti.choose("contact-handover", object_id, "left")
    cands = object_candidates(spec)
    m, gr = cands.metrics, cands.gripper
    pts = _contacts(cands.geometry, spec.human_part)
    opening = np.clip(np.nan_to_num(m.width_pad, posinf=gr.max_opening_m), 0, gr.max_opening_m)
    d = np.array([_distances_one_by_one(T, w, gr, pts) for T, w in zip(cands.grasps.T, opening)])
    H = np.exp(-d ** 2 / (2 * CONTACT_SIGMA_M ** 2)).mean(axis=1)
    clear = d.min(axis=1) >= CONTACT_CLEARANCE_M
    feasible = m.ray_hit & (m.width_pad <= gr.max_opening_m) & (m.width_pad > 0)
    idx = np.flatnonzero(feasible & clear)
    assert len(idx) and mc.grasp.n_valid == len(idx)
    best = idx[np.argmin(H[idx])]
    assert mc.grasp.selected_id == cands.grasps.ids[best]
    assert mc.score == pytest.approx(H[best], rel=1e-9)
    # the vectorised distances agree with the one-by-one ones everywhere
    assert np.allclose(contact_distances(cands, spec.human_part, m.width_pad), d, atol=1e-12)
    # and with trimesh's closest points for the chosen grasp and a few others
    rng = np.random.default_rng(0)
    for i in [best, *rng.choice(len(d), 5, replace=False)]:
        assert np.allclose(_trimesh_distances(cands.grasps.T[i], opening[i], gr, pts), d[i], atol=1e-6)


def test_the_contact_filter_removes_grasps_the_paper_would_take_without_its_criteria():
    ti = trial_inputs()
    hits = 0
    for object_id in ["hammer", "knife", "screwdriver", "toothbrush"]:
        spec = ti.catalogue[object_id]
        cands = object_candidates(spec)
        a3 = ti.choose("A3", object_id, "right").grasp
        i = cands.grasps.ids.index(a3.selected_id)
        dist = _distances_one_by_one(cands.grasps.T[i], min(cands.metrics.width_pad[i], 0.085), cands.gripper,
                                     _contacts(cands.geometry, spec.human_part))
        ch = ti.choose("contact-handover", object_id, "right").grasp
        if dist.min() < CONTACT_CLEARANCE_M:
            hits += 1
            assert ch.selected_id != a3.selected_id
        assert "near_hand_contact" in ch.rejection_counts
    assert hits >= 1
