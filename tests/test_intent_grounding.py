"""The embedded grounder on the behaviours the issue names, with the real MiniLM model."""
import json
import os

import numpy as np
import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from pipeline.intent.embedding import MiniLMEmbedder, PhraseBankCache  # noqa: E402
from pipeline.intent.descriptions import described_objects, description_rest, unverifiable_description  # noqa: E402
from pipeline.intent.grounding import EmbeddedGrounder, SceneError  # noqa: E402
from pipeline.jsonable import to_jsonable  # noqa: E402


@pytest.fixture(scope="module")
def grounder():
    g = EmbeddedGrounder()
    g.warm_up()
    return g


def test_named_object_gets_its_default_regions_and_the_template(grounder):
    it = grounder.ground("pass me the drill", ["drill", "screwdriver", "hammer"])
    assert (it.object, it.human_region, it.robot_region) == ("drill", "handle", "head")
    assert it.template == "the robot grasps the drill head, the human grasps the handle"
    assert not it.ambiguous and it.hand == "right" and not it.hand_stated


def test_synonym(grounder):
    it = grounder.ground("pass me the spanner", ["wrench", "pliers", "hammer"])
    assert it.object == "wrench" and not it.ambiguous
    it = grounder.ground("can I have the remote", ["controller", "flashlight", "marker"])
    assert it.object == "controller" and it.human_region == "grips" and not it.ambiguous


def test_use_selects_the_object_among_confusable_ones(grounder):
    it = grounder.ground("I want to cut paper", ["scissors", "knife", "mug"])
    assert (it.object, it.human_region, it.use) == ("scissors", "handles", "cut")
    it = grounder.ground("I need to slice some bread", ["knife", "scissors", "spatula"])
    assert it.object == "knife" and not it.ambiguous


def test_use_sets_the_human_region_from_the_catalogue(grounder):
    it = grounder.ground("I want to warm my hands on my coffee", ["mug", "bottle", "flashlight"])
    assert (it.object, it.human_region, it.robot_region) == ("mug", "body", "handle")


def test_stated_part(grounder):
    it = grounder.ground("I want to hold the mug by the body", ["mug", "bottle", "marker"])
    assert it.human_region == "body"


def test_indirect_request(grounder):
    it = grounder.ground("the thing I cut paper with", ["scissors", "knife", "pliers"])
    assert it.object == "scissors" and not it.ambiguous


def test_negation_rules_out_the_named_object(grounder):
    it = grounder.ground("not the knife, the scissors", ["knife", "scissors", "mug"])
    assert it.object == "scissors" and it.excluded == ("knife",)
    it = grounder.ground("not the knife, I want to cut paper", ["knife", "scissors", "bottle"])
    assert it.object == "scissors" and "knife" not in [a.object for a in it.alternatives]


def test_disfluent_request(grounder):
    it = grounder.ground("um give me the the drill", ["drill", "screwdriver", "flashlight"])
    assert it.object == "drill" and not it.ambiguous


def test_receiving_hand(grounder):
    it = grounder.ground("pass it to my left hand, the mug", ["mug", "bottle", "knife"])
    assert it.object == "mug" and it.hand == "left" and it.hand_stated
    it = grounder.ground("give me the mug", ["mug", "bottle"], default_hand="left")
    assert it.hand == "left" and not it.hand_stated


def test_thirst_with_mug_and_bottle_asks(grounder):
    it = grounder.ground("I'm thirsty", ["mug", "bottle", "marker"])
    assert it.ambiguous and set(it.candidates) == {"mug", "bottle"}
    assert it.needs_clarification


def test_shared_head_noun_is_ambiguous_unless_the_rest_decides(grounder):
    it = grounder.ground("pass me the brush", ["toothbrush", "hairbrush", "mug"])
    assert it.ambiguous and set(it.candidates) == {"toothbrush", "hairbrush"}
    it = grounder.ground("give me the brush, not the toothbrush", ["hairbrush", "toothbrush", "mug"])
    assert it.object == "hairbrush" and not it.ambiguous


def test_vague_request_asks(grounder):
    it = grounder.ground("give me the tool", ["wrench", "pliers", "hammer"])
    assert it.ambiguous and set(it.candidates) == {"wrench", "pliers", "hammer"}


def test_object_not_on_the_table_is_not_replaced_by_a_neighbour(grounder):
    it = grounder.ground("give me the screwdriver", ["drill", "hammer", "wrench"])
    assert it.object is None and it.needs_clarification
    assert "screwdriver" in it.reason


def test_scene_errors_name_the_unknown_object(grounder):
    with pytest.raises(SceneError, match="'teapot'"):
        grounder.ground("give me the mug", ["mug", "teapot"])
    with pytest.raises(SceneError, match="no objects"):
        grounder.ground("give me the mug", [])


