"""LDBA sizes on the non-semi-deterministic benchmark set, beside Seminator 2's and Spot's BA.

Usage: python benchmarks/ldba_sizes.py [-v]
The set is benchmarks/data/ldba-non-sd.csv (made by benchmarks/make_ldba_set.py:
the literature formulas whose Spot Büchi automaton is not semi-deterministic,
and 40 seeded random ones).  Prints, per source, the total states of
translate(f, "ldba") with letter and ε jumps, of Seminator 2's semi-deterministic
automaton (default settings, benchmarks/data/seminator-ldba-non-sd.csv; see
benchmarks/seminator/README.md), of Spot's BA (spot.translate(f, "BA"), not
semi-deterministic: no LDBA), and ltlmon's seconds; -v also prints every formula.
Compare two versions of ltlmon by running this with each on PYTHONPATH.
"""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

from ltlmon import translate

DATA = Path(__file__).resolve().parent / "data"


def main() -> None:
    verbose = "-v" in sys.argv[1:]
    with (DATA / "ldba-non-sd.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    with (DATA / "seminator-ldba-non-sd.csv").open() as fh:
        seminator = {r["formula"]: int(r["sd_states"]) for r in csv.DictReader(fh)}
    totals: dict[str, list[float]] = {}
    for r in rows:
        sizes = []
        t0 = time.perf_counter()
        for jumps in ("letter", "epsilon"):
            sizes.append(translate(r["formula"], "ldba", jumps=jumps).num_states())
        seconds = time.perf_counter() - t0
        for key in (r["source"], "all"):
            t = totals.setdefault(key, [0, 0, 0, 0, 0, 0.0])
            t[0] += 1
            t[1] += sizes[0]
            t[2] += sizes[1]
            t[3] += seminator[r["formula"]]
            t[4] += int(r["spot_ba_states"])
            t[5] += seconds
        if verbose:
            sem, spot_ba = seminator[r["formula"]], int(r["spot_ba_states"])
            print(f"{sizes[0]:4d} {sizes[1]:4d} {sem:4d} {spot_ba:4d}  {r['formula']}")
    print(f"{'formulas':12} {'n':>4} {'letter':>7} {'epsilon':>8} {'seminator':>10} {'letter/sem':>11} "
          f"{'spot BA':>8} {'seconds':>8}")
    for key in ("literature", "random", "all"):
        n, letter, eps, sem, spot, seconds = totals[key]
        print(f"{key:12} {n:4d} {letter:7d} {eps:8d} {sem:10d} {letter / sem:11.3f} {spot:8d} {seconds:8.2f}")


if __name__ == "__main__":
    main()
