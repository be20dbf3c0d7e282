"""The terminal session: scripted keyboard lines through a real SessionRunner on a study folder.

Each test types what an experimenter would type (invalid answers included) and reads
back the participant's log with `study.store.read_events`: only valid answers are
logged, repeats keep the first attempt, pauses and withdrawals are events, a withdrawn
or declined session changes nothing on resume.
"""
from __future__ import annotations

import hashlib
import io
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console

from analysis.scoring import load_questionnaires
from pipeline.backends import SimExecutor, SimulatedReceiverSource, object_intent
from pipeline.errors import HardwareError
from pipeline.handover import Handover
from pipeline.intent.endpoint import StreamEndpointer
from pipeline.intent.records import Utterance
from pipeline.intent.wav import read_wav
from pipeline.lab import load_lab
from pipeline.objects import load_catalogue
from protocols import protocol_path
from study.design import make_design
from study.design_io import read_design, write_design
from study.folder import init_study
from study.protocol import DemographicField
from study.session.actors import DOES_NOT_FIT
from study.session.runner import SessionRunner
from study.session.terminal import (
    SKIPPED,
    AnswerError,
    TerminalClosed,
    TerminalExperimenter,
    TerminalParticipant,
    parse_demographic,
    parse_rating,
    reflow,
    scale_legend,
)
from study.store import read_demographics, read_events

CAT = load_catalogue()
LAB = load_lab()
AUDIO = Path(__file__).parent / "fixtures" / "audio"

STUDY_YAML = f"""
schema: handover.study.v1
name: terminal-test
conditions:
  - {{name: FS, region_awareness: true, collision_avoidance: true}}
  - {{name: A3, region_awareness: false, collision_avoidance: false}}
trials_per_condition: 1
objects: [hammer, mug, bottle, knife]
objects_per_scene: 3
slots: [left, centre, right]
lab: {protocol_path("lab.yaml")}
confusable_pairs: [[mug, bottle]]
questionnaires:
  after_each_block: [trust_mini, safety_mini]
  item_order: fixed
consent:
  text: "A robot hands you objects [test protocol]."
  statements: [I have read the information., I agree to take part.]
demographics:
  - {{id: age, label: Age in years, type: integer, min: 18, max: 99}}
  - {{id: handedness, label: Dominant hand, type: choice, choices: [left, right, ambidextrous]}}
  - {{id: notes, label: Anything else, type: text, required: false}}
analysis:
  plan: plan.yaml
"""
PLAN_YAML = """
name: terminal-test
scale: {min: 1, max: 7}
conditions: [FS, A3]
reference: FS
measures:
  trust: {label: Trust}
  safety: {label: Safety}
hypotheses:
  - {id: H1, label: Trust and safety, statement: FS is rated higher., measures: [trust, safety], contrasts: [[FS, A3]]}
"""
TRUST_YAML = """
name: trust_mini
label: Trust (two words)
instructions: How well does each word describe the robot?
scale: {min: 1, max: 7}
anchors: {1: Not at all, 7: Very}
does_not_fit: {label: Does not fit, codes: [does not fit, dnf]}
items:
  - {id: trust_competent, text: Competent, measure: trust}
  - {id: trust_reliable, text: Reliable, measure: trust}
"""
SAFETY_YAML = """
name: safety_mini
label: Safety (two statements)
instructions: How much do you agree with each statement?
scale: {min: 1, max: 7}
anchors: {1: Strongly disagree, 7: Strongly agree}
items:
  - {id: safety_felt_safe, text: I felt safe., measure: safety}
  - {id: safety_controlled, text: The motion felt controlled., measure: safety}
"""
TRUST_ITEMS = ["trust_competent", "trust_reliable"]
SAFETY_ITEMS = ["safety_felt_safe", "safety_controlled"]


class NamedObject:
    """Test double of the intent model: a request naming one object on the table is that object;
    anything else is ambiguous between the scene's objects. Audio goes through a real recogniser."""

    def __init__(self, asr=None):
        self.asr = asr

    def understand(self, request, scene, default_hand):
        transcript = None
        if isinstance(request, Utterance):
            from pipeline.intent.endpoint import trim

            transcript = self.asr.transcribe(trim(request), scene=tuple(scene))
            request = transcript.text
        text = request.lower()
        named = [o for o in scene if CAT[o].name.lower() in text]
        intent = object_intent(CAT[(named or list(scene))[0]], default_hand)
        intent = replace(intent, utterance=request, scene=tuple(scene), transcript=transcript)
        if len(named) == 1:
            return intent
        return replace(intent, ambiguous=True, candidates=tuple(scene), confidence=0.3, reason="no object named")