def test_scores_are_cosines_of_the_request_and_the_best_phrase(grounder):
    """Alternative scores equal an independent cosine over the scene's catalogue phrases."""
    it = grounder.ground("I need something to make holes in the wall", ["drill", "screwdriver", "hammer"])
    model = grounder.embedder._model()
    lex = grounder.lexicon
    u = model.encode(["make holes in the wall"], normalize_embeddings=True)[0]
    for alt in it.alternatives:
        phrases = [p.text for p in lex.phrases if p.object == alt.object]
        v = model.encode(phrases, normalize_embeddings=True)
        assert alt.score == pytest.approx(float((v @ u).max()), abs=1e-3)


def test_the_opening_verb_outweighs_a_shared_noun(grounder):
    """'cook some vegetables': the pan's verb, not the knife's 'cut vegetables'."""
    it = grounder.ground("I want to cook some vegetables", ["pan", "knife", "bottle"])
    assert it.object == "pan" and not it.ambiguous
    cosine_only = EmbeddedGrounder(lexicon=grounder.lexicon, embedder=grounder.embedder,
                                   config=type(grounder.config)(verb_bonus=0.0))
    assert cosine_only.ground("I want to cook some vegetables", ["pan", "knife", "bottle"]).object == "knife"


def test_activity_only_requests_are_recognised():
    from pipeline.intent.grounding import activity_only

    assert activity_only("fix this with") == "fix"
    assert activity_only("cut something") == "cut"
    assert activity_only("cook") == "cook"
    assert activity_only("cut paper") is None  # an object cue follows the verb
    assert activity_only("grab this bolt") is None
    assert activity_only("this one") is None and activity_only("") is None


def test_use_phrase_verbs_are_activities_the_object_serves(grounder):
    """Every catalogue use verb, and the contentful verb opening each use phrase, is served."""
    lex = grounder.lexicon
    for spec in lex.catalogue:
        for use in spec.uses:
            assert lex.serves(spec.id, use.verb), (spec.id, use.verb)
    assert lex.serves("pliers", "grab") and lex.serves("pliers", "grabbing")  # "grab this small part"
    assert not lex.serves("bottle", "have")  # "have a drink": a light verb says nothing
    assert not lex.serves("mug", "cut")


def test_an_activity_several_scene_objects_serve_asks(grounder):
    it = grounder.ground("I want to cook", ["pan", "spatula", "mug"])
    assert it.ambiguous and set(it.candidates) == {"pan", "spatula"} and "activity (cook)" in it.reason
    it = grounder.ground("give me something to fix this with", ["wrench", "screwdriver", "hammer"])
    assert it.ambiguous and set(it.candidates) == {"wrench", "screwdriver", "hammer"}
    it = grounder.ground("I want to play", ["controller", "hammer", "mug"])  # one object serves it
    assert it.object == "controller" and not it.ambiguous


def test_an_activity_only_request_is_scored_by_cosine_without_the_verb_bonus(grounder):
    """'scrub with': no noun for the verb to outweigh, so the toothbrush's 'scrub the tiles'
    does not lift it over the hairbrush; the scores are the plain cosines."""
    it = grounder.ground("I need something to scrub with", ["toothbrush", "hairbrush", "pan"])
    assert it.ambiguous and set(it.candidates) >= {"toothbrush", "hairbrush"}
    model = grounder.embedder._model()
    u = model.encode(["scrub with"], normalize_embeddings=True)[0]
    for alt in it.alternatives:
        v = model.encode([p.text for p in grounder.lexicon.phrases if p.object == alt.object],
                         normalize_embeddings=True)
        assert alt.score == pytest.approx(float((v @ u).max()), abs=1e-3)


def test_a_verb_opening_a_use_phrase_weighs_against_a_shared_noun(grounder):
    """'grab this bolt': the pliers grab, the wrench turns bolts; both fit, so it asks.
    With only declared use verbs the wrench's bolt phrases decide alone."""
    it = grounder.ground("I need to grab this bolt", ["pliers", "wrench", "marker"])
    assert it.ambiguous and set(it.candidates) == {"pliers", "wrench"}
    declared = EmbeddedGrounder(lexicon=grounder.lexicon, embedder=grounder.embedder,
                                config=type(grounder.config)(phrase_verbs=False))
    it = declared.ground("I need to grab this bolt", ["pliers", "wrench", "marker"])
    assert it.object == "wrench" and not it.ambiguous


