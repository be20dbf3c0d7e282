"""Request cleaning, phrase bank and n-gram model: pure text, no model."""
import math
import re
from collections import defaultdict

import pytest

from pipeline.intent.arpa import build_arpa
from pipeline.intent.lexicon import lexicon_for
from pipeline.intent.phrasebank import PhraseBank
from pipeline.intent.text import clean_request, normalise


@pytest.mark.parametrize(
    "said, positive, negative",
    [
        ("not the knife, the scissors", "the scissors", ("the knife",)),
        ("no, not the screwdriver, the drill", "the drill", ("the screwdriver",)),
        ("the wrench, not the pliers", "the wrench", ("the pliers",)),
        ("the hammer, no wait, the wrench", "the wrench", ("the hammer",)),
        ("I don't want the mug, give me the bottle", "give me the bottle", ("the mug",)),
        ("not the hammer or the pliers, the other one", "the other one", ("the hammer or the pliers",)),
        ("the drink thing that isn't the bottle", "the drink thing", ("the bottle",)),
        ("leave the drill, I'll have one of the others", "i'll have one of the others", ("the drill",)),
        ("I want to leave the room", "i want to leave the room", ()),
        ("I don't want to use the drill, I'll turn it by hand", "i'll turn it by hand", ("to use the drill",)),
    ],
)
def test_negation_and_self_correction_split_wanted_from_ruled_out(said, positive, negative):
    r = clean_request(said)
    assert r.positive == positive
    assert r.negative == negative


@pytest.mark.parametrize(
    "said, positive",
    [
        ("um give me the the drill", "give me the drill"),
        ("uh can I have the, uh, the mug", "can i have the mug"),
        ("hmm could you pass me the like the flashlight", "could you pass me the flashlight"),
        ("er I I need to cut some bread", "i need to cut some bread"),
    ],
)
def test_disfluencies_are_removed(said, positive):
    r = clean_request(said)
    assert r.positive == positive
    assert r.disfluent


def test_like_as_a_verb_is_kept():
    assert clean_request("I'd like the screwdriver").positive == "i'd like the screwdriver"


@pytest.mark.parametrize(
    "said, hand, positive",
    [
        ("pass the mug to my left hand", "left", "pass the mug"),
        ("give me the hammer in my right hand", "right", "give me the hammer"),
        ("I'm left-handed, can I have the scissors", "left", "can i have the scissors"),
        ("hand me the knife, I'll take it with my left", "left", "hand me the knife"),
        ("I want to play right now", None, "i want to play right now"),
    ],
)
def test_receiving_hand(said, hand, positive):
    r = clean_request(said)
    assert r.hand == hand
    assert r.positive == positive


def test_normalise_splits_hyphens_and_keeps_contractions():
    assert normalise("Give me the felt-tip pen!") == "give me the felt tip pen"
    assert normalise("the chef's knife, please") == "the chef's knife , please"


def test_arpa_distributions_sum_to_one():
    """Every context's conditional distribution over the vocabulary sums to one (backoff applied)."""
    sents = ["give me the drill", "give me the mug", "pass me the mug", "i want to cut paper"]
    text = build_arpa(sents, order=3)
    grams: dict[int, dict[tuple, tuple[float, float]]] = defaultdict(dict)
    order = None
    for line in text.splitlines():
        m = re.match(r"\\(\d)-grams:", line)
        if m:
            order = int(m.group(1))
            continue
        parts = line.split("\t")
        if order and len(parts) >= 2:
            bo = float(parts[2]) if len(parts) > 2 else 0.0
            grams[order][tuple(parts[1].split())] = (10 ** float(parts[0]), 10 ** bo)
    vocab = [g[0] for g in grams[1] if g[0] != "<s>"]

    def p(g):
        n = len(g)
        if g in grams[n]:
            return grams[n][g][0]
        ctx = g[:-1]
        bo = grams[n - 1][ctx][1] if ctx in grams[n - 1] else 1.0
        return bo * p(g[1:])

    for ctx in [("<s>",), ("me",), ("give", "me"), ("the",), ("to", "cut"), ("mug",)]:
        assert math.isclose(sum(p((*ctx, w)) for w in vocab), 1.0, rel_tol=1e-6), ctx


def test_phrase_bank_grammar_accepts_requests_and_rejects_fragments():
    bank = PhraseBank.from_lexicon(lexicon_for())
    assert bank.matches("pass me the mug to my left hand")
    assert bank.matches("i want to cut paper")
    assert bank.matches("give me the drill please")
    assert not bank.matches("i want")
    assert not bank.matches("give me the")
    g = bank.jsgf("request")
    assert g.startswith("#JSGF V1.0;") and "public <request>" in g
    # every catalogue name is in the grammar
    for names in lexicon_for().names.values():
        for n in names:
            assert n in g


@pytest.mark.parametrize(
    "heard, positive, negative",
    [
        # recognisers write no commas
        ("no not the screwdriver the drill", "the drill", ("the screwdriver",)),
        ("not the kitchen knife the scissors", "the scissors", ("the kitchen knife",)),
        ("the knife no the scissors", "the scissors", ("the knife",)),
        ("the hammer no wait the wrench", "the wrench", ("the hammer",)),
        ("no the drill", "the drill", ()),
    ],
)
def test_unpunctuated_transcripts(heard, positive, negative):
    r = clean_request(heard)
    assert (r.positive, r.negative) == (positive, negative)


def test_a_negated_description_keeps_its_own_noun_phrase():
    c = clean_request("not the one with the cap, the other one")
    assert c.positive == "the other one" and c.negative == ("the one with the cap",)


def test_contractions_without_apostrophes_as_a_recogniser_writes_them():
    c = clean_request("i dont want the knife i need the scissors")
    assert c.negative == ("the knife",) and c.positive == "i need the scissors"
    assert normalise("ill hold the handle") == "i'll hold the handle"
    assert normalise("i feel ill") == "i feel ill"  # not before a verb: the adjective


def test_a_repeated_group_of_words_is_a_restart():
    c = clean_request("not the um not the wrench the hammer")
    assert c.positive == "the hammer" and c.negative == ("the wrench",)


def test_a_thing_rejected_after_its_name_is_ruled_out():
    c = clean_request("wrench please the pliers wont do")
    assert c.negative == ("the pliers",) and "pliers" not in c.positive
    c = clean_request("that knife is too blunt, the scissors")
    assert c.negative == ("that knife",) and c.positive == "the scissors"


def test_the_hand_it_goes_into_wins_over_a_busy_one():
    assert clean_request("Put the flashlight in my right hand, I'm holding the bolt with the left.").hand == "right"
    assert clean_request("The drill into my left hand, please. My right's not been strong since the stroke.").hand == "left"
    assert clean_request("left hand, the one in my right is full").hand == "left"  # else the first said


@pytest.mark.parametrize(
    "said, hand",
    [
        # the hand that is holding something is not the one the thing goes into
        ("I'm holding the nail with my left, give me something to whack it in with, right hand.", "right"),
        ("Pliers, please, left hand, I'm holding the lamp flex in my right", "left"),
        ("I'm holding the nail with my left, give me something to whack it in with", "right"),
        ("I've got the pan in my left, spatula please", "right"),
        ("in my right hand, I'm holding the bolt with the left", "right"),
        ("the mug to my left hand", "left"),
    ],
)
def test_a_hand_already_holding_something_is_not_the_receiving_hand(said, hand):
    assert clean_request(said).hand == hand
