"""The tablet page over HTTP (FastAPI's TestClient and a real uvicorn server), and a whole
session run with `--forms web`: the rules of issue 13 and the events the forms leave in the log."""
from __future__ import annotations

import io
import re
import threading
import time

import httpx
import pytest
from fastapi.testclient import TestClient
from rich.console import Console

from _forms_study import make_study
from study.forms.app import MAX_BODY_BYTES, FormBoard, FormEntry, create_app
from study.forms.forms import FormError, block_form, consent_form, demographics_form, validate
from study.forms.participant import WebParticipant
from study.forms.steps import check_due, open_form, stored
from study.session.actors import DOES_NOT_FIT
from study.session.runner import SessionRunner, item_order
from study.session.state import replay
from study.session.terminal import TerminalExperimenter, TerminalParticipant
from study.store import EventLog, read_demographics, read_events
from test_session_terminal import CAT, SAFETY_ITEMS, TRUST_ITEMS, Script, handover, name  # noqa: F401 (fixture)


@pytest.fixture
def folder(tmp_path):
    return make_study(tmp_path)


def _open(folder, form, pid="P01", condition=""):
    """A form opened on the participant's real log, on a board; returns (client, entry, log)."""
    log = EventLog.open(folder.root, pid, repair=True)
    state = replay(log.events() if log.path.exists() else [])
    req = open_form(log, state, folder, pid, form, condition)
    board = FormBoard()
    entry = board.add(FormEntry(req.token, req.form, req.store))
    return TestClient(create_app(board)), entry, log, state


def _post(client, token, body: str, ctype="application/x-www-form-urlencoded"):
    return client.post(f"/f/{token}", content=body.encode(), headers={"Content-Type": ctype})


def _events(folder, pid="P01"):
    return read_events(folder.root / f"sub-{pid}" / "events.jsonl")


# ---------------------------------------------------------------------- checking (pure)
def test_validate_accepts_only_the_forms_own_fields_with_allowed_values(folder):
    trust, safety = folder.loaded.questionnaires
    form = block_form("P01", 1, [(trust, TRUST_ITEMS), (safety, SAFETY_ITEMS)])
    good = [("trust_competent", DOES_NOT_FIT), ("trust_reliable", "7"), ("safety_felt_safe", "1"),
            ("safety_controlled", "4")]
    c = validate(form, good)
    assert c.ok and c.values == {"trust_competent": DOES_NOT_FIT, "trust_reliable": 7, "safety_felt_safe": 1,
                                 "safety_controlled": 4}
    # safety_mini has no does-not-fit option; 8 and 0 are off the 1..7 scale; ' 5' and '5.0' are not integers
    for item, value in [("safety_felt_safe", DOES_NOT_FIT), ("trust_reliable", "8"), ("trust_reliable", "0"),
                        ("trust_reliable", " 5"), ("trust_reliable", "5.0"), ("trust_reliable", "")]:
        bad = [(k, value if k == item else v) for k, v in good]
        c = validate(form, bad)
        assert not c.ok and list(c.errors) == [item] and c.values == {}, (item, value)
        assert c.entered[item] == value  # what was sent comes back to the page
    c = validate(form, good[1:])
    assert c.errors == {"trust_competent": "an answer is required: choose one of 1 to 7 or 'does not fit'"}
    c = validate(form, good + [("trust_reliable", "6")])
    assert c.errors == {"trust_reliable": "answered 2 times: give one answer"}
    c = validate(form, good + [("age", "30")])
    assert not c.ok and c.general == ("this form has no field 'age'; nothing was stored",)