def test_use_phrase_verbs_may_make_it_ask_but_never_change_the_answer(grounder):
    declared = EmbeddedGrounder(lexicon=grounder.lexicon, embedder=grounder.embedder,
                                config=type(grounder.config)(phrase_verbs=False))
    for text, scene in [("I want to drive in a screw", ["screwdriver", "hammer", "wrench"]),
                        ("I want to chop the onion", ["knife", "spatula", "pan"]),
                        ("I want to flip the pancakes", ["spatula", "pan", "knife"]),
                        ("I need to undo the nut", ["wrench", "pliers", "screwdriver"]),
                        ("I need to grab this bolt", ["pliers", "wrench", "marker"])]:
        with_phrases, without = grounder.ground(text, scene), declared.ground(text, scene)
        assert with_phrases.object == without.object, text
        assert with_phrases.ambiguous or not without.ambiguous, text


def test_intent_json_has_the_contract_keys(grounder):
    data = json.loads(json.dumps(to_jsonable(grounder.ground("I want the pliers", ["pliers", "wrench"]))))
    for key in ("object", "human_region", "robot_region", "hand", "template", "confidence",
                "alternatives", "ambiguous", "candidates"):
        assert key in data
    assert data["alternatives"][0]["object"] == "pliers"


def test_phrase_bank_embeddings_are_cached_on_disk(tmp_path, monkeypatch, grounder):
    calls = []

    class Counting:
        name = "counting"
        model_path = "x"

        def encode(self, sentences):
            calls.append(len(sentences))
            return grounder.embedder.encode(sentences)

    monkeypatch.setattr(PhraseBankCache, "_memory", {})
    phrases = ["cut paper", "drink coffee"]
    first = PhraseBankCache(Counting(), tmp_path).get(phrases)
    assert calls == [2] and len(list(tmp_path.glob("*.npy"))) == 1
    monkeypatch.setattr(PhraseBankCache, "_memory", {})
    again = PhraseBankCache(Counting(), tmp_path).get(phrases)
    assert calls == [2]  # read from disk, not re-embedded
    np.testing.assert_allclose(first, again)


def test_missing_model_directory_is_named(tmp_path):
    from pipeline.intent.embedding import ModelUnavailable

    with pytest.raises(ModelUnavailable, match="not found"):
        MiniLMEmbedder(tmp_path / "nowhere").encode(["x"])


def test_stage_from_speech_end_points_recognises_and_grounds(grounder):
    from pathlib import Path

    from pipeline.intent.asr import PocketSphinxASR, TypedASR
    from pipeline.intent.stage import intent_from_speech, intent_from_text
    from pipeline.intent.wav import read_wav

    utt = read_wav(Path(__file__).parent / "fixtures" / "audio" / "give_drill.wav")
    it, heard = intent_from_speech(utt, ["drill", "hammer", "wrench"], PocketSphinxASR(), grounder)
    assert it.object == "drill" and it.transcript.backend == "pocketsphinx"
    assert heard.duration_s <= utt.duration_s and heard.source == utt.source
    silent, _ = intent_from_speech(utt, ["drill"], TypedASR(""), grounder, endpoint=False)
    assert silent.object is None and silent.needs_clarification and "nothing was recognised" in silent.reason
    typed = intent_from_text("give me the hammer", ["drill", "hammer"], grounder)
    assert typed.object == "hammer" and typed.transcript.backend == "typed"


def test_a_close_call_is_decided_when_every_lexical_cue_points_at_the_leader(grounder):
    from pipeline.intent.grounding import EmbeddedConfig

    scene = ["pan", "knife", "bottle"]
    utterance = "I want to cook some vegetables"  # "cook": only the pan's verb
    it = grounder.ground(utterance, scene)
    assert (it.object, it.human_region) == ("pan", "handle") and not it.ambiguous
    s = {a.object: a.score for a in it.alternatives}
    assert s["pan"] - s["knife"] < grounder.config.margin  # the cosines alone are a close call
    plain = EmbeddedGrounder(lexicon=grounder.lexicon, embedder=grounder.embedder,
                             config=EmbeddedConfig(cue_agreement=False))
    it = plain.ground(utterance, scene)
    assert it.ambiguous and "pan" in it.candidates


def test_cues_must_all_point_at_the_leader_and_never_promote_another(grounder):
    from pipeline.intent.rules import cues_agree

    def agree(text, verb, close):
        return cues_agree(grounder.lexicon, text, verb, close)

    assert agree("brush hair", "brush", ["hairbrush", "toothbrush"])  # "hair": the hair brush's word alone
    assert not agree("brush hair", "brush", ["toothbrush", "hairbrush"])  # it cannot promote the other
    assert not agree("brush", "brush", ["hairbrush", "toothbrush"])  # a cue both share says nothing
    assert not agree("grab this bolt", "grab", ["wrench", "pliers"])  # "grab": pliers, "bolt": wrench


def test_a_bare_activity_gets_no_cue_confirmation(grounder):
    # only the toothbrush has a "scrub" phrase, but a hairbrush scrubs as well: ask
    it = grounder.ground("I need something to scrub with", ["toothbrush", "hairbrush", "pan"])
    assert it.ambiguous and set(it.candidates) >= {"toothbrush", "hairbrush"}


