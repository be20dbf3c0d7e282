"""The receiving hand's prior: where a condition without usage-region awareness predicts the hand."""
from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from pipeline.backends import make_executor, make_intent_stage, make_receiver
from pipeline.grasp import plan_grasp
from pipeline.grasp.candidates import object_candidates
from pipeline.hand.predictor import DEFAULT_PREDICTOR
from pipeline.hand.prior import default_hand_prior, hand_region_for
from pipeline.handover import Handover, TrialSpec
from pipeline.lab import load_lab
from pipeline.objects import load_catalogue
from pipeline.records import Constraints
from pipeline.robot.grasp_choice import rerun_grasp_choice
from study.protocol import ConditionSpec
from study.simulated.experience import region_covered


def test_intent_prior_is_the_intents_region_and_object_prior_a_seeded_fair_draw():
    parts = ("handle", "blade")
    assert hand_region_for("intent", parts, "handle", seed=3) == "handle"
    draws = [hand_region_for("object", parts, "handle", seed=s) for s in range(800)]
    assert draws == [hand_region_for("object", parts, "handle", seed=s) for s in range(800)]  # seeded
    share = draws.count("blade") / len(draws)
    assert 0.43 < share < 0.57  # uniform over the two parts: sd 0.018 at n = 800
    with pytest.raises(ValueError, match="hand_prior"):
        hand_region_for("text2hoi", parts, "handle", seed=0)


def test_a_conditions_prior_follows_its_region_awareness_unless_the_protocol_says():
    def cond(**kw):
        return ConditionSpec(name="X", region_awareness=kw.pop("ra"), collision_avoidance=True, **kw)

    assert cond(ra=True).receiving_hand_prior == "intent"
    assert cond(ra=False).receiving_hand_prior == "object"
    assert cond(ra=False, hand_prior="intent").receiving_hand_prior == "intent"
    assert default_hand_prior(False) == "object"
    with pytest.raises(ValidationError, match="hand_prior"):
        cond(ra=True, hand_prior="anywhere")


def test_without_the_usage_the_hand_lands_off_it_and_the_gripper_on_it_more_often():
    """A1 with the object prior covers the usage region more often than A1 told the usage,
    at the grasp stage over every object and both hands (the prior's whole point)."""
    cat = load_catalogue()
    covered = {"intent": [], "object": []}
    for oid in cat.ids:
        spec = cat[oid]
        geometry = object_candidates(spec).geometry
        for side in ("left", "right"):
            for part in spec.parts:
                hand = DEFAULT_PREDICTOR.predict(geometry, (part,), side).pose
                m = plan_grasp(spec, side=side, mode="A1", hand=hand).selection.selected
                hit = bool(m is not None and region_covered(m))
                covered["object"].append(hit)
                if part == spec.human_part:
                    covered["intent"].append(hit)
    assert np.mean(covered["object"]) > np.mean(covered["intent"]) + 0.2


@pytest.fixture(scope="module")
def chain():
    lab = load_lab()
    return Handover(lab, make_intent_stage("typed", "embedded"), make_receiver("simulated", lab, seed=2),
                    make_executor("sim", lab), load_catalogue())


def test_the_chain_predicts_the_hand_on_the_drawn_part_and_the_choice_reruns(chain):
    knife = chain.catalogue["knife"]
    seed = next(s for s in range(100) if hand_region_for("object", knife.parts, "handle", s) == "blade")
    spec = TrialSpec(("knife", "mug", "pan"), ("left", "centre", "right"), "A1", Constraints.for_condition("A1"),
                     seed=seed, hand_prior="object")
    res = chain.run(spec, "hand me the knife", receiver=make_receiver("simulated", chain.lab, seed=5))
    g = res.grasp
    assert g.human_region == "handle" and g.hand_prior == "object" and g.hand_region == "blade"
    on_blade = DEFAULT_PREDICTOR.predict(object_candidates(knife).geometry, ("blade",), g.side).pose
    np.testing.assert_allclose(g.hand.center, on_blade.center, atol=1e-9)
    if g.selected_id is not None:
        assert rerun_grasp_choice(g, knife) == g.selected_id