def test_demographic_and_consent_values(folder):
    p = folder.protocol
    form = demographics_form("P01", p.demographics)
    c = validate(form, [("age", "30"), ("handedness", "right"), ("notes", "")])
    assert c.ok and c.values == {"age": 30, "handedness": "right"}  # the optional text left out
    for pairs, field in [([("age", "17"), ("handedness", "right")], "age"),
                         ([("age", "thirty"), ("handedness", "right")], "age"),
                         ([("age", "30"), ("handedness", "Right")], "handedness"),  # the choice's text exactly
                         ([("age", "30"), ("handedness", "right"), ("notes", "a\x00b")], "notes")]:
        c = validate(form, pairs)
        assert list(c.errors) == [field], pairs
    assert validate(form, [("age", "99"), ("handedness", "left"), ("notes", " x ")]).values["notes"] == "x"
    cf = consent_form("P01", p.consent)
    assert [f.label for f in cf.fields] == list(p.consent.statements)
    assert validate(cf, [("statement_1", "yes"), ("statement_2", "no")]).values == {"statement_1": True,
                                                                                  "statement_2": False}
    assert "statement_2" in validate(cf, [("statement_1", "yes"), ("statement_2", "1")]).errors


def test_block_form_items_follow_the_logged_seeded_order_on_every_load(tmp_path):
    folder = make_study(tmp_path, shuffled=True)
    pid = "P02"
    _consent_given(folder, pid)
    _finish_block_trials(folder, pid, 1)
    client, entry, log, _ = _open(folder, "block-1", pid, "X")
    log.close()
    started = {e.data["questionnaire"]: e.data for e in _events(folder, pid) if e.type == "questionnaire_started"}
    for q in folder.loaded.questionnaires:
        expected, seed = item_order(pid, 1, q.name, [i.id for i in q.items], True)
        assert started[q.name]["item_order"] == expected and started[q.name]["seed"] == seed
    order = [i for q in folder.loaded.questionnaires for i in started[q.name]["item_order"]]
    pages = [client.get(f"/f/{entry.token}").text for _ in range(2)]
    for html in pages:
        assert re.findall(r'<fieldset class="item" id="q-([a-z_]+)"', html) == order
    assert "Part 1 of 2" in pages[0] and "Part 2 of 2" in pages[0] and "Does not fit" in pages[0]
    assert pages[0].count('value="does_not_fit"') == 2  # only trust_mini offers it, on each of its items


def _consent_given(folder, pid):
    client, entry, log, _ = _open(folder, "consent", pid)
    assert _post(client, entry.token, "statement_1=yes&statement_2=yes").status_code == 200
    log.close()


def _finish_block_trials(folder, pid, block):
    """Mark the block's trials ended in the log, as the runner would after their outcomes."""
    from study.design_io import read_design

    with EventLog.open(folder.root, pid) as log:
        for r in read_design(folder.root).schedule(pid):
            if r.block == block:
                where = {"block": r.block, "trial": r.trial, "attempt": 1}
                log.append("trial_started", {**where, "condition": r.condition, "target": r.target,
                                             "scene": list(r.scene), "slots": list(r.slots), "seed": 1,
                                             "rerun": False})
                log.append("trial_outcome", {**where, "status": "completed", "reason": None,
                                             "intent_correct": True, "success": True, "confirmed_by": "test"})