def test_a_use_shared_by_two_scene_objects_asks_but_an_own_use_decides(grounder):
    # "make an omelette" is written once for the pan and the spatula: both fit it equally
    it = grounder.ground("let's make an omelette", ["pan", "spatula", "knife"])
    assert it.ambiguous and set(it.candidates) == {"pan", "spatula"}
    s = {a.object: a.score for a in it.alternatives}
    assert s["pan"] == s["spatula"]
    it = grounder.ground("I need to flip the burgers", ["pan", "spatula", "knife"])  # the spatula's own use
    assert it.object == "spatula" and not it.ambiguous
    # without the other member on the table a shared use names its object
    it = grounder.ground("let's make an omelette", ["pan", "mug", "knife"])
    assert (it.object, it.human_region) == ("pan", "handle") and not it.ambiguous


def test_a_close_call_on_a_shared_verb_is_decided_by_the_workpiece(grounder):
    from pipeline.intent.grounding import EmbeddedConfig

    scene = ["scissors", "knife", "marker"]
    utterance = "I want to cut out this picture"  # knife and scissors both cut; "cut this out" is the scissors'
    it = grounder.ground(utterance, scene)
    assert (it.object, it.human_region) == ("scissors", "handles") and not it.ambiguous
    s = {a.object: a.score for a in it.alternatives}
    assert abs(s["scissors"] - s["knife"]) < grounder.config.margin  # whole sentences: a close call
    # the same measured independently: the workpieces' cosines, recomputed here
    v = grounder.embedder.encode(["out this picture", "this out", "the cake"])
    assert float(v[0] @ v[1]) - float(v[0] @ v[2]) >= grounder.config.margin
    plain = EmbeddedGrounder(lexicon=grounder.lexicon, embedder=grounder.embedder,
                             config=EmbeddedConfig(workpiece_test=False))
    assert plain.ground(utterance, scene).ambiguous
    # a workpiece nothing fits well leaves the doubt: "cut this in half" fits both
    assert grounder.ground("I need to cut this in half", ["knife", "scissors", "mug"]).ambiguous


def test_a_request_ending_on_a_container_word_picks_the_vessel(grounder):
    it = grounder.ground("whatever you cook an omelette in", ["pan", "spatula", "mug"])
    assert it.object == "pan" and not it.ambiguous
    # both are vessels: the cue says nothing
    assert grounder.ground("something to drink from", ["mug", "bottle", "pan"]).ambiguous


@pytest.mark.parametrize("utterance, scene", [
    ("give me a pencil", ["marker", "scissors", "mug"]),
    ("could I get the glass", ["mug", "bottle", "pan"]),
    ("the big plate please", ["pan", "spatula", "knife"]),
])
def test_a_thing_outside_the_catalogue_is_not_replaced_by_a_neighbour(grounder, utterance, scene):
    it = grounder.ground(utterance, scene)
    assert it.object is None and it.ambiguous and it.candidates == () and it.needs_clarification
    assert "not a catalogue object" in it.reason


def test_other_things_only_count_as_a_bare_noun_phrase(grounder):
    lex = grounder.lexicon
    assert lex.other_thing("a pencil") == "pencil" and lex.other_thing("the big glass") == "glass"
    assert lex.other_thing("cut paper") is None  # a verb, not a determiner: a use
    assert lex.other_thing("the cup") is None  # a catalogue synonym (the mug) is never an other thing
    it = grounder.ground("I want to cut paper", ["scissors", "knife", "mug"])
    assert it.object == "scissors" and not it.ambiguous


def test_the_verb_said_with_a_name_picks_the_use_and_its_part(grounder):
    it = grounder.ground("I need to sync the controller", ["controller", "flashlight", "mug"])
    assert (it.object, it.human_region, it.use) == ("controller", "body", "pair")  # the pairing button
    it = grounder.ground("I want to play with the controller", ["controller", "flashlight", "mug"])
    assert it.human_region == "grips"
    assert grounder._use_by_verb("controller", "use") == -1  # a verb no use opens decides nothing


def test_a_name_that_only_says_where_is_not_the_request(grounder):
    mentions = grounder.lexicon.mentions("stir the onions in the pan")
    assert [(m.object, m.located) for m in mentions] == [("pan", True)]
    it = grounder.ground("i'd like to stir the onions in the pan", ["spatula", "pan", "bottle"])
    assert it.object == "spatula" and not it.ambiguous
    it = grounder.ground("I want to fry an egg in the pan", ["pan", "spatula", "mug"])  # the place is also the tool
    assert it.object == "pan" and not it.ambiguous
    it = grounder.ground("I need to scrape the bottom of the pan", ["spatula", "pan", "knife"])
    assert it.object == "spatula" and not it.ambiguous
    it = grounder.ground("hold the handle of the pan for me", ["pan", "spatula", "knife"])  # a part: the pan itself
    assert it.object == "pan" and not it.ambiguous


