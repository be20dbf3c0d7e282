"""The labelled request set behind the intent figures is well-formed against the catalogue."""
import json
import sys
from collections import Counter
from pathlib import Path

import pytest

from pipeline.objects import load_catalogue

REQUESTS = Path(__file__).resolve().parents[1] / "benchmarks" / "intent_requests.jsonl"
sys.path.insert(0, str(REQUESTS.parent))
from intent_provenance import check_repeat_flags, new_requests  # noqa: E402
KINDS = {"name", "synonym", "use", "indirect", "ambiguous"}


@pytest.fixture(scope="module")
def rows():
    return [json.loads(line) for line in REQUESTS.read_text().splitlines() if line.strip()]


def test_ids_are_unique_and_every_row_is_labelled_against_the_catalogue(rows):
    cat = load_catalogue(check_meshes=False)
    assert len({r["id"] for r in rows}) == len(rows)
    for r in rows:
        where = f"{REQUESTS.name} id {r['id']}"
        assert r["kind"] in KINDS, where
        assert len(r["scene"]) == 3 and len(set(r["scene"])) == 3, where
        assert all(o in cat for o in r["scene"]), where
        assert r.get("hand") in (None, "left", "right"), where
        # a hand label only where the participant says it (heldout16 had seven slips)
        if r.get("hand") is not None:
            assert r["hand"] in r["utterance"].lower(), where
        if r["ambiguous"]:
            assert r["object"] is None and r["human_region"] is None, where
            cands = r.get("candidates", [])
            assert set(cands) <= set(r["scene"]) and len(cands) != 1, where
        else:
            assert r["object"] in r["scene"], where
            assert r["human_region"] in cat[r["object"]].parts, where


def test_the_blind_sets_are_the_size_the_figures_are_reported_on(rows):
    per = Counter((r.get("split") or "main", r["ambiguous"]) for r in rows)
    for split, (unambiguous, ambiguous) in {"heldout7": (120, 40), "heldout8": (120, 40), "heldout9": (150, 50),
                                            "heldout14": (150, 50), "heldout16": (150, 50),
                                            "heldout17": (150, 50), "heldout18": (150, 50),
                                            "heldout19": (150, 50), "heldout20": (150, 50),
                                            "heldout21": (150, 50), "heldout22": (150, 50),
                                            "heldout23": (150, 50), "heldout24": (150, 50),
                                            "heldout25": (150, 50), "heldout26": (150, 50),
                                            "heldout27": (120, 30), "heldout28": (120, 30),
                                            "heldout29": (120, 30), "heldout30": (120, 30)}.items():
        assert (per[(split, False)], per[(split, True)]) == (unambiguous, ambiguous), split


def test_no_set_counts_a_request_of_an_earlier_set(rows):
    """Repeats (same text after normalising case, punctuation and spacing) carry `repeat_of` and are not counted."""
    check_repeat_flags(rows, REQUESTS.name)
    counted = {(r.get("split") or "main"): 0 for r in rows}
    for r in new_requests(rows):
        counted[r.get("split") or "main"] += 1
    # the figures of heldout23-26 are on these counts (docs/intent.md)
    assert [counted[s] for s in ("heldout23", "heldout24", "heldout25", "heldout26")] == [129, 166, 128, 141]