# ---------------------------------------------------------------------- the rules over HTTP
def test_unknown_token_404_refusals_422_keep_entries_then_store_once_and_409(folder):
    _consent_given(folder, "P01")
    _finish_block_trials(folder, "P01", 1)
    client, entry, log, state = _open(folder, "block-1", "P01", "FS")
    n0 = len(_events(folder))
    assert client.get("/f/not-a-token").status_code == 404
    assert client.post("/f/not-a-token", data={"trust_reliable": "5"}).status_code == 404
    # missing answer: 422, the page again with the message next to the item and the other entries kept
    r = _post(client, entry.token, "trust_competent=does_not_fit&trust_reliable=6&safety_felt_safe=2")
    assert r.status_code == 422
    assert re.search(r'id="q-safety_controlled"[^>]*>\s*<legend>[^<]*</legend>\s*<p class="error" '
                     r'id="err-safety_controlled">an answer is required', r.text)
    for item, value in [("trust_competent", "does_not_fit"), ("trust_reliable", "6"), ("safety_felt_safe", "2")]:
        assert re.search(rf'name="{item}" value="{value}" checked', r.text), item
    assert r.text.count(" checked") == 3
    # out of range, unknown field, bad encodings and methods: nothing stored
    full = "trust_competent=3&trust_reliable=6&safety_felt_safe=2&safety_controlled=5"
    assert _post(client, entry.token, full.replace("=5", "=9")).status_code == 422
    assert _post(client, entry.token, full + "&age=30").status_code == 422
    assert _post(client, entry.token, full, "multipart/form-data; boundary=x").status_code == 415
    assert _post(client, entry.token, full, "application/x-www-form-urlencoded; charset=latin-1").status_code == 415
    assert _post(client, entry.token, full + "&trust_x=%ff").status_code == 400
    assert _post(client, entry.token, "a=" + "x" * MAX_BODY_BYTES).status_code == 413
    assert client.put(f"/f/{entry.token}", content=full).status_code == 405
    assert len(_events(folder)) == n0 and not entry.stored
    # valid: stored before the response, then 409 and nothing more
    r = _post(client, entry.token, full)
    assert r.status_code == 200 and "your answers are saved" in r.text
    evs = _events(folder)
    answers = [(e.data["questionnaire"], e.data["answers"]) for e in evs[n0:]]
    assert answers == [("trust_mini", {"trust_competent": 3, "trust_reliable": 6}),
                       ("safety_mini", {"safety_felt_safe": 2, "safety_controlled": 5})]
    assert all(e.type == "questionnaire_answers" and e.data["condition"] == "FS" for e in evs[n0:])
    r = _post(client, entry.token, full.replace("=3", "=4"))
    assert r.status_code == 409 and "Already submitted" in r.text
    assert len(_events(folder)) == len(evs)
    assert client.get(f"/f/{entry.token}").status_code == 200
    log.close()
    assert stored(replay(evs), "block-1", folder.loaded.questionnaires)


def test_forms_are_served_only_when_due(folder):
    from study.design_io import read_design

    sched = read_design(folder.root).schedule("P01")
    with pytest.raises(FormError, match="has not given consent"):
        check_due(replay([]), "demographics", sched, "P01")
    _consent_given(folder, "P01")
    state = replay(_events(folder))
    check_due(state, "demographics", sched, "P01")
    with pytest.raises(FormError, match=r"block-1: 0 of the block's 1 trials have ended"):
        check_due(state, "block-1", sched, "P01")
    with pytest.raises(FormError, match="the design has no block 7"):
        check_due(state, "block-7", sched, "P01")
    with pytest.raises(FormError, match="expected consent, demographics or block-N"):
        check_due(state, "block-x", sched, "P01")


def test_declined_consent_ends_the_session_in_the_log(folder):
    client, entry, log, state = _open(folder, "consent")
    r = _post(client, entry.token, "statement_1=yes&statement_2=no")
    log.close()
    assert r.status_code == 200 and "not given consent" in r.text
    assert [e.type for e in _events(folder)] == ["form_opened", "consent", "withdrawal"]
    assert state.withdrawn == "consent declined"


# ---------------------------------------------------------------------- a whole session, web forms
class Tablet(threading.Thread):
    """The participant's tablet: posts each form that opens (first a refused one, then the valid one)."""

    def __init__(self, web: WebParticipant, answers, n_forms: int = 0):
        super().__init__(daemon=True)
        self.web, self.answers, self.statuses, self.stop = web, answers, [], threading.Event()
        self.n_forms, self.all_done = n_forms, threading.Event()  # set once n_forms forms were posted

    def run(self):
        done = set()
        with httpx.Client(timeout=10) as http:
            while not self.stop.is_set():
                entry = self.web.board.open_entry()
                if entry is None or entry.token in done or not self.web.base:
                    time.sleep(0.05)
                    continue
                url = f"{self.web.base}/f/{entry.token}"
                assert http.get(url).status_code == 200
                values = self.answers(entry.form)
                first = dict(list(values.items())[1:])  # one answer missing: refused
                self.statuses.append((entry.form.name, http.post(url, data=first).status_code))
                self.statuses.append((entry.form.name, http.post(url, data=values).status_code))
                self.statuses.append((entry.form.name, http.post(url, data=values).status_code))
                done.add(entry.token)
                if len(done) == self.n_forms:
                    self.all_done.set()