def test_a_description_by_parts_keeps_the_objects_that_have_them(grounder):
    lex = grounder.lexicon
    assert described_objects("the one with the cap", ["marker", "scissors", "hammer"], lex.part_words) == ["marker"]
    assert described_objects("the thing with jaws that snips wire", ["pliers", "scissors", "wrench"], lex.part_words) == ["pliers", "wrench"]
    assert described_objects("could do with a drink", ["mug", "bottle"], lex.part_words) == []  # not a description of a thing
    it = grounder.ground("the one with the cap", ["marker", "scissors", "hammer"])
    assert (it.object, it.ambiguous) == ("marker", False)
    it = grounder.ground("the one with bristles", ["hairbrush", "toothbrush", "mug"])  # both have bristles
    assert it.ambiguous and set(it.candidates) == {"hairbrush", "toothbrush"}
    it = grounder.ground("the thing with jaws that snips wire", ["pliers", "scissors", "wrench"])
    assert (it.object, it.ambiguous) == ("pliers", False)  # the rest of the request decides among the two


def test_a_phrase_verb_only_brings_doubt_when_it_lifts_another_object_more_than_the_leader(grounder):
    # "snip" opens phrases of all three; it lifts none over the scissors, whose thread phrase decides
    it = grounder.ground("i want to snip this loose thread off my sleeve", ["scissors", "knife", "pliers"])
    assert (it.object, it.ambiguous) == ("scissors", False)
    # "serve" is the pan's own use verb but only opens the spatula's shared phrase: ask
    it = grounder.ground("I want to serve the food", ["pan", "spatula", "mug"])
    assert it.ambiguous and set(it.candidates) == {"pan", "spatula"}


def test_phrases_opening_with_a_function_word_add_no_activity(grounder):
    assert not grounder.lexicon.serves("knife", "the")  # "the kitchen thing" is not an activity
    assert grounder.lexicon.serves("flashlight", "light")


def test_a_corrected_name_for_the_same_object_is_not_ruled_out(grounder):
    it = grounder.ground("the, um, the cup- sorry, the mug", ["mug", "pan", "controller"])
    assert (it.object, it.excluded) == ("mug", ())
    it = grounder.ground("not the hairbrush, the other brush", ["toothbrush", "hairbrush", "bottle"])
    assert it.object == "toothbrush" and it.excluded == ("hairbrush",)


def test_what_follows_a_generic_head_is_the_evidence(grounder):
    it = grounder.ground("the tool for nuts and bolts", ["wrench", "screwdriver", "hammer"])
    assert (it.object, it.ambiguous) == ("wrench", False)
    assert grounder.ground("the tool please", ["wrench", "screwdriver", "hammer"]).ambiguous
    assert grounder.ground("I need a hand", ["mug", "knife", "marker"]).ambiguous  # help, not a hand-held thing


def test_descriptions_by_words_of_the_parts(grounder):
    lex = grounder.lexicon
    assert described_objects("the battery one that spins", ["flashlight", "screwdriver", "drill"], lex.part_words) == ["flashlight", "drill"]
    assert described_objects("the long one", ["spatula", "knife", "mug"], lex.part_words) == []  # relative words pick nothing
    it = grounder.ground("the battery one that spins", ["flashlight", "screwdriver", "drill"])
    assert (it.object, it.ambiguous) == ("drill", False)
    it = grounder.ground("the sharp one from the kitchen drawer", ["knife", "spatula", "pan"])
    assert (it.object, it.human_region) == ("knife", "handle")
    it = grounder.ground("the one with the screw-on lid please", ["toothbrush", "bottle", "mug"])
    assert (it.object, it.human_region) == ("bottle", "body")  # a description is no use: default parts
    assert grounder.ground("the sharp one", ["knife", "scissors", "mug"]).ambiguous


def test_grabbing_a_part_states_it(grounder):
    it = grounder.ground("give me the marker, I'll grab the cap end", ["marker", "hammer", "mug"])
    assert (it.object, it.human_region, it.robot_region) == ("marker", "cap", "barrel")


def test_a_correction_to_a_name_followed_by_more_talk_keeps_the_name(grounder):
    it = grounder.ground("the scissors, no, the knife sorry, I'm cutting cheese", ["scissors", "mug", "knife"])
    assert (it.object, it.excluded) == ("knife", ("scissors",))
    # corrected away from a name to a description: the name stays ruled out
    it = grounder.ground("the knife, sorry, I mean something to cut paper", ["knife", "scissors", "mug"])
    assert it.object == "scissors" and it.excluded == ("knife",)


