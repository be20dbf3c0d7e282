"""The `llm` grounder and the vision scene describer against a local OpenAI-style server.

The server (127.0.0.1 only, a thread in this test) answers from a script: valid,
invalid and late answers, and records every request it received.
"""
import json
import struct
import threading
import time
import zlib
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from pipeline.intent.grounding import EmbeddedGrounder
from pipeline.intent.llm import GroundingFailed, LLMGrounder, validate_answer
from pipeline.intent.lexicon import lexicon_for
from pipeline.intent.openai_client import ChatEndpoint, strip_reasoning
from pipeline.intent.scene import DesignScene, SceneUnavailable, VisionSceneDescriber


class Script:
    """Answers to serve in order: (delay_s, content) or (delay_s, status, body)."""

    def __init__(self):
        self.answers: list[tuple] = []
        self.requests: list[dict] = []


def _handler(script: Script):
    class Handler(BaseHTTPRequestHandler):
        def log_message(self, *args):  # keep test output clean
            pass

        def do_POST(self):
            body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
            script.requests.append({"path": self.path, "body": body})
            step = script.answers.pop(0) if script.answers else (0, "{}")
            time.sleep(step[0])
            if len(step) == 3:
                status, payload = step[1], step[2].encode()
            else:
                status = 200
                payload = json.dumps({"choices": [{"message": {"role": "assistant", "content": step[1]}}]}).encode()
            try:
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(payload)))
                self.end_headers()
                self.wfile.write(payload)
            except (BrokenPipeError, ConnectionResetError):
                pass  # the client gave up (late answer)

    return Handler


@pytest.fixture(scope="module")
def server():
    script = Script()
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), _handler(script))
    httpd.daemon_threads = True
    t = threading.Thread(target=httpd.serve_forever, daemon=True)
    t.start()
    yield script, f"http://127.0.0.1:{httpd.server_address[1]}/v1"
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture()
def script(server):
    s, url = server
    s.answers.clear()
    s.requests.clear()
    return s, url


def answer(**kw):
    base = {"object": "scissors", "use": "cut", "human_region": "handles", "robot_region": "blades",
            "hand": "right", "ambiguous": False, "candidates": [], "confidence": 0.9}
    base.update(kw)
    return json.dumps(base)


SCENE = ["scissors", "knife", "mug"]


def test_valid_answer_becomes_an_intent_and_the_prompt_is_hierarchical(script):
    s, url = script
    s.answers.append((0, "<think>paper needs scissors</think>" + answer()))
    g = LLMGrounder(ChatEndpoint(base_url=url, model="phi4", timeout_s=2), retries=0)
    it = g.ground("I want to cut paper", SCENE)
    assert (it.object, it.human_region, it.robot_region) == ("scissors", "handles", "blades")
    assert it.template == "the robot grasps the scissors blades, the human grasps the handles"
    assert it.backend == "llm:phi4" and it.extra["attempts"] == 1
    req = s.requests[0]
    assert req["path"] == "/v1/chat/completions"
    user = req["body"]["messages"][1]["content"]
    assert user.index("Step 1 - scene") < user.index("Step 2 - intent") < user.index("Step 3 - template")
    assert "cut paper" in user and "I want to cut paper" in user
    schema = req["body"]["response_format"]["json_schema"]["schema"]
    assert schema["properties"]["object"]["enum"] == [*SCENE, None]


def test_invalid_answer_is_retried_with_the_reason(script):
    s, url = script
    s.answers += [(0, answer(object="teapot")), (0, answer(human_region="blades")), (0, answer())]
    g = LLMGrounder(ChatEndpoint(base_url=url, timeout_s=2), retries=2)
    it = g.ground("I want to cut paper", SCENE)
    assert it.object == "scissors" and it.extra["attempts"] == 3
    second = s.requests[1]["body"]["messages"][-1]["content"]
    assert "'teapot' is not in the catalogue" in second
    third = s.requests[2]["body"]["messages"][-1]["content"]
    assert "robot_region: must differ from human_region" in third


def test_late_answer_times_out_and_is_retried(script):
    s, url = script
    s.answers += [(1.5, answer(object="knife", human_region="handle", robot_region="blade")), (0, answer())]
    g = LLMGrounder(ChatEndpoint(base_url=url, timeout_s=0.5), retries=1)
    t0 = time.perf_counter()
    it = g.ground("I want to cut paper", SCENE)
    assert it.object == "scissors"
    assert time.perf_counter() - t0 < 1.4  # did not wait for the late answer