class Script:
    """The keyboard: scripted lines, one per prompt; the prompts are kept; Ctrl-D when it runs out."""

    def __init__(self, *lines: str):
        self.lines, self.prompts = list(lines), []

    def __call__(self, prompt: str) -> str:
        self.prompts.append(prompt)
        if not self.lines:
            raise EOFError
        return self.lines.pop(0)


@pytest.fixture(scope="module")
def handover():
    return Handover(LAB, NamedObject(), SimulatedReceiverSource(LAB.table.height_m, seed=1), SimExecutor(), CAT)


def make_study(tmp_path: Path, *, shuffled: bool = False):
    """The folder (`study.folder.StudyFolder`) of a 4-participant design of this protocol;
    `shuffled`: item order shuffled (the tablet-page tests use it too)."""
    proto = tmp_path / "proto"
    (proto / "questionnaires").mkdir(parents=True)
    text = STUDY_YAML.replace("item_order: fixed", "item_order: shuffled") if shuffled else STUDY_YAML
    (proto / "study.yaml").write_text(text)
    (proto / "plan.yaml").write_text(PLAN_YAML)
    (proto / "questionnaires" / "trust_mini.yaml").write_text(TRUST_YAML)
    (proto / "questionnaires" / "safety_mini.yaml").write_text(SAFETY_YAML)
    folder = init_study(tmp_path / "study", proto / "study.yaml")
    write_design(folder.root, make_design(folder.loaded.design_spec(), 4, seed=3), folder.protocol_sha256, "test")
    return folder


@pytest.fixture
def study(tmp_path):
    return make_study(tmp_path)


def schedule(folder, pid="P01"):
    return read_design(folder.root).schedule(pid)


def name(object_id: str) -> str:
    return CAT[object_id].name.lower()


def screen() -> Console:
    return Console(file=io.StringIO(), width=200)


def run(folder, handover, script, *, participant=None, pid="P01", out=None):
    out = out or screen()
    participant = participant or TerminalParticipant(console=out, input_fn=script, catalogue=CAT)
    experimenter = TerminalExperimenter(console=out, input_fn=script, catalogue=CAT)
    runner = SessionRunner(folder, pid, handover, participant, experimenter)
    try:
        summary = runner.run()
    finally:
        output = out.file.getvalue()
    return summary, output


def events(folder, pid="P01"):
    return read_events(folder.root / f"sub-{pid}" / "events.jsonl")


def of_type(evs, t):
    return [e.data for e in evs if e.type == t]


START = ["yes", "yes", "30", "2", ""]  # consent, age, handedness, notes skipped
RATE_ALL = ["5", "6", "3", "4"]  # the two questionnaires of one block, four items


