"""Rule unverifiable_description: size, colour or material only."""
import pytest
from _intent_rules import Scores, evidence, rule


@pytest.mark.parametrize("said", ["the plastic one", "the red one", "something heavy"])
def test_asks(said):
    ev = evidence(said, ["knife", "hammer", "pan"])
    d = rule("unverifiable_description").decide(ev, Scores.fixed({"knife": 0.9, "hammer": 0.1, "pan": 0.1}))
    assert d.ambiguous and "does not single out" in d.reason


def test_passes_on_a_use():
    ev = evidence("I need to hammer a nail", ["knife", "hammer", "pan"])
    assert rule("unverifiable_description").decide(ev, Scores.fixed({"hammer": 0.9})) is None
