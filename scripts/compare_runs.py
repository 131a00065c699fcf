#!/usr/bin/env python3
"""Check that two folders of run directories hold the same training: usage
``python scripts/compare_runs.py BEFORE AFTER`` (each a folder of run folders, trained by the same
commands from two versions of the code).  Per run: progress.csv without its timing columns, the
tensors of model.zip (policy, optimisers) and its ltlmon.json, eval.json and config.json without
their provenance (code version, commit) and paths.  Exit 1 on any difference."""
import csv, io, json, sys, zipfile
from pathlib import Path
import torch
TIMING = ("time/fps", "time/time_elapsed")
IGNORED_EVAL = {"run", "code_version", "git_commit", "git_dirty", "per_episode_sha256"}
def progress(p):
    with open(p, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]
def weights(p):
    out = {}
    with zipfile.ZipFile(p) as z:
        for m in sorted(z.namelist()):
            if m.endswith(".pth"):
                sd = torch.load(io.BytesIO(z.read(m)), map_location="cpu", weights_only=True)
                out[m] = sd
        state = json.loads(z.read("ltlmon.json"))
    return out, state
def eq(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(eq(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(eq(x, y) for x, y in zip(a, b))
    if torch.is_tensor(a):
        return torch.equal(a, b)
    return a == b
ok = True
A, B = Path(sys.argv[1]), Path(sys.argv[2])
for run in sorted(p.name for p in A.iterdir() if p.is_dir()):
    a, b = A / run, B / run
    pa, pb = progress(a / "progress.csv"), progress(b / "progress.csv")
    r1 = pa == pb
    wa, sa = weights(a / "model.zip"); wb, sb = weights(b / "model.zip")
    r2 = eq(wa, wb) and sa == sb
    ea = {k: v for k, v in json.loads((a / "eval.json").read_text()).items() if k not in IGNORED_EVAL}
    eb = {k: v for k, v in json.loads((b / "eval.json").read_text()).items() if k not in IGNORED_EVAL}
    r3 = ea == eb
    ca = json.loads((a / "config.json").read_text()); cb = json.loads((b / "config.json").read_text())
    for c in (ca, cb):
        for k in ("code_version", "git_commit", "git_dirty"): c.pop(k, None)
        c["spec"] = Path(c["spec"]).name
    r4 = ca == cb
    print(f"{run:10s} progress.csv {'same' if r1 else 'DIFFERENT'} ({len(pa)} rows), weights {'same' if r2 else 'DIFFERENT'} ({', '.join(wa)}), eval.json {'same' if r3 else 'DIFFERENT'}, config {'same' if r4 else 'DIFFERENT'}")
    if not r3:
        print("  eval keys differing:", [k for k in set(ea) | set(eb) if ea.get(k) != eb.get(k)])
    if not r4:
        print("  config:", ca, cb)
    ok &= r1 and r2 and r3 and r4
print("ALL SAME" if ok else "DIFFERENCES")
sys.exit(0 if ok else 1)
