"""`handover form serve` and `handover session run --forms web` as processes: the address on the first
line, a kill and a restart at the same address losing nothing, the exit after one stored form, and
no answer anywhere but the participant's files (no temporary files, nothing on stdout or stderr)."""
from __future__ import annotations

import os
import re
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx
import pytest

from _forms_study import make_study
from study.store import read_demographics, read_events

ROOT = Path(__file__).resolve().parents[1]
URL = re.compile(r"^http://127\.0\.0\.1:(\d+)/f/([A-Za-z0-9_-]{20,})$")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _env(tmp: Path) -> dict:
    tmpdir = tmp / "tmpdir"
    tmpdir.mkdir(exist_ok=True)
    return {**os.environ, "PYTHONPATH": str(ROOT), "HF_HUB_OFFLINE": "1", "TMPDIR": str(tmpdir),
            "COLUMNS": "200"}


def serve(study: Path, form: str, port: int, env: dict, pid: str = "P01") -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen([sys.executable, "-m", "study.cli", "form", "serve", "--study", str(study),
                             "--participant", pid, "--form", form, "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    line = proc.stdout.readline().strip()
    assert URL.match(line), (line, proc.stderr.read() if proc.poll() is not None else "")
    return proc, line


def files_of(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


MARK = "zq-personal-remark-41"


@pytest.mark.slow
def test_serve_killed_and_restarted_serves_the_same_form_then_stores_once_and_exits(tmp_path):
    (tmp_path / "p").mkdir()
    folder = make_study(tmp_path / "p")
    # the demographics form, with an optional free-text field, after consent through the page
    env = _env(tmp_path)
    port = free_port()
    proc, url = serve(folder.root, "consent", port, env)
    assert URL.match(url).group(1) == str(port)
    assert httpx.post(url, data={"statement_1": "yes", "statement_2": "yes"}).status_code == 200
    assert proc.wait(timeout=20) == 0

    before = files_of(tmp_path)
    proc, url = serve(folder.root, "demographics", port, env)
    page = httpx.get(url)
    assert page.status_code == 200 and 'name="age"' in page.text
    r = httpx.post(url, data={"age": "17", "handedness": "left", "notes": MARK})
    assert r.status_code == 422 and f'value="{MARK}"' in r.text  # kept on the page, not stored
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    with pytest.raises(httpx.ConnectError):
        httpx.get(url)

    proc2, url2 = serve(folder.root, "demographics", port, env)
    assert url2 == url  # same port, same token: the tablet's reload shows the same form
    assert 'name="age"' in httpx.get(url2).text
    r = httpx.post(url2, data={"age": "31", "handedness": "left", "notes": MARK})
    assert r.status_code == 200
    out, err = proc2.communicate(timeout=20)
    assert proc2.returncode == 0, err
    assert read_demographics(folder.root, "P01") == {"age": 31, "handedness": "left", "notes": MARK}
    evs = read_events(folder.root / "sub-P01" / "events.jsonl")
    assert [e.type for e in evs] == ["form_opened", "consent", "form_opened", "demographics"]
    assert [e.data["form"] for e in evs if e.type == "form_opened"] == ["consent", "demographics"]

    # only the participant's log and demographics file changed; no temporary file; the answer in no output
    after = files_of(tmp_path)
    changed = sorted(k for k in after.keys() | before.keys() if after.get(k) != before.get(k))
    assert changed == ["p/study/demographics/sub-P01.json", "p/study/sub-P01/events.jsonl",
                       "p/study/sub-P01/events.lock"]  # the lock holds the serving process's id
    assert after["p/study/sub-P01/events.lock"].strip().isdigit()
    assert not any((tmp_path / "tmpdir").iterdir())
    assert MARK not in out + err and "31" not in err

    # started again on the stored form: says so, serves nothing, exits 0
    done = subprocess.run([sys.executable, "-m", "study.cli", "form", "serve", "--study", str(folder.root),
                           "--participant", "P01", "--form", "demographics"], capture_output=True, text=True,
                          env=env, timeout=60)
    assert done.returncode == 0 and done.stdout == "" and "already stored" in done.stderr
    # a form that is not due, and a bad form name, are refused with the reason
    bad = subprocess.run([sys.executable, "-m", "study.cli", "form", "serve", "--study", str(folder.root),
                          "--participant", "P01", "--form", "block-1"], capture_output=True, text=True, env=env,
                         timeout=60)
    assert bad.returncode == 2 and "block-1: 0 of the block's 1 trials have ended" in bad.stderr


class Screen:
    """The experimenter's screen: the process's stderr read line by line in a thread."""

    def __init__(self, proc: subprocess.Popen):
        self.lines: queue.Queue[str] = queue.Queue()
        self.seen: list[str] = []
        threading.Thread(target=self._pump, args=(proc.stderr,), daemon=True).start()

    def _pump(self, stream) -> None:
        for line in stream:
            self.lines.put(line)

    def wait_for(self, pattern: re.Pattern, timeout: float = 120.0) -> re.Match:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                line = self.lines.get(timeout=0.5)
            except queue.Empty:
                continue
            self.seen.append(line)
            m = pattern.search(line)
            if m:
                return m
        raise AssertionError(f"no line matching {pattern.pattern!r} in:\n{''.join(self.seen)}")


@pytest.mark.slow
def test_a_web_session_killed_while_a_form_waits_resumes_at_the_same_address(tmp_path):
    (tmp_path / "p").mkdir()
    folder = make_study(tmp_path / "p")
    env = _env(tmp_path)
    port = free_port()
    cmd = [sys.executable, "-m", "study.cli", "session", "run", "--study", str(folder.root), "--participant", "P01",
           "--forms", "web", "--form-port", str(port)]
    waiting = re.compile(r"(\S+): waiting for the participant on the tablet at (http://\S+)")

    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)
    screen = Screen(proc)
    try:
        consent_url = screen.wait_for(waiting).group(2)
        assert httpx.post(consent_url, data={"statement_1": "yes", "statement_2": "yes"}).status_code == 200
        m = screen.wait_for(waiting)
        assert m.group(1) == "you" and m.group(2) != consent_url  # "About you: waiting ..."
        demo_url = m.group(2)
        # the submitted consent page leads the tablet to the open form
        r = httpx.get(consent_url)
        assert r.status_code == 303 and demo_url.endswith(r.headers["location"])
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)

    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)
    screen = Screen(proc)
    try:
        assert screen.wait_for(waiting).group(2) == demo_url
        assert httpx.get(consent_url).status_code == 303  # still known, still leads on
        assert 'name="age"' in httpx.get(demo_url).text
        assert httpx.post(demo_url, data={"age": "40", "handedness": "right"}).status_code == 200
        screen.wait_for(re.compile(r"place the objects"))
        proc.stdin.close()  # the experimenter's input ends: the session stops, resumable
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    evs = read_events(folder.root / "sub-P01" / "events.jsonl")
    types = [e.type for e in evs]
    assert types.count("consent") == 1 and types.count("demographics") == 1
    assert [e.data["form"] for e in evs if e.type == "form_opened"] == ["consent", "demographics"]
    assert read_demographics(folder.root, "P01") == {"age": 40, "handedness": "right"}
    assert not any((tmp_path / "tmpdir").iterdir())
