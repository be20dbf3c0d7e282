"""Every `handover ...` command in the README runs as written from the repository root.

The commands are taken from the README itself (fenced bash blocks and inline code) and
run in README order, as a reader following it would, in a temporary copy of the
repository's example inputs. Skipped by name, with the reason: the quick start's main
job (tests/test_simulate.py runs a small one), commands that need hardware or a model
that is not installed, and the study-folder commands, each tested in its own file.
"""
from __future__ import annotations

import json
import re
import shlex
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from study.cli import app

ROOT = Path(__file__).parent.parent
README = ROOT / "README.md"

#: subcommands not run here, and why
SKIP_SUBCOMMANDS = {
    "reproduce-paper": "the paper's reconstruction (tests/test_paper_cli.py runs it)",
    "simulate": "the quick start's main job (tests/test_simulate.py runs a small one)",
    "design": "needs a study folder (tests/test_study_protocol.py, tests/test_design.py)",
    "session": "needs a person at the terminal (tests/test_session_terminal.py, tests/test_session_resume.py)",
    "export": "needs a study's event logs (tests/test_export.py)",
    "study": "writes a study folder (tests/test_study_protocol.py)",
    "verify": "needs a study's event logs (tests/test_store.py)",
    "benchmark": "6,400 simulated handovers (tests/test_objective_cli.py runs a tiny one)",
    "form": "serves a page until a participant submits (tests/test_forms_serve.py)",
}
#: options that need hardware or a model that is not shipped
SKIP_OPTIONS = {
    "--listen": "a microphone", "--device": "a microphone", "--backend": "a real UR5e",
    "--grounder": "an LLM endpoint", "--study": "a study with finished sessions (tests/test_simulate.py)", "--scene-image": "a vision endpoint", "--asr": "a whisper model",
}
#: prose that names a command shape, not a command to run
SKIP_EXACT = {"handover COMMAND --help": "a placeholder for any command"}


def readme_commands(text: str) -> list[str]:
    """`handover ...` commands in README order (first occurrence): whole lines of fenced
    bash blocks, and inline code spans; a bare `handover NAME` (a command's name in
    prose) is not one."""
    found: list[tuple[int, str]] = []
    for block in re.finditer(r"```(?:bash|sh|console)?\n(.*?)```", text, re.S):
        for m in re.finditer(r"^handover [^\n]+$", block.group(1), re.M):
            found.append((block.start(1) + m.start(), m.group(0)))
    outside = re.sub(r"```.*?```", lambda m: " " * len(m.group(0)), text, flags=re.S)
    for m in re.finditer(r"`(handover [^`]+)`", outside):
        found.append((m.start(), m.group(1)))
    commands: dict[tuple[str, ...], str] = {}  # the same command twice runs once
    for _, cmd in sorted(found):
        args = tuple(shlex.split(cmd, comments=True))
        if len(args) > 2:
            commands.setdefault(args, cmd)
    return list(commands.values())


def why_skipped(cmd: str) -> str | None:
    if cmd in SKIP_EXACT:
        return SKIP_EXACT[cmd]
    args = shlex.split(cmd, comments=True)
    if args[1] in SKIP_SUBCOMMANDS:
        return SKIP_SUBCOMMANDS[args[1]]
    for opt, need in SKIP_OPTIONS.items():
        if opt in args:
            return f"needs {need}"
    return None


def test_the_readme_has_the_commands_a_newcomer_runs():
    cmds = readme_commands(README.read_text(encoding="utf-8"))
    runnable = [c for c in cmds if why_skipped(c) is None]
    names = {shlex.split(c)[1] for c in runnable}
    assert {"analyze", "power", "intent", "select", "delivery", "deliver"} <= names, runnable
    assert any("--items examples/answers.csv" in c for c in runnable)


@pytest.mark.slow
def test_every_readme_command_runs_as_written(tmp_path, monkeypatch):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    shutil.copytree(ROOT / "tests" / "fixtures", tmp_path / "tests" / "fixtures")
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    failures, ran = [], []
    for cmd in readme_commands(README.read_text(encoding="utf-8")):
        if why_skipped(cmd) is not None:
            continue
        args = shlex.split(cmd, comments=True)
        res = runner.invoke(app, args[1:], env={"COLUMNS": "80"})
        ran.append(cmd)
        if res.exit_code != 0:
            failures.append(f"{cmd}\n  exit {res.exit_code}: {res.output.strip()[-800:]}")
            continue
        if "--json" in args:
            try:
                json.loads(res.stdout)
            except ValueError:
                failures.append(f"{cmd}\n  --json printed no JSON: {res.stdout[:300]!r}")
    assert not failures, "\n".join(failures)
    assert len(ran) >= 7, ran
    assert (tmp_path / "results" / "study" / "table2.md").is_file()  # --trials examples/trials.csv
    assert (tmp_path / "grasp.png").is_file() and (tmp_path / "delivery.png").is_file()


def test_the_readme_lists_every_system_package_ci_installs():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    listed = re.search(r"apt_packages=\(([^)]*)\)", ci)
    assert listed, ".ci/run: no apt_packages=(...) list"
    packages = listed.group(1).split()
    assert "libportaudio2" in packages and "r-base-core" in packages
    table = [line for line in README.read_text(encoding="utf-8").splitlines()
             if line.startswith("| `") and "What needs it" not in line]
    for p in packages:
        assert any(re.search(rf"`[^`]*(?<![\w.-]){re.escape(p)}(?![\w.-])[^`]*`", line) for line in table), p