def test_what_do_i_questions_and_informal_verbs(grounder):
    it = grounder.ground("what do I fry these mushrooms in?", ["spatula", "pan", "knife"])
    assert (it.object, it.ambiguous) == ("pan", False)
    it = grounder.ground("I wanna brush my, um, my teeth", ["toothbrush", "hairbrush", "pan"])
    assert (it.object, it.ambiguous) == ("toothbrush", False)  # "wanna brush": a verb, not the brush


def test_a_description_is_decided_by_most_of_its_part_words(grounder):
    it = grounder.ground("the one with the trigger and the battery pack", ["screwdriver", "flashlight", "drill"])
    assert (it.object, it.ambiguous) == ("drill", False)  # trigger and battery: the drill's grip
    it = grounder.ground("the one with the screw top, I need to open it", ["knife", "mug", "bottle"])
    assert (it.object, it.human_region) == ("bottle", "neck")  # described, and the use sets the part


def test_a_material_is_checked_against_what_each_object_is_made_of(grounder):
    it = grounder.ground("the plastic one", ["hairbrush", "controller", "bottle"])  # all three can be
    assert it.ambiguous and set(it.candidates) == {"hairbrush", "controller", "bottle"}
    it = grounder.ground("the ceramic one with the handle", ["mug", "hairbrush", "bottle"])
    assert (it.object, it.ambiguous) == ("mug", False)
    it = grounder.ground("the heavy steel one", ["wrench", "controller", "hammer"])
    assert it.ambiguous and set(it.candidates) == {"wrench", "hammer"}


def test_size_words_are_compared_on_the_meshes(grounder):
    lex = grounder.lexicon
    # bounding boxes of the procedural meshes: the pan's is many times the marker's
    assert lex.sizes["pan"]["volume"] > 10 * lex.sizes["marker"]["volume"]
    it = grounder.ground("the big one", ["pan", "marker", "toothbrush"])
    assert (it.object, it.ambiguous) == ("pan", False)
    it = grounder.ground("the big brush, not the little one", ["hairbrush", "toothbrush", "mug"])
    assert (it.object, it.ambiguous) == ("hairbrush", False)
    it = grounder.ground("the small brush for your mouth", ["marker", "toothbrush", "hairbrush"])
    assert (it.object, it.ambiguous) == ("toothbrush", False)
    # a spatula is not clearly longer than a kitchen knife: ask
    it = grounder.ground("the long one", ["spatula", "knife", "mug"])
    assert it.ambiguous and {"spatula", "knife"} <= set(it.candidates)


def test_colour_alone_asks(grounder):
    it = grounder.ground("the red one", ["mug", "bottle", "marker"])
    assert it.ambiguous and "does not single out one object" in it.reason
    assert unverifiable_description("the big red one")
    assert not unverifiable_description("the one with the cap")


def test_more_ways_to_say_a_part_or_a_place(grounder):
    it = grounder.ground("the mug please, I'll hold it round the body", ["flashlight", "mug", "bottle"])
    assert (it.object, it.human_region) == ("mug", "body")
    it = grounder.ground("this egg's stuck to the pan, I need to get under it", ["pan", "spatula", "knife"])
    assert it.object == "spatula"  # the pan is where the egg is
    it = grounder.ground("the one with the cross-shaped tip", ["marker", "screwdriver", "hammer"])
    assert it.object == "screwdriver"
    it = grounder.ground("the bit of kit that makes holes in brick", ["drill", "screwdriver", "hammer"])
    assert (it.object, it.human_region) == ("drill", "handle")  # "bit of kit" is no drill bit


def test_informal_carriers_and_bare_activities_with_a_beneficiary(grounder):
    it = grounder.ground("Grab me a comb.", ["scissors", "hairbrush", "toothbrush"])
    assert it.object is None and "not a catalogue object" in it.reason  # a comb is no hairbrush
    it = grounder.ground("Chuck us the combis, would you?", ["pliers", "screwdriver", "wrench"])
    assert it.object == "pliers" and not it.ambiguous
    it = grounder.ground("loosen this for me", ["pliers", "screwdriver", "wrench"])  # "for me" names no workpiece
    assert it.ambiguous and len(it.candidates) >= 2


def test_what_a_described_thing_does_decides_among_the_described(grounder):
    lex = grounder.lexicon
    assert description_rest("the thing with jaws that snips wire") == "snips wire"
    assert description_rest("the one with the cap") == ""
    it = grounder.ground("The one with the wide flat blade for flipping.", ["spatula", "pan", "knife"])
    assert (it.object, it.ambiguous) == ("spatula", False)
    it = grounder.ground("The one with the trigger.", ["drill", "controller", "hammer"])  # both have triggers
    assert it.ambiguous and set(it.candidates) == {"drill", "controller"}


