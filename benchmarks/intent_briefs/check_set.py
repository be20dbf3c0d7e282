"""Checks a blind request set's format: python3 check.py FILE.jsonl"""
import json, sys
PARTS = {
 "bottle": ["body", "neck"], "controller": ["grips", "body"], "drill": ["handle", "head"],
 "flashlight": ["barrel", "head"], "hairbrush": ["handle", "head"], "hammer": ["handle", "head"],
 "knife": ["handle", "blade"], "marker": ["barrel", "cap"], "mug": ["handle", "body"],
 "pan": ["handle", "body"], "pliers": ["handles", "jaws"], "scissors": ["handles", "blades"],
 "screwdriver": ["handle", "shaft"], "spatula": ["handle", "blade"], "toothbrush": ["handle", "head"],
 "wrench": ["handle", "head"]}
KINDS = {"name", "synonym", "use", "indirect", "ambiguous"}
TAGS = {"negation", "hand", "disfluency"}
bad = 0; n = 0; amb = 0; seen = set()
for i, line in enumerate(open(sys.argv[1]), 1):
    if not line.strip():
        continue
    n += 1
    def err(m):
        global bad; bad += 1; print(f"line {i}: {m}")
    try:
        r = json.loads(line)
    except Exception as e:
        err(f"not JSON: {e}"); continue
    need = {"kind", "utterance", "scene", "object", "human_region", "hand", "tags", "ambiguous", "author"}
    if set(r) - need - {"candidates"} or need - set(r):
        err(f"keys {sorted(r)}; need {sorted(need)} (+candidates when ambiguous)")
        continue
    sc = r["scene"]
    if len(sc) != 3 or len(set(sc)) != 3 or any(s not in PARTS for s in sc):
        err(f"scene must be 3 distinct ids of {sorted(PARTS)}")
    if r["kind"] not in KINDS: err(f"kind {r['kind']}")
    if any(t not in TAGS for t in r["tags"]): err(f"tags {r['tags']}")
    if r["hand"] not in (None, "left", "right"): err("hand must be null, left or right")
    if r["hand"] and "hand" not in r["tags"]: err("a hand label needs the 'hand' tag")
    if r["ambiguous"]:
        amb += 1
        if r["kind"] != "ambiguous" or r["object"] is not None or r["human_region"] is not None:
            err("ambiguous rows: kind 'ambiguous', object and human_region null")
        c = r.get("candidates")
        if c is None or any(x not in sc for x in c) or len(c) == 1:
            err("ambiguous rows need candidates: [] (named object absent) or 2-3 scene ids")
    else:
        if r["object"] not in sc: err("object must be on the table (in scene)")
        elif r["human_region"] not in PARTS[r["object"]]: err(f"human_region must be one of {PARTS[r['object']]}")
        if "candidates" in r: err("candidates only on ambiguous rows")
    key = " ".join(r["utterance"].lower().split())
    if key in seen: err("duplicate utterance in this file")
    seen.add(key)
print(f"{n} rows, {amb} ambiguous, {bad} problems")
