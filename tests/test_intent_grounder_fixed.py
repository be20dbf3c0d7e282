"""The whole embedded grounder on an embedder with fixed similarities: the chain from
evidence to rules to the Intent record, without the sentence model."""
import json

import numpy as np
import pytest
from _fake_embedder import FixedEmbedder

from pipeline.intent.grounding import EmbeddedConfig, EmbeddedGrounder
from pipeline.jsonable import to_jsonable


def grounder(similar=None, **config):
    return EmbeddedGrounder(embedder=FixedEmbedder(similar), config=EmbeddedConfig(**config), cache_dir=None)


def test_the_embedder_gives_the_similarities_asked_for():
    e = FixedEmbedder({"a": [("b", 0.8)], "d": [("b", 0.5), ("c", 0.3)]})
    v = e.encode(["a", "b", "c", "d"])
    assert v[0] @ v[1] == pytest.approx(0.8, abs=1e-5) and np.allclose(np.linalg.norm(v, axis=1), 1, atol=1e-5)
    assert abs(v[0] @ v[2]) < 0.2
    assert (v[3] @ v[1], v[3] @ v[2]) == (pytest.approx(0.5, abs=1e-5), pytest.approx(0.3, abs=1e-5))


def test_a_request_that_repeats_a_use_phrase_gets_its_object_and_region_by_the_leader_rule():
    it = grounder().ground("I want to cut paper", ["scissors", "knife", "mug"])
    assert (it.object, it.human_region, it.use, it.ambiguous) == ("scissors", "handles", "cut", False)
    assert it.decided_by == "leader"
    assert "verb: cut (served by scissors, knife)" in it.trace


def test_a_name_is_decided_lexically_and_the_model_is_called_once():
    g = grounder()
    g.warm_up()
    g.embedder.calls.clear()
    it = g.ground("pass me the spanner", ["wrench", "pliers", "hammer"])
    assert it.object == "wrench" and it.decided_by == "one_named" and len(g.embedder.calls) == 1


def test_an_activity_two_objects_serve_asks():
    it = grounder().ground("I want to cook", ["pan", "spatula", "mug"])
    assert it.ambiguous and it.decided_by == "bare_activity" and set(it.candidates) == {"pan", "spatula"}


def test_a_close_call_asks_and_a_clear_lead_answers():
    scene = ["wrench", "pliers", "mug"]
    near_both = {"sort this out": [("tighten the bolt", 0.62), ("bend the wire", 0.6)]}
    it = grounder(near_both).ground("I need to sort this out", scene)
    assert it.ambiguous and it.decided_by == "close_call" and set(it.candidates) == {"wrench", "pliers"}
    near_one = {"sort this out": [("tighten the bolt", 0.75), ("bend the wire", 0.5)]}
    it = grounder(near_one).ground("I need to sort this out", scene)
    assert (it.object, it.ambiguous, it.decided_by) == ("wrench", False, "leader")
    it = grounder(near_both, rules_off=("close_call",)).ground("I need to sort this out", scene)
    assert (it.object, it.ambiguous, it.decided_by) == ("wrench", False, "leader")


def test_nothing_fitting_asks():
    it = grounder().ground("I feel like doing something nice", ["wrench", "pliers", "mug"])
    assert it.needs_clarification and it.decided_by in ("nothing_fits_clearly", "nothing_specific")


def test_decided_by_and_trace_reach_the_json():
    it = grounder().ground("not the knife, the scissors", ["knife", "scissors", "mug"])
    d = json.loads(json.dumps(to_jsonable(it)))
    assert d["decided_by"] == "one_named" and "excluded: knife" in d["trace"]
    assert {"object", "human_region", "robot_region", "hand", "template", "confidence", "alternatives",
            "ambiguous", "candidates"} <= set(d)


def test_the_shipped_calibration_loads_and_leaves_lexical_decisions_alone():
    g = grounder(calibrated=True)
    assert g.calibration is not None and "leader" in g.calibration.rules and "one_named" not in g.calibration.rules
    it = g.ground("pass me the spanner", ["wrench", "pliers", "hammer"])
    assert (it.object, it.decided_by, it.confidence) == ("wrench", "one_named", 0.97)
    it = g.ground("I want to cut paper", ["scissors", "knife", "mug"])
    assert it.object == "scissors" and any("calibrated p=" in t for t in it.trace)


def test_the_intent_with_its_trace_round_trips_and_an_older_record_still_reads():
    from pipeline.intent.records import Intent
    from pipeline.jsonable import from_jsonable

    it = grounder().ground("not the knife, the scissors", ["knife", "scissors", "mug"])
    d = json.loads(json.dumps(to_jsonable(it)))
    assert from_jsonable(Intent, d) == it
    del d["decided_by"], d["trace"]  # a session logged before these fields existed
    old = from_jsonable(Intent, d)
    assert (old.object, old.decided_by, old.trace) == ("scissors", "", ())


@pytest.mark.parametrize(
    "said, scene",
    [
        ("Pass me the teapot, would you.", ["mug", "bottle", "pan"]),
        ("Chuck us the lighter, I'm doing the birthday candles.", ["flashlight", "marker", "mug"]),
        ("can you pass me the spork please", ["knife", "spatula", "mug"]),
    ],
)
def test_a_thing_outside_the_catalogue_asks_without_offering_a_neighbour(said, scene):
    it = grounder().ground(said, scene)
    assert (it.object, it.ambiguous, it.candidates, it.decided_by) == (None, True, (), "other_thing")
    assert it.needs_clarification


def test_after_a_correction_the_object_taken_back_is_not_answered():
    scene = ["pliers", "wrench", "screwdriver"]
    said = ("Pass me the pliers, actually no, that's a big nut, the pliers will only chew up the corners, "
            "I need the proper thing that fits right over it")
    it = grounder().ground(said, scene)
    assert it.object != "pliers" and "pliers" in it.excluded and "pliers" not in it.candidates


def test_a_word_the_catalogue_does_not_know_is_a_name_only_when_it_fits_one_objects_names_clearly():
    scene = ["scissors", "mug", "marker"]
    it = grounder({"the snips": [("the snippers", 0.86)]}).ground("Chuck me the snips, I've got a label to trim", scene)
    assert (it.object, it.ambiguous, it.decided_by) == ("scissors", False, "other_thing")
    # fits two objects' names about as well: ask, offering no neighbour
    both = {"the snips": [("the snippers", 0.8), ("the marker pens", 0.75)]}
    it = grounder(both).ground("Chuck me the snips, I've got a label to trim", scene)
    assert (it.object, it.ambiguous, it.candidates) == (None, True, ())
    # a listed other thing asks however close it is to a name
    it = grounder({"the teapot": [("the teacup", 0.9)]}).ground("pass me the teapot, would you", ["mug", "pan"])
    assert (it.object, it.ambiguous) == (None, True)
