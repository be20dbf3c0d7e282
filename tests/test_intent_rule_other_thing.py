"""Rule other_thing: a thing outside the catalogue is asked for."""
from _intent_rules import Scores, evidence, rule


def test_a_pencil_is_not_the_marker():
    ev = evidence("can I have a pencil", ["marker", "mug", "knife"])
    d = rule("other_thing").decide(ev, Scores.fixed({"marker": 0.7, "mug": 0.1, "knife": 0.1}))
    assert d.object is None and "pencil" in d.reason


def test_passes_on_a_catalogue_use():
    ev = evidence("I want to write a note", ["marker", "mug", "knife"])
    assert rule("other_thing").decide(ev, Scores.fixed({"marker": 0.7})) is None


def test_a_listed_thing_with_a_clause_after_it_still_asks():
    ev = evidence("pass me the tin opener, I'm doing beans on toast", ["knife", "scissors", "pan"])
    d = rule("other_thing").decide(ev, Scores.fixed({"pan": 0.6, "knife": 0.4, "scissors": 0.2}))
    assert (d.object, d.ambiguous, d.candidates) == (None, True, ()) and "tin opener" in d.reason


def test_an_unknown_word_is_a_name_only_when_it_alone_fits_one_objects_names_clearly():
    ev = evidence("chuck me the snips", ["scissors", "mug", "marker"])
    assert ev.description.unknown
    fits = Scores.fixed({"scissors": 0.5, "mug": 0.2, "marker": 0.2}, name_fit={"scissors": 0.86, "mug": 0.3, "marker": 0.36})
    d = rule("other_thing").decide(ev, fits)
    assert (d.object, d.ambiguous) == ("scissors", False)
    weak = Scores.fixed({"scissors": 0.5}, name_fit={"scissors": 0.62, "mug": 0.3, "marker": 0.36})  # below 0.7
    assert rule("other_thing").decide(ev, weak).object is None
    close = Scores.fixed({"scissors": 0.5}, name_fit={"scissors": 0.8, "mug": 0.3, "marker": 0.75})  # not clear
    assert rule("other_thing").decide(ev, close).object is None