def tablet_answers(form):
    if form.name == "consent":
        return {"statement_1": "yes", "statement_2": "yes"}
    if form.name == "demographics":
        return {"age": "30", "handedness": "right"}
    return {f.name: ("does_not_fit" if f.name == "trust_competent" else "5") for f in form.fields}


def test_a_session_with_forms_on_the_tablet_logs_what_the_terminal_would(folder, handover):
    from study.design_io import read_design

    rows = read_design(folder.root).schedule("P01")
    out = Console(file=io.StringIO(), width=200)
    script = Script("", f"the {name(rows[0].target)} please", "", "", f"give me the {name(rows[1].target)}", "")
    web = WebParticipant(TerminalParticipant(console=out, input_fn=script, catalogue=CAT), qr=False,
                         show=lambda t: out.print(t, markup=False))
    tablet = Tablet(web, tablet_answers, n_forms=4)
    tablet.start()
    try:
        summary = SessionRunner(folder, "P01", handover, web,
                                TerminalExperimenter(console=out, input_fn=script, catalogue=CAT)).run()
        assert tablet.all_done.wait(10)  # its last post (the 409) comes after the session has gone on
    finally:
        tablet.stop.set()
        web.close()
    assert summary.status == "finished" and script.lines == []
    names = ["consent", "demographics", "block-1", "block-2"]
    assert tablet.statuses == [(n, s) for n in names for s in (422, 200, 409)]
    evs = _events(folder)
    assert [e.data["form"] for e in evs if e.type == "form_opened"] == names
    assert read_demographics(folder.root, "P01") == {"age": 30, "handedness": "right"}
    assert [e.data for e in evs if e.type == "consent"][0]["agreed"] is True
    answers = [(e.data["block"], e.data["questionnaire"], e.data["answers"]) for e in evs
               if e.type == "questionnaire_answers"]
    assert answers == [(b, q, {i: (DOES_NOT_FIT if i == "trust_competent" else 5) for i in items})
                       for b in (1, 2) for q, items in (("trust_mini", TRUST_ITEMS), ("safety_mini", SAFETY_ITEMS))]
    # each block's questionnaires open (item order logged) after its last trial and before block_finished
    types = [e.type for e in evs]
    for b in (1, 2):
        i_start = [k for k, e in enumerate(evs) if e.type == "questionnaire_started" and e.data["block"] == b]
        i_out = max(k for k, e in enumerate(evs) if e.type == "trial_outcome" and e.data["block"] == b)
        i_end = [k for k, e in enumerate(evs) if e.type == "block_finished" and e.data["block"] == b][0]
        assert len(i_start) == 2 and i_out < min(i_start) and max(i_start) < i_end
    assert types[-1] == "session_finished"
    # the same export as a terminal session
    from study.export import build_study_export

    export, _, _ = build_study_export(folder.root)
    items = export.tables["items"]
    got = items[items["participant"] == "P01"]
    assert len(got) == 8 and set(got["response"].dropna()) == {5}  # does-not-fit answers are missing
    shown = out.file.getvalue()
    assert "Consent: waiting for the participant on the tablet at http://127.0.0.1:" in shown


def test_the_consent_and_demographics_events_equal_the_terminals(tmp_path, handover):
    """Same answers at the terminal and on the tablet: the same event data and demographics file."""
    logs = {}
    for mode in ("terminal", "web"):
        folder = make_study(tmp_path / mode)
        out = Console(file=io.StringIO(), width=200)
        script = Script("yes", "yes", "30", "2", "") if mode == "terminal" else Script()
        term = TerminalParticipant(console=out, input_fn=script, catalogue=CAT)
        participant = term
        tablet = None
        if mode == "web":
            participant = WebParticipant(term, qr=False, show=lambda t: None)
            tablet = Tablet(participant, tablet_answers, n_forms=2)
            tablet.start()
        try:
            SessionRunner(folder, "P01", handover, participant,
                          TerminalExperimenter(console=out, input_fn=script, catalogue=CAT)).run()
        except EOFError:
            pass  # the script ends at the first placement: consent and demographics are done
        finally:
            if tablet:
                assert tablet.all_done.wait(10)
                tablet.stop.set()
                participant.close()
        evs = _events(folder)
        logs[mode] = ({e.type: e.data for e in evs if e.type in ("consent", "demographics")},
                      (folder.root / "demographics" / "sub-P01.json").read_bytes())
    assert logs["web"] == logs["terminal"]


