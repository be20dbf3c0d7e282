"""Speech recognition on synthetic requests: pocketsphinx searches compared.

Synthesises a few requests with several espeak-ng voices (into a temporary folder),
end-points them with silero-vad and decodes them with pocketsphinx's `jsgf` (phrase
bank grammar with n-gram fallback), `lm` (phrase-bank n-gram model) and `generic`
(pocketsphinx's own English model) searches; `jsgf` and `lm` both with the phrase bank of
the objects on the table (`scene`, what the session runner uses) and of the whole catalogue. Reports exact transcripts and whether the
embedded grounder then gets the object right. Needs espeak-ng and sox.

    python benchmarks/bench_asr.py [--out benchmarks/results/asr.json]
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

REQUESTS = [
    ("I want the scissors", ["scissors", "knife", "mug"], "scissors"),
    ("I want to cut paper", ["scissors", "knife", "mug"], "scissors"),
    ("give me the drill", ["drill", "screwdriver", "hammer"], "drill"),
    ("pass me the mug to my left hand", ["mug", "bottle", "knife"], "mug"),
    ("hand me the hammer", ["hammer", "wrench", "pliers"], "hammer"),
    ("I want to brush my teeth", ["toothbrush", "hairbrush", "bottle"], "toothbrush"),
    ("can you pass me the bottle", ["bottle", "mug", "flashlight"], "bottle"),
    ("I need to tighten the bolt", ["wrench", "screwdriver", "marker"], "wrench"),
]
VOICES = ["en-us", "en-us+f2", "en-us+f3", "en-us+f4", "en-us+m3", "en-gb"]


def synthesise(text: str, voice: str, path: Path) -> None:
    raw = path.with_suffix(".raw.wav")
    subprocess.run(["espeak-ng", "-v", voice, "-s", "150", "-w", str(raw), text], check=True)
    subprocess.run(["sox", str(raw), "-r", "16000", "-c", "1", "-b", "16", str(path)], check=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "asr.json")
    args = ap.parse_args()
    if not (shutil.which("espeak-ng") and shutil.which("sox")):
        print("espeak-ng and sox are needed", file=sys.stderr)
        return 2
    from pipeline.intent.asr import PocketSphinxASR
    from pipeline.intent.endpoint import trim
    from pipeline.intent.grounding import EmbeddedGrounder
    from pipeline.intent.text import normalise
    from pipeline.intent.wav import read_wav

    engines = {s: PocketSphinxASR(search=s) for s in PocketSphinxASR.SEARCHES}
    # label -> (recogniser, whether it is told the scene)
    searches = {"jsgf scene": (engines["jsgf"], True), "jsgf all": (engines["jsgf"], False),
                "lm scene": (engines["lm"], True), "lm all": (engines["lm"], False),
                "generic": (engines["generic"], False)}
    grounder = EmbeddedGrounder()
    grounder.warm_up()
    stats = {s: {"exact": 0, "object": 0, "ms": []} for s in searches}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for v in VOICES:
            for i, (text, scene, obj) in enumerate(REQUESTS):
                wav = Path(tmp) / f"{v.replace('+', '_')}_{i}.wav"
                synthesise(text, v, wav)
                utt = trim(read_wav(wav))
                for s, (asr, told) in searches.items():
                    t0 = time.perf_counter()
                    tr = asr.transcribe(utt, scene=scene if told else None)
                    stats[s]["ms"].append((time.perf_counter() - t0) * 1000)
                    exact = tr.text == normalise(text)
                    it = grounder.ground(tr.text or "-", scene) if tr.text else None
                    got = bool(it and not it.needs_clarification and it.object == obj)
                    stats[s]["exact"] += exact
                    stats[s]["object"] += got
                    rows.append({"voice": v, "text": text, "search": s, "heard": tr.text, "used": tr.search,
                                 "exact": exact, "object_correct": got})
    n = len(VOICES) * len(REQUESTS)
    print(f"{'search':11s} {'exact transcript':>18s} {'object correct':>16s} {'ms / request':>13s}")
    summary = {}
    for s, st in stats.items():
        ms = sum(st["ms"]) / len(st["ms"])
        summary[s] = {"exact": st["exact"] / n, "object_correct": st["object"] / n, "ms_mean": ms, "n": n}
        print(f"{s:11s} {st['exact']:>9d}/{n} ({st['exact'] / n:5.1%}) {st['object']:>7d}/{n} ({st['object'] / n:5.1%}) {ms:13.1f}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"summary": summary, "voices": VOICES, "rows": rows}, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