def test_a_whole_session_logs_only_the_valid_answers(study, handover):
    rows = schedule(study)
    assert [r.block for r in rows] == [1, 2]
    script = Script(
        "maybe", "y", "yes",  # consent: an unclear answer is asked again
        "abc", "17", "30",  # age: not a number, below the minimum, then valid
        "4", "Right",  # handedness: no such number, then the choice's name
        "",  # notes: optional, skipped
        "x", "",  # placement: an unknown key, then placed
        "", f"the {name(rows[0].target)} please",  # an empty request is asked again
        "",  # outcome confirmed as measured
        "", "8", "b", "n",  # trust 1: missing, off the scale, going back refused, does not fit
        "6",  # trust 2
        "n", "3",  # safety 1: this questionnaire has no does-not-fit option
        "7",  # safety 2
        "", f"give me the {name(rows[1].target)}", "", *RATE_ALL,  # block 2
    )
    summary, out = run(study, handover, script)
    assert summary.status == "finished" and summary.trials_run == 2
    assert script.lines == []
    evs = events(study)
    assert [e.type for e in evs][-1] == "session_finished"

    # the reasons were shown, the invalid answers were not logged
    for reason in ["answer yes or no", "age: enter a whole number from 18 to 99",
                   "handedness: enter a number from 1 to 3", "'x': press Enter when the objects are placed",
                   "request: required", "no answer: enter a whole number from 1 to 7 (or n = does not fit)",
                   "8 is not on the scale: enter a whole number from 1 to 7 (or n = does not fit)",
                   "each answer is saved as it is given",
                   "'n' is not an answer: enter a whole number from 1 to 7"]:
        assert reason in out, reason
    assert read_demographics(study.root, "P01") == {"age": 30, "handedness": "right"}
    assert of_type(evs, "demographics")[0]["fields"] == ["age", "handedness"]
    assert [d["text"] for d in of_type(evs, "request_heard")] == [
        f"the {name(rows[0].target)} please", f"give me the {name(rows[1].target)}"]
    answers = [(d["block"], d["questionnaire"], d["answers"]) for d in of_type(evs, "questionnaire_answers")]
    assert answers == [
        (1, "trust_mini", {"trust_competent": DOES_NOT_FIT}), (1, "trust_mini", {"trust_reliable": 6}),
        (1, "safety_mini", {"safety_felt_safe": 3}), (1, "safety_mini", {"safety_controlled": 7}),
        (2, "trust_mini", {"trust_competent": 5}), (2, "trust_mini", {"trust_reliable": 6}),
        (2, "safety_mini", {"safety_felt_safe": 3}), (2, "safety_mini", {"safety_controlled": 4}),
    ]
    # confirmed as measured: the status follows the pipeline's success, the reason its failure
    results = of_type(evs, "trial_result")
    for res, outcome in zip(results, of_type(evs, "trial_outcome")):
        assert outcome["status"] == ("completed" if res["result"]["success"] else "failed")
        assert outcome["reason"] == (None if res["result"]["success"] else res["result"]["failure"])
        assert outcome["confirmed_by"] == "experimenter" and outcome["intent_correct"]
    # the scale legend names "does not fit" only where the questionnaire has it; instructions once per block
    legends = [line for line in out.splitlines() if "Strongly disagree" in line or "Not at all" in line]
    assert any("1 = Not at all ... 7 = Very; n = does not fit" in line for line in legends)
    assert all("does not fit" not in line for line in legends if "Strongly disagree" in line)
    assert out.count("How well does each word describe the robot?") == 2
    assert "[test protocol]" in out  # protocol text printed as written, not read as markup
    for r in rows:  # the placement table names the objects and their slots
        assert all(CAT[o].name in out for o in r.scene)


def test_a_repeat_keeps_the_first_attempt_and_a_failed_mark_keeps_its_reason(study, handover):
    rows = schedule(study)
    req = f"the {name(rows[0].target)}"
    script = Script(*START, "", req,
                    "r", "", "participant looked away", "",  # repeat: the reason is required; objects back
                    req, "f", "", "the object slipped")  # attempt 2 marked failed; then input ends
    out = screen()
    with pytest.raises(TerminalClosed):
        run(study, handover, script, out=out)
    assert out.file.getvalue().count("reason: required; type it") == 2
    assert "Put the objects back in their slots; Enter when ready:" in script.prompts
    evs = events(study)
    outcomes = of_type(evs, "trial_outcome")
    assert [(o["attempt"], o["status"], o["reason"]) for o in outcomes] == [
        (1, "repeated", "participant looked away"), (2, "failed", "the object slipped")]
    assert [d["attempt"] for d in of_type(evs, "trial_result")] == [1, 2]
    assert [d["attempt"] for d in of_type(evs, "trial_started")] == [1, 2]
    assert len(of_type(evs, "scene_placed")) == 1

    # resumed: the questionnaire, then the participant withdraws at the next placement
    before = of_type(evs, "trial_outcome")
    script = Script(*RATE_ALL, "w", "no", "w", "yes")
    summary, out = run(study, handover, script)
    assert summary.status == "withdrawn" and summary.resumed and script.lines == []
    evs = events(study)
    assert of_type(evs, "trial_outcome") == before
    assert of_type(evs, "withdrawal") == [{"reason": "participant withdrew",
                                           "at": f"block 2 ({rows[1].condition}), trial 1"}]
    # a withdrawn session changes nothing when resumed
    log = study.root / "sub-P01" / "events.jsonl"
    raw = log.read_bytes()
    script = Script()
    summary, out = run(study, handover, script)
    assert summary.status == "already_withdrawn" and summary.events_written == 0
    assert log.read_bytes() == raw and script.prompts == []
    assert "withdrew" in out


