"""pipeline/methods.py: the registry, the reachability switch, and offline re-runs of every method."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from pipeline.delivery import delivery_target
from pipeline.grasp import SelectionOptions, object_candidates, select_grasp
from pipeline.hand.predictor import DEFAULT_PREDICTOR
from pipeline.hand.prior import hand_region_for
from pipeline.methods import METHOD_NAMES, get_method, list_methods, rerun_method_choice
from pipeline.records import Constraints
from pipeline.robot.reach import ReachChecker
from tests._trial_inputs import trial_inputs

CASES = [(o, s) for o in ("hammer", "marker", "controller", "screwdriver", "toothbrush", "spatula")
         for s in ("right", "left")]


def test_the_registry_lists_the_papers_method_and_the_three_baselines():
    assert METHOD_NAMES == ("FS+reach", "FS", "A1", "A2", "A3", "fc-handover", "handover-va", "contact-handover")
    assert [m.name for m in list_methods()] == list(METHOD_NAMES)
    assert [m.name for m in list_methods() if m.reachability] == ["FS+reach"]
    assert {m.name for m in list_methods() if m.kind == "baseline"} == {"fc-handover", "handover-va",
                                                                         "contact-handover"}
    assert all(m.source for m in list_methods())
    with pytest.raises(ValueError, match="unknown method 'FC'.*fc-handover"):
        get_method("FC")


def test_an_unknown_usage_region_is_refused_by_name():
    with pytest.raises(ValueError, match="human_region: unknown part 'lid' of mug"):
        trial_inputs().choose("fc-handover", "mug", "right", human_region="lid")


def _checker(ti, object_id, side, hand):
    from pipeline.robot.simulated_trial import make_scene

    kw = ti.object_inputs(object_id)
    return ReachChecker(ti.lab, make_scene(ti.lab), kw["vertices"], kw["faces"], kw["T_world_object_pick"],
                        ti.poses[side], hand)


@pytest.mark.slow
@pytest.mark.parametrize("object_id,side", CASES)
def test_reachability_on_no_chosen_grasp_without_key_pose_ik(object_id, side):
    ti = trial_inputs()
    mc = ti.choose("FS+reach", object_id, side)
    g = mc.grasp
    assert g.constraints == Constraints.for_condition("FS")
    check = _checker(ti, object_id, side, g.hand)
    if g.T_object_grasp is not None:
        ok, why = check(g.T_object_grasp)
        assert ok, why
    else:
        assert g.exhausted
    # every candidate it dropped fails the same IK check asked afresh
    cands = object_candidates(ti.catalogue[object_id])
    for gid, _ in g.unreachable[:10]:
        assert not check(cands.grasps.T[cands.grasps.ids.index(gid)])[0]


@pytest.mark.parametrize("condition", ["FS", "A1", "A2", "A3"])
@pytest.mark.parametrize("object_id,side", CASES)
def test_reachability_off_is_the_papers_selection(condition, object_id, side):
    ti = trial_inputs()
    spec = ti.catalogue[object_id]
    mc = ti.choose(condition, object_id, side, seed=3)
    g = mc.grasp
    constraints = replace(Constraints.for_condition(condition), reachability=False)
    assert g.constraints == constraints and g.unreachable == () and g.reach_checks == 0
    cands = object_candidates(spec)
    # the hand is predicted as the study's conditions predict it: on the intent's region, or
    # (A1, A3: no usage information) on a seeded part
    part = spec.human_part if condition in ("FS", "A2") else hand_region_for("object", spec.parts, spec.human_part, 3)
    assert g.hand == DEFAULT_PREDICTOR.predict(cands.geometry, (part,), side).pose
    assert mc.hand_region == part
    sel = select_grasp(cands.grasps, cands.metrics, g.hand, spec.human_part, constraints,
                       options=SelectionOptions(policy="quality", seed=3, max_opening_m=ti.lab.gripper.max_opening_m))
    assert g.selected_id == sel.selected_id
    assert mc.delivery is ti.poses[side]


@pytest.mark.slow
def test_the_switch_matters_a_published_choice_the_robot_cannot_reach_is_replaced():
    from pipeline.robot.reach import from_below

    ti = trial_inputs()
    replaced = 0
    for object_id, side in CASES:
        off = ti.choose("FS", object_id, side).grasp
        ok, _ = _checker(ti, object_id, side, off.hand)(off.T_object_grasp)
        below = bool(from_below(off.T_world_object_pick, off.T_object_grasp[None])[0])
        on = ti.choose("FS+reach", object_id, side).grasp
        if ok and not below:
            assert on.selected_id == off.selected_id  # the first pick along the same order
        else:
            replaced += 1
            assert on.selected_id != off.selected_id
            assert below or off.selected_id in [gid for gid, _ in on.unreachable]
    assert replaced >= 1


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_every_methods_choice_reruns_offline_and_gives_its_delivery_target(method):
    ti = trial_inputs()
    for object_id, side in [("mug", "right"), ("knife", "left")]:
        mc = ti.choose(method, object_id, side)
        assert mc.method == method and mc.grasp.condition == method
        assert rerun_method_choice(mc, ti.catalogue[object_id]) == mc.grasp.selected_id
        target = mc.target(ti.lab.T_world_base())
        if mc.grasp.T_object_grasp is None:
            assert target is None
            continue
        expected = delivery_target(mc.delivery, mc.grasp.hand, mc.grasp.T_object_grasp, ti.lab.T_world_base())
        assert np.allclose(target.T_base_grasp, expected.T_base_grasp)
        if method != "handover-va":
            assert mc.delivery is ti.poses[side]


@pytest.mark.slow
@pytest.mark.parametrize("method", ["handover-va", "contact-handover"])
def test_the_trial_chain_runs_a_method_by_name(method):
    from pipeline.backends import make_executor, make_intent_stage, make_receiver
    from pipeline.errors import InputError
    from pipeline.handover import Handover, TrialResult, TrialSpec
    from pipeline.jsonable import from_jsonable, to_jsonable

    ti = trial_inputs()
    chain = Handover(ti.lab, make_intent_stage("typed", "embedded"), make_receiver("simulated", ti.lab, seed=2),
                     make_executor("sim", ti.lab), ti.catalogue)
    spec = TrialSpec(("mug", "knife", "pan"), ("left", "centre", "right"), method,
                     Constraints.for_condition("FS"), seed=1, method=method)
    res = chain.run(spec, "I want to cut some bread")
    assert res.object_id == "knife" and res.grasp.condition == method and res.grasp.policy == method
    assert res.grasp.constraints.reachability is False
    if res.target is not None:  # the recorded delivery pose is the one delivered to
        again = delivery_target(res.delivery, res.grasp.hand, res.grasp.T_object_grasp, ti.lab.T_world_base())
        assert np.allclose(again.T_world_grasp, res.target.T_world_grasp)
    # the trial's record loads back and its grasp choice re-runs offline from it alone
    back = from_jsonable(TrialResult, json.loads(json.dumps(to_jsonable(res))))
    assert back.spec.method == method
    assert rerun_method_choice(back.grasp, ti.catalogue["knife"]) == res.grasp.selected_id
    with pytest.raises(InputError, match="method: unknown method 'va'"):
        TrialSpec(("mug",), ("left",), "x", Constraints.for_condition("FS"), method="va")


def test_the_papers_methods_are_the_study_protocols_conditions_with_reachability_as_named():
    from study.protocol import load_study_protocol

    protocol = load_study_protocol().protocol
    for c in protocol.conditions:
        m = get_method(c.name)
        assert m.condition == c.name and m.hand_prior == c.receiving_hand_prior
        assert replace(Constraints.for_condition(m.condition), reachability=c.reachability) == c.constraints
        assert c.policy == "quality"  # what choose_for_method's default policy is
    assert get_method("FS+reach").condition == "FS" and get_method("FS+reach").reachability
