"""Intent grounding benchmark on the labelled request set (`intent_requests.jsonl`).

Figures: share of unambiguous requests with the right object AND human region (and
hand, where the request names one) that are not flagged; share of ambiguous requests
flagged (ambiguous, or no object); ms per request warm; model load time separately.
The decision thresholds were chosen on the odd-numbered requests, so the even half is
reported on its own as held-out figures. Rows with a `"split"` field (`heldout2` ...
`heldout16`) are further held-out sets, each written and committed before the version it
was meant to measure was run on it; from `heldout7` on they were written blind (from the
labelling rule and the objects' parts only, without the catalogue's words). They are
reported on their own and are not part of the main set's figures. Tuning runs leave the
newest one out (`--exclude-split`) so that they never see it; docs/intent.md lists which
set was clean for which version.

`--ablations` also grounds the set with parts of the method switched off (the activity
test, the verbs that open use phrases, the verb bonus, cue agreement, the workpiece test), the model loaded once;
`--catalogue DIR` grounds against another copy of the object catalogue (to measure
what catalogue edits changed).

Held-out figures count only new requests: a row marked `repeat_of` (its text, normalised,
occurs in an earlier set) is left out of its set's figures, and the run is refused when a
repeat is not marked (`intent_provenance.py`). Every run records, for each set, the commit
that added it and the commit measured; `--clean SPLIT` (a frozen run) is refused unless the
measured grounder and catalogue are, tree for tree, those of the commit that added the set.
`--code-root DIR` measures the checkout in DIR (e.g. a clone at an earlier version) against
this file's requests.

    python benchmarks/bench_intent.py [--out benchmarks/results/intent.json] [--errors] [--main-only]
                                      [--exclude-split heldout4] [--ablations] [--catalogue DIR]
                                      [--only-split heldout25] [--clean heldout25] [--code-root DIR]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import intent_provenance as provenance  # noqa: E402


def correct(row: dict, it) -> bool:
    if row["ambiguous"]:
        return it.needs_clarification
    return (
        not it.needs_clarification
        and it.object == row["object"]
        and it.human_region == row["human_region"]
        and (row.get("hand") is None or it.hand == row["hand"])
    )


def split_of(row: dict) -> str:
    """'odd' or 'even' for the main set (by id), else the row's held-out set."""
    return row.get("split") or ("odd" if row["id"] % 2 else "even")


def splits(rows: list[dict]) -> dict[str, list[int]]:
    """Row indices of each reported set: all (the main set), odd, even, then held-out sets."""
    out: dict[str, list[int]] = {"all": [], "odd": [], "even": []}
    for i, r in enumerate(rows):
        name = split_of(r)
        if name in ("odd", "even"):
            out["all"].append(i)
        out.setdefault(name, []).append(i)
    return {k: v for k, v in out.items() if v}


def held_out(name: str) -> bool:
    return name not in ("all", "odd", "even")


def extra_sets(sets: dict) -> list[str]:
    return [name for name in sets if held_out(name)]


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score 95 % interval of a proportion k/n ((0, 1) when n is 0)."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * ((p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5) / d
    return max(0.0, c - h), min(1.0, c + h)


def _share(k: int, n: int) -> dict:
    lo, hi = wilson(k, n)
    return {"k": k, "n": n, "share": k / n if n else 0.0, "wilson95": [lo, hi]}