def test_pauses_are_logged_and_the_verdict_waits_for_the_pause(study, handover):
    rows = schedule(study)
    script = Script(*START,
                    "p", "x", "",  # pause at placement; an unknown key; continue
                    "",  # placed
                    f"the {name(rows[0].target)}",
                    "p", "",  # pause at the outcome, continue: the outcome is asked again
                    "f", "participant dropped it",
                    *RATE_ALL,
                    "p", "w", "yes")  # paused before block 2, then withdraws
    summary, out = run(study, handover, script)
    assert summary.status == "withdrawn" and script.lines == []
    evs = events(study)
    types = [e.type for e in evs]
    i_placed = types.index("scene_placed")
    assert types[i_placed - 2:i_placed] == ["pause", "unpause"]
    i_result, i_outcome = types.index("trial_result"), types.index("trial_outcome")
    assert types[i_result + 1:i_outcome] == ["pause", "unpause"]
    assert of_type(evs, "trial_outcome")[0]["status"] == "failed"
    assert of_type(evs, "trial_outcome")[0]["reason"] == "participant dropped it"
    assert types[-2:] == ["pause", "withdrawal"]
    first_pause = of_type(evs, "pause")[0]["reason"]
    assert first_pause == f"experimenter paused at block 1 ({rows[0].condition}), trial 1"
    assert "'x': press Enter to continue, or w" in out
    assert sum(1 for p in script.prompts if p.startswith("Enter = confirm as measured")) == 2


def test_withdrawal_at_the_outcome_closes_the_attempt(study, handover):
    rows = schedule(study)
    script = Script(*START, "", f"the {name(rows[0].target)}", "w", "yes")
    summary, _ = run(study, handover, script)
    assert summary.status == "withdrawn" and script.lines == []
    evs = events(study)
    assert [(o["attempt"], o["status"], o["reason"]) for o in of_type(evs, "trial_outcome")] == [
        (1, "failed", "participant withdrew")]
    assert evs[-1].type == "withdrawal" and of_type(evs, "questionnaire_started") == []


def test_declined_consent_ends_the_session(study, handover):
    script = Script("yes", "no")
    summary, out = run(study, handover, script)
    assert summary.status == "declined" and script.lines == []
    evs = events(study)
    assert [e.type for e in evs] == ["session_started", "consent", "withdrawal"]
    assert evs[1].data["agreed"] is False and evs[2].data == {"reason": "consent declined", "at": "consent"}
    assert not (study.root / "demographics" / "sub-P01.json").exists()
    assert "Consent declined" in out
    raw = (study.root / "sub-P01" / "events.jsonl").read_bytes()
    summary, _ = run(study, handover, Script())
    assert summary.status == "already_withdrawn"
    assert (study.root / "sub-P01" / "events.jsonl").read_bytes() == raw


def test_a_clarifying_question_is_shown_and_its_typed_answer_logged(study, handover):
    rows = schedule(study)
    target = rows[0].target
    script = Script(*START, "", "something please", "", f"the {name(target)}", "")
    with pytest.raises(TerminalClosed):  # input ends at the questionnaire
        run(study, handover, script)
    evs = events(study)
    (clar,) = of_type(evs, "clarification")
    assert clar["answer"] == f"the {name(target)}" and clar["intent"]["object"] == target
    assert of_type(evs, "trial_result")[0]["result"]["object_id"] == target
    assert "Participant answered:" in script.prompts


def test_a_stop_mid_questionnaire_resumes_at_the_next_unanswered_item(study, handover):
    rows = schedule(study)
    script = Script(*START, "", f"the {name(rows[0].target)}", "", "2")  # one item answered, then Ctrl-D
    with pytest.raises(TerminalClosed):
        run(study, handover, script)
    assert [d["answers"] for d in of_type(events(study), "questionnaire_answers")] == [{"trust_competent": 2}]
    script = Script("3", "4", "5")
    with pytest.raises(TerminalClosed):
        run(study, handover, script)
    got = [d["answers"] for d in of_type(events(study), "questionnaire_answers")]
    assert got == [{"trust_competent": 2}, {"trust_reliable": 3}, {"safety_felt_safe": 4}, {"safety_controlled": 5}]


