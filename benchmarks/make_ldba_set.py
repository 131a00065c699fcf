"""Build benchmarks/data/ldba-non-sd.csv: formulas whose Spot Büchi automaton is
not semi-deterministic, for the LDBA size benchmark (benchmarks/ldba_sizes.py).

Usage: python benchmarks/make_ldba_set.py   (needs Spot: pip install spottl)

* "literature": every formula of tests/data/literature.ltl whose Spot BA
  (spot.translate(f, "BA")) is not semi-deterministic;
* "random": spot.randltl(4 atoms, seed=2026, tree_size=(8, 20), simplify=0),
  in the order generated, keeping those whose Spot BA is not
  semi-deterministic, whose Spot BA has at most 16 states, whose ltlmon TBA
  (translate(f, "tba")) is not semi-deterministic either (so that the
  construction runs) and that ltlmon translates to an LDBA (letter jumps)
  within a second, until 40 are kept.

Spot is only the oracle here and in the tests; ltlmon never imports it.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import spot

from ltlmon import translate
from ltlmon.algorithms.ldba import is_semi_deterministic

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "data" / "ldba-non-sd.csv"
RANDOM_WANTED = 40


def spot_ba(text: str):
    return spot.translate(spot.formula(text), "BA")


def main() -> None:
    rows = []
    literature = [s.strip() for s in (ROOT / "tests" / "data" / "literature.ltl").read_text().splitlines() if s.strip()]
    for text in literature:
        ba = spot_ba(text)
        if not spot.is_semi_deterministic(ba):
            rows.append(("literature", text, ba.num_states()))
    kept = 0
    seen = set()
    for f in spot.randltl(4, 100_000, seed=2026, tree_size=(8, 20), simplify=0):
        text = str(f)
        if text in seen:
            continue
        seen.add(text)
        ba = spot_ba(text)
        if spot.is_semi_deterministic(ba) or ba.num_states() > 16:
            continue
        if is_semi_deterministic(translate(text, "tba")):
            continue
        t0 = time.perf_counter()
        translate(text, "ldba")
        if time.perf_counter() - t0 > 1.0:
            continue
        rows.append(("random", text, ba.num_states()))
        kept += 1
        if kept == RANDOM_WANTED:
            break
    with OUT.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["source", "formula", "spot_ba_states"])
        w.writerows(rows)
    print(f"{len(rows)} formulas written to {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
