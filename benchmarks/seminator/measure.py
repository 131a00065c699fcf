"""Seminator 2's LDBA sizes on benchmarks/data/ldba-non-sd.csv (the reference of
benchmarks/ldba_sizes.py).

Usage: python benchmarks/seminator/measure.py SEMINATOR_BINARY > benchmarks/data/seminator-ldba-non-sd.csv

Seminator reads automata, not formulas: each formula goes through Spot's
translator first (``spot.translate(f)``: a TGBA with ltl2tgba's defaults), as
in Seminator's ``ltl2tgba F | seminator``.  Each output is checked with Spot
(equivalent to the formula, semi-deterministic) before it is counted.
"""

from __future__ import annotations

import csv
import subprocess
import sys
import tempfile
from pathlib import Path

import spot

DATA = Path(__file__).resolve().parents[1] / "data"


def run(binary: str, options: list[str], tgba_file: str, formula: str) -> tuple[int, str]:
    """States of Seminator's automaton for ``formula`` and its acceptance as the HOA
    names it (``Buchi/trans``, ``Buchi/state``, ``all/trans``)."""
    hoa = subprocess.run([binary, *options, tgba_file], capture_output=True, text=True, timeout=60,
                         check=True).stdout
    aut = spot.automaton(hoa)
    if not (spot.is_semi_deterministic(aut) and spot.are_equivalent(aut, spot.formula(formula))):
        raise SystemExit(f"seminator {' '.join(options)}: wrong automaton for {formula}")
    lines = hoa.splitlines()
    name = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("acc-name:")), "?")
    properties = " ".join(line for line in lines if line.startswith("properties:")).split()
    return aut.num_states(), f"{name}/{'state' if 'state-acc' in properties else 'trans'}"


def main() -> None:
    binary = sys.argv[1]
    with (DATA / "ldba-non-sd.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    writer = csv.writer(sys.stdout, lineterminator="\n")
    writer.writerow(["source", "formula", "tgba_states", "sd_states", "sd_acceptance", "cd_states"])
    with tempfile.TemporaryDirectory() as tmp:
        for r in rows:
            tgba = spot.translate(r["formula"])
            path = f"{tmp}/tgba.hoa"
            Path(path).write_text(tgba.to_str("hoa") + "\n")
            sd_states, sd_acceptance = run(binary, [], path, r["formula"])
            cd_states, _ = run(binary, ["--cd"], path, r["formula"])
            writer.writerow([r["source"], r["formula"], tgba.num_states(),
                             sd_states, sd_acceptance, cd_states])


if __name__ == "__main__":
    main()