def test_withdrawal_during_a_questionnaire_keeps_the_answers_given(study, handover):
    rows = schedule(study)
    # one item answered, 'w' declined once ("no"), a second item answered, then 'w' confirmed
    script = Script(*START, "", f"the {name(rows[0].target)}", "", "2", "w", "no", "3", "w", "yes")
    summary, _ = run(study, handover, script)
    assert summary.status == "withdrawn" and script.lines == []
    evs = events(study)
    assert [d["answers"] for d in of_type(evs, "questionnaire_answers")] == [
        {"trust_competent": 2}, {"trust_reliable": 3}]
    assert evs[-1].type == "withdrawal"
    assert evs[-1].data["at"] == f"block 1 ({rows[0].condition}), questionnaire safety_mini"
    raw = (study.root / "sub-P01" / "events.jsonl").read_bytes()
    summary, _ = run(study, handover, Script())
    assert summary.status == "already_withdrawn"
    assert (study.root / "sub-P01" / "events.jsonl").read_bytes() == raw


# ---------------------------------------------------------------------- microphone
def endpointed(path: Path) -> Utterance:
    """What `capture.listen` returns for this audio: the real end-pointer fed in device-sized blocks."""
    u = read_wav(path)
    ep = StreamEndpointer()
    for i in range(0, len(u.samples), 512):
        if ep.feed(u.samples[i:i + 512]):
            break
    return ep.utterance(source=f"file:{path.name}")


def test_microphone_requests_are_recorded_and_silence_asked_again(tmp_path):
    silence = tmp_path / "silence.wav"
    from pipeline.intent.wav import write_wav

    write_wav(silence, Utterance(np.zeros(16000, np.float32), 16000, "synthetic"))
    takes = [endpointed(silence), endpointed(AUDIO / "hammer_padded.wav")]
    script = Script("", "")
    out = screen()
    p = TerminalParticipant(receiving_hand="left", speech="microphone", console=out, input_fn=script, catalogue=CAT,
                            listen=lambda: takes.pop(0))
    from study.design import DesignRow
    from study.session.actors import TrialContext

    row = DesignRow("P01", 1, "FS", 1, "hammer", ("hammer", "mug", "bottle"), ("left", "centre", "right"))
    got = p.request(TrialContext(row, 1, 0))
    assert isinstance(got, Utterance) and got.ended_s > got.started_s and takes == []
    assert "no speech heard" in out.file.getvalue() and len(script.prompts) == 2


def test_without_a_microphone_the_participant_cannot_be_built():
    with pytest.raises(HardwareError, match="microphone no-such-input-device"):
        TerminalParticipant(speech="microphone", device="no-such-input-device", catalogue=CAT)
    with pytest.raises(ValueError, match="speech: expected typed or microphone"):
        TerminalParticipant(speech="whisper", catalogue=CAT)
    with pytest.raises(ValueError, match="receiving_hand: expected left or right"):
        TerminalParticipant(receiving_hand="both", catalogue=CAT)


def test_a_spoken_request_reaches_the_log_with_its_audio(study):
    from pipeline.intent.asr import PocketSphinxASR

    h = Handover(LAB, NamedObject(PocketSphinxASR()), SimulatedReceiverSource(LAB.table.height_m, seed=1),
                 SimExecutor(), CAT)
    pid = "P01"
    script = Script(*START, "", "", "")  # placed; Enter to listen; outcome; then input ends
    out = screen()
    p = TerminalParticipant(speech="microphone", console=out, input_fn=script, catalogue=CAT,
                            listen=lambda: endpointed(AUDIO / "mug_left_hand.wav"))
    with pytest.raises(TerminalClosed):
        run(study, h, script, participant=p, pid=pid)
    evs = events(study, pid)
    (heard,) = of_type(evs, "request_heard")
    assert heard["text"] == "" and heard["audio"]["path"].endswith(".wav")
    wav = study.root / heard["audio"]["path"]
    assert hashlib.sha256(wav.read_bytes()).hexdigest() == heard["audio"]["sha256"]
    assert read_wav(wav).duration_s > 0.5
    # the recorded audio, not a typed line, reached the recogniser
    transcript = of_type(evs, "intent")[0]["intent"]["transcript"]
    assert transcript["backend"] == "pocketsphinx" and transcript["audio_s"] > 0.5
    assert of_type(evs, "trial_result")[0]["result"]["request_text"] == transcript["text"]


# ---------------------------------------------------------------------- parsing
QS = {q.name: q for q in load_questionnaires()}


