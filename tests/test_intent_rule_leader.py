"""Rule leader: the best-scoring object, always."""
import pytest
from _intent_rules import Scores, evidence, rule

from pipeline.intent.grounding import EmbeddedConfig
from pipeline.intent.lexicon import lexicon_for
from pipeline.intent.rules import RULE_NAMES, build_rules, run_rules


def test_takes_the_leader_with_its_softmax_confidence():
    d = rule("leader").decide(evidence("cut paper", ["scissors", "knife"]), Scores.fixed({"scissors": 0.8, "knife": 0.5}))
    # softmax at temperature 0.05 over (0.8, 0.5): 1 / (1 + exp(-6))
    assert d.object == "scissors" and d.confidence == pytest.approx(1 / (1 + 2.718281828459045 ** -6))


def test_the_table_records_who_decided_and_what_was_passed():
    rules = build_rules(lexicon_for(), EmbeddedConfig())
    d, passed = run_rules(rules, evidence("cut paper", ["scissors", "knife"]), Scores.fixed({"scissors": 0.8, "knife": 0.5}))
    assert d.rule == "leader" and passed == RULE_NAMES[:-1]


def test_switching_a_rule_off_lets_the_next_decide_and_leader_stays():
    ev = evidence("I want to cook", ["pan", "spatula", "mug"])
    sc = Scores.fixed({"pan": 0.9, "spatula": 0.3, "mug": 0.1})
    assert run_rules(build_rules(lexicon_for(), EmbeddedConfig()), ev, sc)[0].rule == "bare_activity"
    rules = build_rules(lexicon_for(), EmbeddedConfig(), off=("bare_activity", "leader"))
    assert [r.name for r in rules][-1] == "leader"
    assert run_rules(rules, ev, sc)[0].rule == "leader"


def test_an_unknown_rule_name_is_refused_with_the_names():
    with pytest.raises(ValueError, match=r"rules_off: unknown rule\(s\) no_such_rule; rules: nothing_open"):
        build_rules(lexicon_for(), EmbeddedConfig(), off=("no_such_rule",))
