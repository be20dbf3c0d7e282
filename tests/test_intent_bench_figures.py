"""The intent benchmark's figures: Wilson intervals and the needless-question / wrong-answer split."""
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import bench_intent  # noqa: E402


@pytest.mark.parametrize("k, n", [(233, 255), (0, 100), (5, 5), (1, 3), (29, 38)])
def test_wilson_interval_matches_statsmodels(k, n):
    from statsmodels.stats.proportion import proportion_confint

    lo, hi = proportion_confint(k, n, alpha=0.05, method="wilson")
    assert bench_intent.wilson(k, n) == (pytest.approx(lo, abs=1e-9), pytest.approx(hi, abs=1e-9))


def _it(obj, region="handles", ambiguous=False):
    return SimpleNamespace(object=obj, human_region=region, hand="right", ambiguous=ambiguous,
                           needs_clarification=ambiguous or obj is None)


def test_needless_questions_and_wrong_answers_are_counted_apart():
    rows = [{"ambiguous": False, "object": "scissors", "human_region": "handles", "kind": "use"}] * 4 + [
        {"ambiguous": True, "kind": "use"}]
    results = [_it("scissors"), _it("scissors", ambiguous=True), _it("knife", "handle"), _it(None), _it("mug")]
    iv = bench_intent.summarise(rows, results)["intervals"]
    assert (iv["correct"]["k"], iv["needless_questions"]["k"], iv["wrong_answers"]["k"]) == (1, 2, 1)
    assert iv["correct"]["n"] == 4 and iv["ambiguous_flagged"] == {
        "k": 0, "n": 1, "share": 0.0, "wilson95": list(bench_intent.wilson(0, 1))}