def test_a_longer_name_of_something_else_shadows_a_catalogue_word(grounder):
    it = grounder.ground("Can you hand me the TV remote?", ["bottle", "flashlight", "controller"])
    assert it.object is None and "tv remote" in it.reason
    assert grounder.ground("pass me the remote", ["bottle", "flashlight", "controller"]).object == "controller"
    it = grounder.ground("Pass me a spoon so I can stir my tea", ["mug", "knife", "bottle"])
    assert it.object is None and "spoon" in it.reason


def test_a_vessel_breaks_an_exact_tie_of_a_shared_use(grounder):
    scene = ["spatula", "pan", "knife"]
    it = grounder.ground("I need to fry these mushrooms", scene)  # frying: pan and spatula
    assert it.ambiguous and set(it.candidates) == {"pan", "spatula"}
    it = grounder.ground("what do I fry these mushrooms in?", scene)
    assert (it.object, it.ambiguous) == ("pan", False)
    it = grounder.ground("I want to take this apart", ["bottle", "screwdriver", "pliers"])
    assert it.ambiguous and set(it.candidates) == {"screwdriver", "pliers"}


def test_a_thing_outside_the_catalogue_asked_for_in_a_longer_sentence(grounder):
    it = grounder.ground("where's the TV remote, can I have it", ["bottle", "controller", "flashlight"])
    assert it.object is None and "tv remote" in it.reason
    it = grounder.ground("I need to change the drill bit", ["drill", "screwdriver", "wrench"])  # a use of the drill
    assert (it.object, it.human_region) == ("drill", "head")


def test_the_other_one_after_ruling_out_all_but_one(grounder):
    it = grounder.ground("not the hammer or the pliers, the other one", ["pliers", "hammer", "flashlight"])
    assert (it.object, it.ambiguous, set(it.excluded)) == ("flashlight", False, {"hammer", "pliers"})


def test_a_negated_description_rules_out_what_it_describes(grounder):
    it = grounder.ground("the one that isn't sharp", ["mug", "knife", "scissors"])
    assert it.object == "mug" and not it.ambiguous and set(it.excluded) == {"knife", "scissors"}
    it = grounder.ground("the one you pound with, not the one you grip with", ["pliers", "hammer", "bottle"])
    assert (it.object, it.ambiguous) == ("hammer", False) and it.excluded == ("pliers",)
    # saying what is missing is not a description of a thing on the table
    it = grounder.ground("I'm heading up into the loft and there's no bulb up there", ["hammer", "bottle", "flashlight"])
    assert it.object == "flashlight" and it.excluded == ()


def test_an_activity_said_as_a_description_is_the_activity(grounder):
    it = grounder.ground("the cutting one", ["scissors", "knife", "marker"])
    assert it.ambiguous and set(it.candidates) == {"scissors", "knife"}
    it = grounder.ground("the writing one", ["marker", "flashlight", "mug"])
    assert (it.object, it.ambiguous) == ("marker", False)


def test_the_first_of_two_actions_sets_the_part_held(grounder):
    # the cap comes off first: the bottle is taken by the neck (catalogue: open -> neck)
    it = grounder.ground("I want to twist the lid off and fill it up at the tap", ["bottle", "pan", "mug"])
    assert (it.object, it.human_region) == ("bottle", "neck")
    it = grounder.ground("I want to fill it up at the tap and then take it to the gym", ["bottle", "pan", "knife"])
    assert (it.object, it.human_region) == ("bottle", "body")


def test_with_no_clear_fit_the_one_vessel_is_what_things_go_in(grounder):
    it = grounder.ground("not the spatula, the thing the eggs actually go in", ["pan", "spatula", "toothbrush"])
    assert (it.object, it.ambiguous) == ("pan", False)


def test_a_shared_use_that_fits_clearly_best_is_not_settled_by_another_word(grounder):
    # "cable" occurs in the pliers' own phrases, but the request is the shared cable-tie use
    it = grounder.ground("I need to get this zip tie off the cable", ["pliers", "scissors", "knife"])
    assert it.ambiguous and set(it.candidates) == {"pliers", "scissors", "knife"}


def test_an_adjective_alone_is_a_description_the_catalogue_cannot_check(grounder):
    it = grounder.ground("I need something heavy", ["wrench", "marker", "hammer"])
    assert it.ambiguous and "does not single out one object" in it.reason


def test_a_statement_about_a_thing_is_not_a_request_for_it(grounder):
    # "nail" and "drill bit" are things outside the catalogue, but here they are talked about
    it = grounder.ground("the nail for the frame is only halfway into the wall", ["pliers", "screwdriver", "hammer"])
    assert it.object == "hammer" and not it.ambiguous
    it = grounder.ground("This drill bit's too big for the wall plugs, I need to change it.", ["screwdriver", "drill", "wrench"])
    assert (it.object, it.human_region) == ("drill", "head")
    it = grounder.ground("can I have a nail", ["pliers", "screwdriver", "hammer"])  # asked for: not on the table
    assert it.ambiguous and it.object is None