def test_parsing_demographic_answers():
    age = DemographicField(id="age", label="Age", type="integer", min=18, max=99)
    assert parse_demographic(age, " 42 ") == 42
    for bad in ["", "17", "100", "4.5", "forty"]:
        with pytest.raises(AnswerError, match=r"^age: enter a whole number from 18 to 99$"):
            parse_demographic(age, bad)
    g = DemographicField(id="gender", label="Gender", type="choice", choices=["female", "male", "non-binary"])
    assert parse_demographic(g, "3") == "non-binary" and parse_demographic(g, "MALE") == "male"
    with pytest.raises(AnswerError, match="gender: enter a number from 1 to 3"):
        parse_demographic(g, "0")
    note = DemographicField(id="notes", label="Notes", type="text", required=False)
    assert parse_demographic(note, "  ") is SKIPPED and parse_demographic(note, " none ") == "none"
    with pytest.raises(AnswerError, match="job: an answer is required"):
        parse_demographic(DemographicField(id="job", label="Job", type="text"), "")


def test_protocol_text_is_reflowed_into_paragraphs():
    text = "You are invited to take part\nin a study.\n\n  You may stop\nat any time.\n"
    assert reflow(text) == "You are invited to take part in a study.\n\nYou may stop at any time."


def test_parsing_ratings_on_the_shipped_questionnaires():
    mdmt, safety = QS["mdmt_v2"], QS["perceived_safety"]
    assert scale_legend(mdmt) == "1 = Not at all ... 7 = Very; n = does not fit"
    assert scale_legend(safety) == "1 = Strongly disagree ... 4 = Neither agree nor disagree ... 7 = Strongly agree"
    assert parse_rating(mdmt, "7") == 7 and parse_rating(mdmt, "N") == DOES_NOT_FIT
    assert parse_rating(mdmt, "Does not fit") == DOES_NOT_FIT
    with pytest.raises(AnswerError, match="'n' is not an answer"):
        parse_rating(safety, "n")
    with pytest.raises(AnswerError, match="0 is not on the scale"):
        parse_rating(safety, "0")


@pytest.mark.slow
def test_the_shipped_protocol_runs_a_whole_session_with_the_real_grounder(tmp_path):
    """P01 of the shipped protocol, end to end, with the embedded MiniLM grounder."""
    from pipeline.backends import make_intent_stage

    folder = init_study(tmp_path / "study")
    write_design(folder.root, make_design(folder.loaded.design_spec(), 4, seed=11), folder.protocol_sha256, "test")
    rows = list(schedule(folder))
    h = Handover(LAB, make_intent_stage("typed", "embedded"), SimulatedReceiverSource(LAB.table.height_m, seed=2),
                 SimExecutor(), CAT)
    current = {}

    def keyboard(prompt: str) -> str:
        if prompt.endswith("(yes/no):"):
            return "yes"
        if prompt.startswith("Age"):
            return "31"
        if prompt.endswith("(1-4):") or prompt.endswith("(1-3):"):
            return "1"
        if prompt == "Participant said:":
            current["row"] = rows.pop(0)
            return f"could you hand me the {name(current['row'].target)}"
        if prompt == "Participant answered:":
            return f"the {name(current['row'].target)}"
        if prompt.startswith("1 = "):
            return "4"
        return ""  # placed, confirmed as measured

    out = screen()
    # the actors as `handover session run` builds them: display names from the study's catalogue
    participant = TerminalParticipant(folder.loaded, console=out, input_fn=keyboard)
    runner = SessionRunner(folder, "P01", h, participant, TerminalExperimenter(folder.loaded, console=out,
                                                                               input_fn=keyboard))
    summary = runner.run()
    assert summary.status == "finished" and summary.trials_run == 20 and rows == []
    evs = events(folder)
    outcomes = of_type(evs, "trial_outcome")
    assert len(outcomes) == 20 and all(o["intent_correct"] for o in outcomes)
    n_items = sum(len(q.items) for q in folder.loaded.questionnaires)
    answered = [a for d in of_type(evs, "questionnaire_answers") for a in d["answers"].values()]
    assert len(of_type(evs, "questionnaire_answers")) == 4 * n_items and set(answered) == {4}
    failed = sum(o["status"] == "failed" for o in outcomes)
    assert of_type(evs, "session_finished") == [{"trials": 20, "failed": failed}]
    assert json.loads((folder.root / "demographics" / "sub-P01.json").read_text())["answers"]["age"] == 31
