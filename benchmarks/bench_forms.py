"""Benchmark: the tablet page's response times on the paper's questionnaires (20 items per block).

A real uvicorn server on 127.0.0.1 and an httpx client, the shipped protocol's study
folder, one block form per participant: the page loaded, a submission with one answer
missing refused (422), and the valid one stored (appended and fsynced) before its
answer. Prints a table and writes benchmarks/results/forms.json.

    python benchmarks/bench_forms.py [--participants 20] [--loads 50]
"""
from __future__ import annotations

import argparse
import json
import platform
import statistics
import tempfile
import time
from pathlib import Path

import httpx
import yaml

from protocols import protocol_path
from study.design import make_design
from study.design_io import read_design, write_design
from study.folder import harness_version, init_study
from study.forms.app import FormBoard, FormEntry
from study.forms.serve import FormServer, base_url, bind, form_url
from study.forms.steps import open_form
from study.session.record import record_consent
from study.session.state import replay
from study.store import EventLog


def study_folder(root: Path, participants: int):
    data = yaml.safe_load(protocol_path("study.yaml").read_text())
    data["lab"] = str(protocol_path("lab.yaml"))
    data["analysis"] = {"plan": str(protocol_path("plans", "paper.yaml"))}
    src = root / "study.yaml"
    src.write_text(yaml.safe_dump(data, sort_keys=False))
    folder = init_study(root / "study", src)
    write_design(folder.root, make_design(folder.loaded.design_spec(), participants, 3), folder.protocol_sha256,
                 harness_version())
    return folder


def block_one_done(folder, log: EventLog, pid: str) -> None:
    """Consent given and block 1's trials ended, as the runner would have logged them."""
    state = replay([])
    record_consent(log, state, folder.protocol.consent, True)
    for r in read_design(folder.root).schedule(pid):
        if r.block == 1:
            where = {"block": 1, "trial": r.trial, "attempt": 1}
            log.append("trial_started", {**where, "condition": r.condition, "target": r.target,
                                         "scene": list(r.scene), "slots": list(r.slots), "seed": 1, "rerun": False})
            log.append("trial_outcome", {**where, "status": "completed", "reason": None, "intent_correct": True,
                                         "success": True, "confirmed_by": "benchmark"})


def pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[int(q * (len(xs) - 1))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--participants", type=int, default=20)
    ap.add_argument("--loads", type=int, default=50, help="page loads per participant's form")
    args = ap.parse_args()

    times: dict[str, list[float]] = {"get_ms": [], "refused_422_ms": [], "stored_200_ms": []}
    n_items = 0
    with tempfile.TemporaryDirectory() as tmp:
        folder = study_folder(Path(tmp), args.participants)
        board = FormBoard()
        sock = bind("127.0.0.1", 0)
        base = base_url(sock, "127.0.0.1")
        server = FormServer(board, sock).start()
        try:
            with httpx.Client(timeout=30) as http:
                for k in range(1, args.participants + 1):
                    pid = f"P{k:02d}"
                    with EventLog.open(folder.root, pid) as log:
                        block_one_done(folder, log, pid)
                        state = replay(log.events())
                        cond = read_design(folder.root).schedule(pid)[0].condition
                        req = open_form(log, state, folder, pid, "block-1", cond)
                        board.add(FormEntry(req.token, req.form, req.store))
                        url = form_url(base, req.token)
                        answers = {f.name: "5" for f in req.form.fields}
                        n_items = len(answers)
                        for _ in range(args.loads):
                            t0 = time.perf_counter()
                            r = http.get(url)
                            times["get_ms"].append((time.perf_counter() - t0) * 1e3)
                            assert r.status_code == 200
                        missing = dict(list(answers.items())[1:])
                        t0 = time.perf_counter()
                        r = http.post(url, data=missing)
                        times["refused_422_ms"].append((time.perf_counter() - t0) * 1e3)
                        assert r.status_code == 422
                        t0 = time.perf_counter()
                        r = http.post(url, data=answers)
                        times["stored_200_ms"].append((time.perf_counter() - t0) * 1e3)
                        assert r.status_code == 200
        finally:
            server.stop()

    res = {"participants": args.participants, "items_per_form": n_items, "loads_per_form": args.loads}
    for name, xs in times.items():
        res[f"{name}_median"] = round(statistics.median(xs), 2)
        res[f"{name}_p95"] = round(pct(xs, 0.95), 2)
        res[f"{name}_max"] = round(max(xs), 2)
    res["platform"] = platform.platform()
    print(f"{'request':<16}{'median ms':>11}{'p95 ms':>9}{'max ms':>9}")
    for name in times:
        print(f"{name.removesuffix('_ms'):<16}{res[name + '_median']:>11.2f}{res[name + '_p95']:>9.2f}"
              f"{res[name + '_max']:>9.2f}")
    out = Path(__file__).parent / "results" / "forms.json"
    out.write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