def test_how_it_will_be_held_is_not_part_of_what_is_wanted(grounder):
    it = grounder.ground("something to fry the mushrooms in ill hold the handle", ["pan", "spatula", "hammer"])
    assert (it.object, it.human_region, it.ambiguous) == ("pan", "handle", False)
    it = grounder.ground("Give me the marker, I'll take the cap.", ["marker", "flashlight", "knife"])
    assert (it.object, it.human_region) == ("marker", "cap")
    it = grounder.ground("I want to take the cap off", ["bottle", "controller", "flashlight"])  # a use, not a hold
    assert (it.object, it.human_region, it.ambiguous) == ("bottle", "neck", False)


def test_a_name_after_by_or_next_to_says_where(grounder):
    it = grounder.ground("Could you grab my coffee cup, please? It's by the bottle.", ["bottle", "mug", "marker"])
    assert (it.object, it.ambiguous) == ("mug", False)


def test_no_inside_a_sentence_is_not_a_negation_of_the_request(grounder):
    it = grounder.ground("Console keeps saying no controller found, I'll have to re-sync it.",
                         ["flashlight", "screwdriver", "controller"])
    assert (it.object, it.excluded) == ("controller", ())
    it = grounder.ground("The controller keeps dropping out, I need to re-sync it.", ["flashlight", "drill", "controller"])
    assert (it.object, it.human_region) == ("controller", "body")  # pairing: held by the body
    it = grounder.ground("no knife please", ["knife", "scissors", "mug"])
    assert it.excluded == ("knife",)


def test_more_carriers_and_hand_only_requests(grounder):
    it = grounder.ground("Right hand, I'm tapping these panel pins in.", ["marker", "hammer", "pliers"])
    assert (it.object, it.hand, it.ambiguous) == ("hammer", "right", False)
    it = grounder.ground("Stick it in my right hand.", ["mug", "pan", "bottle"])
    assert it.ambiguous and it.hand == "right" and "does not say which object" in it.reason


def test_situations_are_matched_but_lend_no_cue_words_and_no_verbs(grounder):
    lex = grounder.lexicon
    situations = [p for p in lex.phrases if p.situation]
    assert situations and all(p.workpiece == "" for p in situations)
    # every word of the knife's situations that is in none of its names or phrases is no cue
    knife_phrases = " ".join(p.text for p in lex.phrases if p.object == "knife" and not p.situation)
    from pipeline.intent.lexicon import content_stems
    only_in_situations = set().union(*(content_stems(p.text) for p in situations if p.object == "knife")) - content_stems(knife_phrases)
    assert only_in_situations and not (only_in_situations & lex.cue_words["knife"])
    # a situation still grounds the request
    it = grounder.ground("these spuds still have their skins on", ["pan", "scissors", "knife"])
    assert (it.object, it.ambiguous) == ("knife", False)


def test_a_named_objects_part_is_not_read_from_its_situations(grounder):
    # "it's" opens one of the controller's pairing situations; the grips are still the part held
    it = grounder.ground("Chuck us the joystick, it's my turn.", ["flashlight", "bottle", "controller"])
    assert (it.object, it.human_region) == ("controller", "grips")


def test_a_thing_the_participant_already_holds_is_not_asked_for(grounder):
    it = grounder.ground("Spatula in my right hand please, I've got the pan in my left.", ["pan", "bottle", "spatula"])
    assert (it.object, it.hand, it.ambiguous) == ("spatula", "right", False)
    it = grounder.ground("Screwdriver please, I'll grab it by the metal shaft.", ["drill", "marker", "screwdriver"])
    assert (it.object, it.human_region) == ("screwdriver", "shaft")


def test_a_preposition_left_stranded_asks_for_the_one_vessel(grounder):
    it = grounder.ground("I've got the burgers ready to fry but nothing to put them in on the hob.",
                         ["spatula", "knife", "pan"])
    assert (it.object, it.ambiguous) == ("pan", False)


def test_a_correction_of_the_part_held_keeps_the_object(grounder):
    it = grounder.ground("Give me the wrench by the handle, or, um, actually I'll take it by the head.",
                         ["pliers", "wrench", "drill"])
    assert (it.object, it.human_region, it.ambiguous) == ("wrench", "head", False)


def test_help_me_is_a_carrier_so_a_bare_activity_still_asks(grounder):
    it = grounder.ground("Can you help me fix this?", ["screwdriver", "wrench", "marker"])
    assert it.ambiguous and set(it.candidates) == {"screwdriver", "wrench"}
    it = grounder.ground("Where's the comb? Pass it to me.", ["hairbrush", "toothbrush", "mug"])
    assert it.ambiguous and it.object is None  # a comb is not a hairbrush
