"""Translate every formula of the literature set; print sizes beside Spot's.

Usage: python benchmarks/literature.py [--formulas FILE] [--reference CSV]
Prints per automaton type the total states, total edges and total seconds,
then the formulas where ltlmon's Büchi automaton is larger than Spot's.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

from ltlmon import parse, translate

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "benchmarks" / "data"  # Spot's reference sizes, copied from ../shared/benchmarks
FORMULAS = ROOT / "tests" / "data" / "literature.ltl"  # the literature set, also the tests' data


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--formulas", type=Path, default=FORMULAS)
    ap.add_argument("--reference", type=Path, default=DATA / "spot-reference-literature.csv")
    ap.add_argument("--worst", type=int, default=15, help="how many of the largest gaps to list")
    args = ap.parse_args()
    formulas = [line.strip() for line in args.formulas.read_text().splitlines() if line.strip()]
    spot = {}
    if args.reference.exists():
        with args.reference.open() as fh:
            for row in csv.DictReader(fh):
                spot[str(parse(row["formula"]))] = row
    sizes: dict[str, dict[str, int]] = {}
    seconds: dict[str, float] = {}
    print(f"{len(formulas)} formulas from {args.formulas.name}")
    print(f"{'type':8} {'states':>8} {'edges':>8} {'seconds':>8}")
    for kind in ("tgba", "tba", "buchi"):
        states = edges = 0
        t0 = time.perf_counter()
        for text in formulas:
            aut = translate(text, kind)
            states += aut.num_states()
            edges += aut.num_edges()
            sizes.setdefault(text, {})[kind] = aut.num_states()
        seconds[kind] = elapsed = time.perf_counter() - t0
        print(f"{kind:8} {states:8d} {edges:8d} {elapsed:8.2f}")
    live_spot_times(formulas, seconds)
    if spot:
        # Spot's "BA" column is translate(f, "BA"): transition-based Büchi.
        ref = {"tgba": "tgba_states", "tba": "ba_states"}
        for kind, col in ref.items():
            total = sum(int(spot[str(parse(t))][col]) for t in formulas)
            ours = sum(sizes[t][kind] for t in formulas)
            print(f"spot {kind:4} states {total:6d}   ltlmon/spot = {ours / total:.3f}")
        try:  # Spot's state-based Büchi sizes are not in the CSV; ask Spot if it is installed.
            import spot as spot_lib

            sba = sum(spot_lib.translate(t, "BA", "sbacc").num_states() for t in formulas)
            ours = sum(sizes[t]["buchi"] for t in formulas)
            print(f"spot buchi states {sba:6d}   ltlmon/spot = {ours / sba:.3f}   (state-based, computed live)")
        except ImportError:
            pass
        gaps = sorted(((sizes[t]["tba"] - int(spot[str(parse(t))]["ba_states"]), t) for t in formulas),
                      reverse=True)
        better = sum(1 for g, _ in gaps if g < 0)
        equal = sum(1 for g, _ in gaps if g == 0)
        print(f"tba vs spot BA: {better} smaller, {equal} equal, {len(gaps) - better - equal} larger")
        for gap, text in gaps[: args.worst]:
            if gap > 0:
                print(f"  +{gap:<3d} spot={spot[str(parse(text))]['ba_states']:>3}  {text}")


SPOT_OPTIONS = {"tgba": ("TGBA",), "tba": ("BA",), "buchi": ("BA", "sbacc")}


def live_spot_times(formulas: list[str], ours: dict[str, float]) -> None:
    """Spot's states and translation time for the same formulas in this run, and ltlmon's
    time as a multiple of Spot's; nothing when Spot is not installed."""
    try:
        import spot as spot_lib
    except ImportError:
        return
    for kind, options in SPOT_OPTIONS.items():
        spot_lib.translate("a", *options)  # warm up
        t0 = time.perf_counter()
        states = sum(spot_lib.translate(t, *options).num_states() for t in formulas)
        elapsed = time.perf_counter() - t0
        print(f"spot {kind:5} {states:6d} states {elapsed:8.2f} s   ltlmon time / spot = {ours[kind] / elapsed:.1f}")


if __name__ == "__main__":
    main()
