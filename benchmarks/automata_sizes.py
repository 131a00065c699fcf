"""LDBA and monitor sizes on the literature set, beside Spot's.

Usage: python benchmarks/automata_sizes.py
LDBA: states of translate(f, "ldba") (letter and ε jumps) on all formulas and
on those whose Spot Büchi automaton is not semi-deterministic
(ba_semideterministic = 0), beside Spot's Büchi sizes (ba_states).
Monitors: states of the minimal LTL3 monitor, total and without the
violation sink (Spot's monitors have no sink), beside monitor_states; on
safety formulas the two conventions must agree exactly.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

from ltlmon import Verdict, monitor_automaton, translate

DATA = Path(__file__).resolve().parent / "data"


def main() -> None:
    with (DATA / "spot-reference-literature.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    subsets = {"all": rows, "not semi-deterministic in Spot": [r for r in rows if r["ba_semideterministic"] == "0"]}
    print(f"{len(rows)} literature formulas")
    print("\nLDBA (transition-based Büchi)")
    print(f"{'formulas':34} {'n':>4} {'letter':>7} {'epsilon':>8} {'spot BA':>8} {'seconds':>8}")
    for label, subset in subsets.items():
        t0 = time.perf_counter()
        letter = sum(translate(r["formula"], "ldba", jumps="letter").num_states() for r in subset)
        eps = sum(translate(r["formula"], "ldba", jumps="epsilon").num_states() for r in subset)
        spot = sum(int(r["ba_states"]) for r in subset)
        print(f"{label:34} {len(subset):4d} {letter:7d} {eps:8d} {spot:8d} {time.perf_counter() - t0:8.2f}")

    print("\nLTL3 monitors")
    t0 = time.perf_counter()
    total = no_sink = spot = 0
    safety_total = safety_equal = 0
    for r in rows:
        m = monitor_automaton(r["formula"])
        n = m.num_states()
        without = sum(1 for v in m.verdicts if v is not Verdict.VIOLATED) or 1
        total += n
        no_sink += without
        spot += int(r["monitor_states"])
        if r["mp_class"] == "S":
            safety_total += 1
            safety_equal += without == int(r["monitor_states"])
    elapsed = time.perf_counter() - t0
    print(f"states: {total} with sinks, {no_sink} without the violation sink; Spot monitor_states {spot}")
    print(f"safety formulas: {safety_equal}/{safety_total} have exactly Spot's monitor size")
    print("(on non-safety formulas Spot's monitor only tracks the safety closure, so it is smaller:")
    print(" an LTL3 monitor also tells 'satisfied' apart from 'undecided')")
    print(f"monitor construction: {elapsed:.2f} s for {len(rows)} formulas")


if __name__ == "__main__":
    main()
