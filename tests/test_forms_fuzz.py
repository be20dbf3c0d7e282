"""Fuzzing the tablet page over HTTP: random fields, values, encodings, content types, methods and
tokens against the real app, storing into a real participant log. Whatever arrives: no 5xx, nothing
stored unless an independent check of the request calls it valid, and every valid request stored."""
from __future__ import annotations

from urllib.parse import quote, urlencode

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from fastapi.testclient import TestClient

from _forms_study import make_study
from study.forms.app import FormBoard, FormEntry, create_app
from study.forms.steps import open_form
from study.session.state import replay
from study.store import EventLog, read_events
from test_forms import _consent_given, _finish_block_trials

SCALE = [str(v) for v in range(1, 8)]
DNF_ITEMS = {"trust_competent", "trust_reliable"}  # trust_mini has a does-not-fit option, safety_mini none
ITEMS = ["trust_competent", "trust_reliable", "safety_felt_safe", "safety_controlled"]
NAMES = ITEMS + ["age", "token", "trust_competent ", "TRUST_RELIABLE", "safety_felt_safe[]", "", "x" * 60]
VALUES = SCALE + ["does_not_fit", "", "0", "8", "-1", "07", "+5", " 5", "5 ", "5.0", "1e0", "seven", "DNF",
                  "does not fit", "٣", "５", "\x00", "9" * 30]
CTYPES = ["application/x-www-form-urlencoded", "application/x-www-form-urlencoded; charset=UTF-8",
          "application/x-www-form-urlencoded; charset=latin-1", "APPLICATION/X-WWW-FORM-URLENCODED",
          "multipart/form-data; boundary=zz", "application/json", "text/plain", None]
GOOD_CTYPES = set(CTYPES[:2]) | {CTYPES[3]}
pytestmark = pytest.mark.slow  # about 35 s


def oracle(pairs: list[tuple[str, str]]) -> dict | None:
    """The answers a block-1 submission must store, or None when it must store nothing (written apart from
    study.forms.forms.validate, from the questionnaire definitions of _forms_study)."""
    names = [n for n, _ in pairs]
    if sorted(names) != sorted(ITEMS):  # each item exactly once, nothing else
        return None
    out = {}
    for n, v in pairs:
        if v in SCALE:
            out[n] = int(v)
        elif v == "does_not_fit" and n in DNF_ITEMS:
            out[n] = v
        else:
            return None
    return out


pair = st.tuples(st.sampled_from(NAMES) | st.text(max_size=12), st.sampled_from(VALUES) | st.text(max_size=8))


@st.composite
def submissions(draw):
    """Pairs near a valid answer set (one or two changes, or none), or anything."""
    if draw(st.booleans()):
        pairs = [(i, draw(st.sampled_from(SCALE + (["does_not_fit"] if i in DNF_ITEMS else [])))) for i in ITEMS]
        for _ in range(draw(st.integers(0, 2))):
            k = draw(st.integers(0, len(pairs)))
            action = draw(st.sampled_from(["drop", "value", "dup", "add"]))
            if action == "drop" and pairs:
                pairs.pop(k % len(pairs))
            elif action == "value" and pairs:
                pairs[k % len(pairs)] = (pairs[k % len(pairs)][0], draw(st.sampled_from(VALUES)))
            elif action == "dup" and pairs:
                pairs.append(pairs[k % len(pairs)])
            else:
                pairs.insert(k, draw(pair))
        return draw(st.permutations(pairs))
    return draw(st.lists(pair, max_size=8))


@st.composite
def requests(draw):
    pairs = draw(submissions())
    encoding = draw(st.sampled_from(["utf-8", "utf-8", "utf-8", "latin-1", "raw", "json", "percent-junk"]))
    if encoding in ("utf-8", "latin-1"):
        try:
            body = urlencode(pairs, encoding=encoding).encode("ascii")
        except UnicodeEncodeError:
            body = urlencode(pairs).encode("ascii")
            encoding = "utf-8"
    elif encoding == "json":
        body = repr(dict(pairs)).encode("utf-8", "surrogatepass")
    elif encoding == "percent-junk":
        junk = draw(st.sampled_from(["%", "%f", "%ff", "%c3", "&&=", ""]))
        body = ("&".join(f"{quote(n)}={v}" for n, v in pairs) + junk).encode("utf-8", "surrogatepass")
    else:
        body = draw(st.binary(max_size=200))
    method = draw(st.sampled_from(["POST"] * 6 + ["GET", "PUT", "DELETE", "PATCH", "HEAD", "OPTIONS"]))
    token = draw(st.sampled_from(["ok"] * 8 + ["bad", "", "ok/../x", "%00"]))
    ctype = draw(st.sampled_from(CTYPES))
    return method, token, ctype, body, pairs, encoding


def test_random_requests_never_store_an_invalid_answer_and_never_fail(tmp_path):
    folder = make_study(tmp_path)
    _consent_given(folder, "P01")
    _finish_block_trials(folder, "P01", 1)
    log = EventLog.open(folder.root, "P01")
    state = replay(log.events())
    req = open_form(log, state, folder, "P01", "block-1", "FS")
    n_before = log.next_seq
    sent = {"requests": 0, "stored": 0, "expected": []}

    @settings(max_examples=650, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
    @given(st.lists(requests(), min_size=1, max_size=3))
    def check(batch):
        board = FormBoard()
        entry = board.add(FormEntry(req.token, req.form, req.store))
        client = TestClient(create_app(board))
        stored_before = False
        for method, token, ctype, body, pairs, encoding in batch:
            t = req.token if token == "ok" else token
            headers = {"Content-Type": ctype} if ctype else {}
            seq = log.next_seq
            r = client.request(method, f"/f/{t}", content=body if method not in ("GET", "HEAD") else None,
                               headers=headers)
            sent["requests"] += 1
            assert r.status_code < 500, (r.status_code, method, body)
            grew = log.next_seq > seq
            expected = oracle(pairs)
            well_formed = (method == "POST" and token == "ok" and ctype in GOOD_CTYPES
                           and encoding in ("utf-8", "latin-1") and not stored_before)
            if well_formed and encoding == "latin-1" and any(not (n + v).isascii() for n, v in pairs):
                well_formed = False  # latin-1 percent-escapes are not UTF-8: refused as unreadable
            if grew:
                assert well_formed and expected is not None, (method, token, ctype, body)
                assert r.status_code == 200
                sent["stored"] += 1
                sent["expected"].append(expected)
                stored_before = True
            elif well_formed and expected is not None:
                raise AssertionError(f"a valid submission was not stored: {r.status_code} {pairs}")
            else:
                ok_codes = {200} if method in ("GET", "HEAD") and token == "ok" else set()
                assert r.status_code in ok_codes | {400, 404, 405, 409, 413, 415, 422}, (r.status_code, method)
        assert entry.stored == stored_before

    try:
        check()
    finally:
        log.close()
    print(f"fuzz: {sent['requests']} requests, {sent['stored']} stored")
    assert sent["requests"] >= 1000, sent["requests"]
    assert sent["stored"] >= 20  # the valid neighbourhood was reached, not only refusals
    # every stored answer in the log is one the oracle allowed, in the order it was sent
    evs = read_events(folder.root / "sub-P01" / "events.jsonl")[n_before:]
    assert all(e.type == "questionnaire_answers" for e in evs)
    got = []
    for k in range(0, len(evs), 2):
        got.append({**evs[k].data["answers"], **evs[k + 1].data["answers"]})
    assert got == sent["expected"]