def test_the_terminal_qr_code_is_the_forms_address():
    """The QR code drawn at the terminal, read back module by module, is segno's symbol of the URL."""
    import segno

    from study.forms.serve import print_qr

    url = "http://192.168.1.20:8765/f/k5L5R167eQanwiU7XFjKc-yC"
    out = []
    print_qr(url, out.append)
    light = {"█": (1, 1), "▀": (1, 0), "▄": (0, 1), " ": (0, 0)}  # (top, bottom) half of each character
    rows = []
    for line in out[0].splitlines():
        rows.append([1 - light[ch][0] for ch in line])
        rows.append([1 - light[ch][1] for ch in line])
    expected = [list(r) for r in segno.make(url, error="m").matrix_iter(border=2)]
    assert rows[:len(expected)] == expected
    assert len(rows) - len(expected) in (0, 1)  # an odd height leaves half a row of padding


@pytest.mark.parametrize("statement_2", ["no", "yes"])
def test_web_consent_declined_ends_the_session_and_demographics_set_the_hand(tmp_path, handover, statement_2):
    folder = make_study(tmp_path)
    out = Console(file=io.StringIO(), width=200)
    script = Script()  # the experimenter's keyboard ends at the first placement
    web = WebParticipant(TerminalParticipant(console=out, input_fn=script, catalogue=CAT), qr=False, show=lambda t: None)

    def answers(form):
        if form.name == "consent":
            return {"statement_1": "yes", "statement_2": statement_2}
        return {"age": "52", "handedness": "left"}

    tablet = Tablet(web, answers, n_forms=1 if statement_2 == "no" else 2)
    tablet.start()
    runner = SessionRunner(folder, "P01", handover, web, TerminalExperimenter(console=out, input_fn=script,
                                                                              catalogue=CAT))
    try:
        if statement_2 == "no":
            assert runner.run().status == "declined"
        else:
            with pytest.raises(EOFError):
                runner.run()
        assert tablet.all_done.wait(10)
    finally:
        tablet.stop.set()
        web.close()
    types = [e.type for e in _events(folder)]
    if statement_2 == "no":
        assert types[-3:] == ["form_opened", "consent", "withdrawal"] and "demographics" not in types
        assert web.receiving_hand == "right"
    else:
        assert types.count("demographics") == 1 and "withdrawal" not in types
        assert web.receiving_hand == "left"  # a request naming no hand goes to the dominant one


def test_a_block_form_after_a_terminal_start_asks_only_what_is_left(folder):
    """A questionnaire begun at the terminal (order logged, one item answered) continues on the page."""
    from study.session.record import record_answers, record_questionnaire_started

    _consent_given(folder, "P01")
    _finish_block_trials(folder, "P01", 1)
    with EventLog.open(folder.root, "P01") as log:
        state = replay(log.events())
        record_questionnaire_started(log, state, 1, "FS", "trust_mini", ["trust_reliable", "trust_competent"], 9)
        record_answers(log, state, 1, "FS", "trust_mini", {"trust_reliable": 2})
    client, entry, log, state = _open(folder, "block-1", "P01", "FS")
    assert [f.name for f in entry.form.fields] == ["trust_competent", *SAFETY_ITEMS]
    n0 = len(_events(folder))
    started = [e.data["questionnaire"] for e in _events(folder) if e.type == "questionnaire_started"]
    assert started == ["trust_mini", "safety_mini"]  # the logged order is kept, not drawn again
    r = _post(client, entry.token, "trust_competent=4&safety_felt_safe=5&safety_controlled=6")
    log.close()
    assert r.status_code == 200
    assert [e.data["answers"] for e in _events(folder)[n0:]] == [{"trust_competent": 4},
                                                                {"safety_felt_safe": 5, "safety_controlled": 6}]
    assert stored(replay(_events(folder)), "block-1", folder.loaded.questionnaires)
