"""Where a translation's time goes: seconds per pipeline stage over the literature set.

Usage: python benchmarks/pipeline_stages.py [--types tgba,tba,buchi] [--repeats 3]

Each stage function of ``ltlmon.algorithms.pipeline`` is wrapped in a timer
(outermost call only, so a stage that calls another is not counted twice),
and every formula of the literature set is translated once per type, each
pass in a fresh process after one warm-up translation (as
``benchmarks/literature.py`` times them); the pass with the least total
counts.  Stages: parse, simplify (with the containment-based operand
dropping), tableau (both variants), reduce TGBA (prune, acceptance clean-up,
simulation until nothing changes), degeneralise (with its prune), reduce
degeneralised (simulation of the variants), WDBA (subset construction,
colouring, minimisation and, for formulas that are not syntactic
obligations, the language checks), rest (what no stage covers).
Run it on two checkouts to compare (``PYTHONPATH=<checkout>``).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FORMULAS = ROOT / "tests" / "data" / "literature.ltl"

#: (attribute of ltlmon.algorithms.pipeline, stage it is counted in)
STAGES = [("as_formula", "parse"), ("simplified", "simplify"), ("tableau_variants", "tableau"),
          ("reduce_tgba", "reduce TGBA"), ("degeneralize", "degeneralise"), ("prune", "degeneralise"),
          ("simulation_reduce", "reduce degeneralised"), ("_checked_wdba", "WDBA"), ("_wdba_as", "WDBA")]


def one_pass(type: str) -> dict[str, float]:
    """Seconds per stage of one pass over the set, in this process."""
    from ltlmon import translate
    from ltlmon.algorithms import pipeline

    seconds: dict[str, float] = defaultdict(float)
    depth = [0]

    def timer(function, stage):
        def timed(*args, **kwargs):
            if depth[0]:
                return function(*args, **kwargs)
            depth[0] += 1
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                seconds[stage] += time.perf_counter() - start
                depth[0] -= 1
        return timed

    for name, stage in STAGES:
        setattr(pipeline, name, timer(getattr(pipeline, name), stage))
    formulas = [line.strip() for line in FORMULAS.read_text().splitlines() if line.strip()]
    translate("a U b", type)
    seconds.clear()
    start = time.perf_counter()
    for f in formulas:
        translate(f, type)
    total = time.perf_counter() - start
    seconds["rest"] = total - sum(seconds.values())
    seconds["total"] = total
    return dict(seconds)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--types", default="tgba,tba,buchi")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--one-pass", metavar="TYPE", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one_pass:
        print(json.dumps(one_pass(args.one_pass)))
        return
    import ltlmon
    print(f"ltlmon from {Path(ltlmon.__file__).parent}, {FORMULAS.name}, least total of {args.repeats} "
          "fresh-process passes per type; seconds")
    order = list(dict.fromkeys(stage for _, stage in STAGES)) + ["rest", "total"]
    print(f"{'stage':22}" + "".join(f"{t:>9}" for t in args.types.split(",")))
    best = {}
    for type in args.types.split(","):
        passes = [json.loads(subprocess.run([sys.executable, __file__, "--one-pass", type], check=True,
                                            capture_output=True, text=True).stdout)
                  for _ in range(args.repeats)]
        best[type] = min(passes, key=lambda p: p["total"])
    for stage in order:
        print(f"{stage:22}" + "".join(f"{best[t].get(stage, 0.0):9.3f}" for t in best))


if __name__ == "__main__":
    main()