def summarise(rows: list[dict], results: list) -> dict:
    un = [(r, it) for r, it in zip(rows, results) if not r["ambiguous"]]
    am = [(r, it) for r, it in zip(rows, results) if r["ambiguous"]]
    by_kind: dict[str, list[bool]] = defaultdict(list)
    for r, it in un:
        by_kind[r["kind"]].append(correct(r, it))
    lenient = sum(it.object == r["object"] and it.human_region == r["human_region"] for r, it in un)
    return {
        "unambiguous_n": len(un),
        "unambiguous_correct": sum(correct(r, it) for r, it in un),
        "unambiguous_accuracy": sum(correct(r, it) for r, it in un) / max(1, len(un)),
        "unambiguous_flagged": sum(it.needs_clarification for _, it in un),
        "unambiguous_wrong": sum(not it.needs_clarification and not correct(r, it) for r, it in un),
        "unambiguous_best_guess_accuracy": lenient / max(1, len(un)),
        "ambiguous_n": len(am),
        "ambiguous_flagged": sum(correct(r, it) for r, it in am),
        "ambiguous_flagged_share": sum(correct(r, it) for r, it in am) / max(1, len(am)),
        "by_kind": {k: {"n": len(v), "accuracy": sum(v) / len(v)} for k, v in sorted(by_kind.items())},
        # with Wilson 95 % intervals: correct, needless questions (a clear request asked
        # about) and wrong answers (a clear request answered wrongly), of unambiguous requests
        "intervals": {
            "correct": _share(sum(correct(r, it) for r, it in un), len(un)),
            "needless_questions": _share(sum(it.needs_clarification for _, it in un), len(un)),
            "wrong_answers": _share(sum(not it.needs_clarification and not correct(r, it) for r, it in un), len(un)),
            "ambiguous_flagged": _share(sum(correct(r, it) for r, it in am), len(am)),
        },
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=Path, default=HERE / "intent_requests.jsonl")
    ap.add_argument("--out", type=Path, default=HERE / "results" / "intent.json")
    ap.add_argument("--repeat", type=int, default=3, help="timed passes over the set (warm)")
    ap.add_argument("--errors", action="store_true", help="list every miss")
    ap.add_argument("--main-only", action="store_true",
                    help="leave out the extra held-out sets (for tuning runs, which must not see them)")
    ap.add_argument("--exclude-split", action="append", default=[], metavar="SPLIT",
                    help="leave out one held-out set (repeatable), e.g. heldout4 while tuning on the others")
    ap.add_argument("--ablations", action="store_true",
                    help="also report the set with the activity test, phrase verbs or verb bonus switched off")
    ap.add_argument("--catalogue", type=Path, default=None,
                    help="object catalogue directory to ground against (default: the shipped one)")
    ap.add_argument("--unpunctuated", action="store_true",
                    help="lower-case the requests and drop punctuation, as a speech recogniser writes them")
    ap.add_argument("--only-split", action="append", default=[], metavar="SPLIT",
                    help="run only these sets (repeatable; 'main' is the main set)")
    ap.add_argument("--clean", action="append", default=[], metavar="SPLIT",
                    help="a frozen run of this set: refused unless the measured code is the one frozen before it")
    ap.add_argument("--calibrated", action="store_true",
                    help="answer or ask by the fitted calibrated decision (EmbeddedConfig.calibrated)")
    ap.add_argument("--code-root", type=Path, default=HERE.parent,
                    help="checkout whose grounder and catalogue are measured (default: this one)")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error("--repeat: at least one timed pass is needed")

    every = [json.loads(line) for line in args.requests.read_text().splitlines() if line.strip()]
    try:
        provenance.check_repeat_flags(every, args.requests.name)
    except provenance.ProvenanceError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    names = provenance.set_order(every)
    unknown = [s for s in args.only_split + args.clean if s not in names]
    if unknown:
        print(f"error: {args.requests}: no set named {', '.join(unknown)} (sets: {', '.join(names)})", file=sys.stderr)
        return 2
    if args.only_split:
        every = [r for r in every if provenance.split_name(r) in set(args.only_split)]
    if args.main_only:
        every = [r for r in every if not r.get("split")]
    if args.exclude_split:
        every = [r for r in every if r.get("split") not in set(args.exclude_split)]
    if args.clean and args.catalogue:
        print("error: --clean measures the checkout's own catalogue; --catalogue is for tuning runs", file=sys.stderr)
        return 2
    absent = [s for s in args.clean if s not in provenance.set_order(every)]
    if absent:
        print(f"error: --clean {', '.join(absent)}: the set is left out of this run", file=sys.stderr)
        return 2
    code_root = args.code_root.resolve()
    sys.path.insert(0, str(code_root))
    try:
        version = provenance.code_version(code_root)
        added = {s: provenance.set_commit(args.requests, s) for s in provenance.set_order(every) if s != provenance.MAIN}
        changed = {s: provenance.changed_since_set(version, a, args.requests) for s, a in added.items()}
        for s in args.clean:
            provenance.check_clean(version, added[s], args.requests)
    except provenance.ProvenanceError as e:
        if args.clean:
            print(f"error: {e}", file=sys.stderr)
            return 2
        print(f"note: no provenance recorded ({e})", file=sys.stderr)
        version, added, changed = None, {}, {}
    if args.unpunctuated:
        import re

        for r in every:
            r["utterance"] = re.sub(r"[^a-z' ]+", " ", r["utterance"].lower().replace("-", " ")).strip()
        if args.out == HERE / "results" / "intent.json":
            args.out = HERE / "results" / "intent_unpunctuated.json"
    t0 = time.perf_counter()
    import sentence_transformers  # noqa: F401  (import cost is part of a cold start)

    import_s = time.perf_counter() - t0
    import pipeline.intent

    from pipeline.intent.grounding import EmbeddedConfig, EmbeddedGrounder
    from pipeline.intent.lexicon import lexicon_for

    imported_from = Path(pipeline.intent.__file__).resolve().parents[2]
    if imported_from != code_root:
        print(f"error: the grounder was imported from {imported_from}, not --code-root {code_root}", file=sys.stderr)
        return 2

    lexicon = lexicon_for(str(args.catalogue) if args.catalogue else None)
    t0 = time.perf_counter()
    g = EmbeddedGrounder(lexicon=lexicon, config=EmbeddedConfig(calibrated=True) if args.calibrated else None)
    load_s = g.warm_up()
    build_s = time.perf_counter() - t0

    all_results = [g.ground(r["utterance"], r["scene"]) for r in every]  # first (warm-model) pass
    times = []
    for _ in range(args.repeat):
        for r in every:
            t = time.perf_counter()
            g.ground(r["utterance"], r["scene"])
            times.append((time.perf_counter() - t) * 1000.0)
    times.sort()

    sets = splits(every)

    def by_set(results: list) -> dict[str, dict]:
        """Each set's figures; a held-out set's on its new requests only (repeats of earlier sets left out)."""
        out = {}
        for name, idx in sets.items():
            if held_out(name):
                idx = [i for i in idx if every[i].get("repeat_of") is None]
            out[name] = summarise([every[i] for i in idx], [results[i] for i in idx])
            if held_out(name):
                out[name]["repeats_dropped"] = len(sets[name]) - len(idx)
        return out

    summary = by_set(all_results)
    overall = summary.get("all")
    # per author, pooled over the held-out sets' new requests, when rows say who wrote them
    by_author: dict[str, list[int]] = defaultdict(list)
    for name in extra_sets(sets):
        for i in sets[name]:
            if every[i].get("author") and every[i].get("repeat_of") is None:
                by_author[every[i]["author"]].append(i)
    authors = {a: summarise([every[i] for i in idx], [all_results[i] for i in idx]) for a, idx in sorted(by_author.items())}
    if len(authors) > 1:
        idx = [i for v in by_author.values() for i in v]
        authors["pooled"] = summarise([every[i] for i in idx], [all_results[i] for i in idx])
    extra = [name for name in sets if held_out(name)]
    if args.clean:
        idx = [i for name in args.clean for i in sets[name] if every[i].get("repeat_of") is None]
        pooled = summarise([every[i] for i in idx], [all_results[i] for i in idx])
        pooled["repeats_dropped"] = sum(len(sets[name]) for name in args.clean) - len(idx)
        summary["clean sets pooled"] = pooled
    timing = {
        "ms_per_request_mean": statistics.fmean(times),
        "ms_per_request_median": times[len(times) // 2],
        "ms_per_request_p95": times[int(0.95 * (len(times) - 1))],
        "import_sentence_transformers_s": import_s,
        "model_load_and_phrase_bank_s": load_s,
        "grounder_build_s": build_s,
        "requests_timed": len(times),
    }

    style = ", unpunctuated" if args.unpunctuated else ""
    n_extra = sum(len(sets[name]) for name in extra)
    print(f"Intent grounding ({len(sets.get('all', []))} requests + {n_extra} in further held-out sets{style}, "
          f"embedded grounder, {os.cpu_count()} cores)")
    record = {}
    if version is not None:
        print(f"measured: {version.root} at {version.head[:7]}; grounder and catalogue last changed in "
              f"{version.code_commit[:7]} ({version.code_subject[:60]})")
        record = {
            "measured": {"root": version.root, "head": version.head, "code_commit": version.code_commit,
                         "code_subject": version.code_subject, "trees": version.trees,
                         "uncommitted": list(version.uncommitted), "paths": list(provenance.MEASURED_PATHS)},
            "sets": {s: {"added_in": a.commit, "added_at": a.date, "subject": a.subject,
                         "code_changed_since": changed[s], "clean_run": s in args.clean}
                     for s, a in added.items()},
        }
        for s in extra:
            a = added[s]
            state = "unchanged since" if not changed[s] else f"changed ({', '.join(changed[s])}) after"
            print(f"  {s:10s} added in {a.commit[:7]} ({a.date}); measured code {state} it"
                  + ("; CLEAN RUN" if s in args.clean else ""))
    print(f"{'set':18s} {'unambiguous correct':>22s} {'wrong':>6s} {'ambiguous flagged':>20s}  repeats dropped")
    labels = {"all": "all", "odd": "odd (dev)", "even": "even (held out)"}
    for key, s in summary.items():
        name = labels.get(key, key)
        dropped = f"  {s['repeats_dropped']:>4d}" if "repeats_dropped" in s else ""
        print(f"{name:18s} {s['unambiguous_correct']:>4d}/{s['unambiguous_n']:<3d} ({s['unambiguous_accuracy']:6.1%})"
              f" {s['unambiguous_wrong']:>6d}     {s['ambiguous_flagged']:>3d}/{s['ambiguous_n']:<3d}"
              f" ({s['ambiguous_flagged_share']:6.1%}){dropped}")
    def ci(v: dict) -> str:
        lo, hi = v["wilson95"]
        return f"{v['k']:>4d}/{v['n']:<4d} {v['share']:6.1%} [{lo:5.1%}, {hi:5.1%}]"

    print("with Wilson 95 % intervals (of unambiguous requests; flagged of ambiguous):")
    print(f"{'set':18s} {'correct':>27s} {'needless questions':>27s} {'wrong answers':>27s} {'ambiguous flagged':>27s}")
    for key, s in [*summary.items(), *((f"author {a}", v) for a, v in authors.items())]:
        iv = s["intervals"]
        print(f"{labels.get(key, key):18s} {ci(iv['correct'])} {ci(iv['needless_questions'])} "
              f"{ci(iv['wrong_answers'])} {ci(iv['ambiguous_flagged'])}")
    if overall is not None:
        print("by kind (unambiguous): " + ", ".join(
            f"{k} {v['accuracy']:.1%} (n={v['n']})" for k, v in overall["by_kind"].items()))
        print(f"unambiguous flagged (would ask): {overall['unambiguous_flagged']}; "
              f"best guess right: {overall['unambiguous_best_guess_accuracy']:.1%}")
    print(f"ms per request warm: mean {timing['ms_per_request_mean']:.1f}, median "
          f"{timing['ms_per_request_median']:.1f}, p95 {timing['ms_per_request_p95']:.1f}")
    print(f"cold start: import sentence-transformers {import_s:.2f} s, model + phrase bank {load_s:.2f} s")
    misses = [
        {"id": r["id"], "split": split_of(r), "utterance": r["utterance"], "scene": r["scene"], "expected": r.get("object") or r.get("candidates"),
         "got": it.object, "human_region": it.human_region, "ambiguous": it.ambiguous, "reason": it.reason,
         "decided_by": getattr(it, "decided_by", ""),
         **({"repeat_of": r["repeat_of"]} if r.get("repeat_of") is not None else {})}
        for r, it in zip(every, all_results) if not correct(r, it)
    ]
    if args.errors:
        for m in misses:
            print("  miss", json.dumps(m))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    keys = {"all": "overall", "odd": "odd_dev", "even": "even_held_out"}
    figures = {keys.get(k, k): v for k, v in summary.items()}
    if authors:
        figures["by_author"] = authors
    if args.calibrated:
        figures["decision"] = "calibrated"
    if args.catalogue:
        figures["catalogue"] = str(args.catalogue)
    if args.ablations:
        variants = {
            "no activity test": EmbeddedConfig(activity_test=False),
            "use verbs only (no phrase verbs)": EmbeddedConfig(phrase_verbs=False),
            "no activity test, use verbs only": EmbeddedConfig(activity_test=False, phrase_verbs=False),
            "no verb bonus": EmbeddedConfig(verb_bonus=0.0),
            "no cue agreement": EmbeddedConfig(cue_agreement=False),
            "no workpiece test": EmbeddedConfig(workpiece_test=False),
        }
        from pipeline.intent.rules import RULE_NAMES

        variants.update({f"rule {name} off": EmbeddedConfig(rules_off=(name,)) for name in RULE_NAMES[:-1]})
        figures["ablations"] = {}
        print("ablations (unambiguous correct (wrong, not flagged) / ambiguous flagged):")
        for label, cfg in variants.items():
            gv = EmbeddedGrounder(lexicon=lexicon, embedder=g.embedder, config=cfg)
            res = [gv.ground(r["utterance"], r["scene"]) for r in every]
            parts = by_set(res)
            figures["ablations"][label] = parts
            print(f"  {label:36s} " + "  ".join(
                f"{name} {v['unambiguous_correct']}/{v['unambiguous_n']} ({v['unambiguous_wrong']} wrong) "
                f"{v['ambiguous_flagged']}/{v['ambiguous_n']}"
                for name, v in parts.items()))
    args.out.write_text(json.dumps({**figures, "provenance": record, "timing": timing, "misses": misses}, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