def test_no_valid_answer_raises_naming_every_attempt(script):
    s, url = script
    s.answers += [(0, "I think scissors"), (0, 500, "boom")]
    g = LLMGrounder(ChatEndpoint(base_url=url, timeout_s=2), retries=1)
    with pytest.raises(GroundingFailed) as e:
        g.ground("I want to cut paper", SCENE)
    msg = str(e.value)
    assert "attempt 1: no JSON object" in msg and "attempt 2:" in msg and "HTTP 500" in msg


@pytest.mark.slow
def test_fallback_to_the_embedded_grounder_records_why(script):
    s, url = script
    s.answers += [(0, answer(object="knife", human_region="lid"))]
    g = LLMGrounder(ChatEndpoint(base_url=url, timeout_s=2), retries=0, fallback=EmbeddedGrounder())
    it = g.ground("I want to cut paper", SCENE)
    assert it.backend == "embedded" and it.object == "scissors"
    assert "human_region: 'lid' is not a part of knife" in it.extra["llm_failure"]


def test_ambiguous_answer_keeps_candidates(script):
    s, url = script
    s.answers.append((0, answer(object=None, human_region=None, robot_region=None, ambiguous=True,
                                candidates=["mug", "bottle"], confidence=0.4)))
    g = LLMGrounder(ChatEndpoint(base_url=url, timeout_s=2), retries=0)
    it = g.ground("I'm thirsty", ["mug", "bottle", "marker"])
    assert it.object is None and it.ambiguous and it.candidates == ("mug", "bottle")


def test_validation_catches_candidates_off_the_table():
    lex = lexicon_for()
    problems = validate_answer(json.loads(answer(candidates=["drill"], confidence=2)), SCENE, lex)
    assert "candidates: not on the table: drill" in problems
    assert "confidence: expected a number between 0 and 1" in problems
    assert strip_reasoning("<think>a\nb</think> {}") == "{}"


def _png() -> bytes:
    """A valid 2x2 grey PNG."""
    raw = b"".join(b"\x00" + b"\x80\x80\x80" * 2 for _ in range(2))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def test_vision_labels_are_mapped_to_catalogue_ids_and_unknown_ones_rejected(script):
    s, url = script
    s.answers.append((0, json.dumps({"objects": ["Frying pan", "spatula", "teapot", "kitchen knife"]})))
    d = VisionSceneDescriber(ChatEndpoint(base_url=url, model="fastvlm", timeout_s=2), retries=0)
    scene = d.describe(_png())
    assert scene.objects == ("pan", "spatula", "knife")
    assert scene.rejected == ("teapot",) and scene.source == "vision:fastvlm"
    content = s.requests[0]["body"]["messages"][0]["content"]
    assert content[1]["image_url"]["url"].startswith("data:image/png;base64,")


def test_vision_late_then_invalid_then_valid(script):
    s, url = script
    s.answers += [(1.2, json.dumps({"objects": ["mug"]})), (0, json.dumps({"objects": ["teapot"]})),
                  (0, json.dumps({"objects": ["mug", "bottle"]}))]
    d = VisionSceneDescriber(ChatEndpoint(base_url=url, timeout_s=0.5), retries=2)
    assert d.describe(_png()).objects == ("mug", "bottle")


def test_vision_gives_up_with_reasons(script):
    s, url = script
    s.answers += [(0, "no idea"), (0, json.dumps({"objects": ["teapot"]}))]
    d = VisionSceneDescriber(ChatEndpoint(base_url=url, timeout_s=2), retries=1)
    with pytest.raises(SceneUnavailable, match="no catalogue object among"):
        d.describe(_png())


def test_design_scene_validates_ids():
    assert DesignScene(["mug", "Frying pan"]).describe().objects == ("mug", "pan")
    with pytest.raises(ValueError, match="'teapot'"):
        DesignScene(["teapot"])


@pytest.mark.slow
def test_command_reads_the_scene_from_an_image_and_asks_the_llm(script, tmp_path):
    from typer.testing import CliRunner

    from study.cli import app

    s, url = script
    img = tmp_path / "scene.png"
    img.write_bytes(_png())
    s.answers += [(0, json.dumps({"objects": ["scissors", "kitchen knife", "mug", "teapot"]})), (0, answer())]
    r = CliRunner().invoke(app, ["intent", "I want to cut paper", "--scene-image", str(img), "--vision-url", url,
                                 "--grounder", "llm", "--llm-url", url, "--json"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["scene"] == ["scissors", "knife", "mug"] and data["object"] == "scissors"
    assert "teapot" in r.stderr


def test_the_scene_description_says_which_uses_other_objects_share():
    from pipeline.intent.lexicon import lexicon_for
    from pipeline.intent.llm import scene_description

    text = scene_description(["mug", "bottle"], lexicon_for())
    assert "also served by: bottle" in text and "also served by: mug" in text
    assert "drink coffee" in text  # the mug's own uses are there too
