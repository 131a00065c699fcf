"""Translate every formula of the literature set; print sizes beside Spot's.

Usage: python benchmarks/literature.py [--formulas FILE] [--reference CSV] [--repeats 3]
Prints per automaton type the total states, total edges and total seconds,
then the formulas where ltlmon's Büchi automaton is larger than Spot's.

Times: each (tool, type) pass over the whole set runs in a fresh process of its
own, after one warm-up translation there, ``--repeats`` times, ltlmon's and Spot's
passes alternating; the least time counts (a pass takes about a second, and single
passes here varied by 2x with the machine's noise).  A fresh process per pass keeps one pass's caches (parsed
and simplified formulas, interned subformulas) from speeding up the next.
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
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
    ap.add_argument("--repeats", type=int, default=3,
                    help="fresh-process passes per tool and type (the least time counts)")
    ap.add_argument("--one-pass", nargs=2, metavar=("TOOL", "TYPE"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    formulas = [line.strip() for line in args.formulas.read_text().splitlines() if line.strip()]
    if args.one_pass:
        print(json.dumps(one_pass(*args.one_pass, formulas)))
        return
    spot = {}
    if args.reference.exists():
        with args.reference.open() as fh:
            for row in csv.DictReader(fh):
                spot[str(parse(row["formula"]))] = row
    sizes: dict[str, dict[str, int]] = {}
    seconds: dict[str, float] = {}
    spot_seconds: dict[str, float] = {}
    with_spot = _has_spot()
    print(f"{len(formulas)} formulas from {args.formulas.name}")
    print(f"{'type':8} {'states':>8} {'edges':>8} {'seconds':>8}")
    for kind in ("tgba", "tba", "buchi"):
        states = edges = 0
        for text in formulas:
            aut = translate(text, kind)
            states += aut.num_states()
            edges += aut.num_edges()
            sizes.setdefault(text, {})[kind] = aut.num_states()
        seconds[kind], spot_seconds[kind] = least_times(kind, args, with_spot)
        print(f"{kind:8} {states:8d} {edges:8d} {seconds[kind]:8.2f}")
    if with_spot:
        live_spot_times(formulas, seconds, spot_seconds)
    if spot:
        # Spot's "BA" column is translate(f, "BA"): transition-based Büchi.
        ref = {"tgba": "tgba_states", "tba": "ba_states"}
        for kind, col in ref.items():
            total = sum(int(spot[str(parse(t))][col]) for t in formulas)
            ours = sum(sizes[t][kind] for t in formulas)
            print(f"spot {kind:4} states {total:6d}   ltlmon/spot = {ours / total:.3f}")
        if with_spot:  # Spot's state-based Büchi sizes are not in the CSV; ask Spot itself
            import spot as spot_lib

            sba = sum(spot_lib.translate(t, "BA", "sbacc").num_states() for t in formulas)
            ours = sum(sizes[t]["buchi"] for t in formulas)
            print(f"spot buchi states {sba:6d}   ltlmon/spot = {ours / sba:.3f}   "
                  "(state-based, computed live)")
        gaps = sorted(((sizes[t]["tba"] - int(spot[str(parse(t))]["ba_states"]), t) for t in formulas),
                      reverse=True)
        better = sum(1 for g, _ in gaps if g < 0)
        equal = sum(1 for g, _ in gaps if g == 0)
        print(f"tba vs spot BA: {better} smaller, {equal} equal, {len(gaps) - better - equal} larger")
        for gap, text in gaps[: args.worst]:
            if gap > 0:
                print(f"  +{gap:<3d} spot={spot[str(parse(text))]['ba_states']:>3}  {text}")


SPOT_OPTIONS = {"tgba": ("TGBA",), "tba": ("BA",), "buchi": ("BA", "sbacc")}


def one_pass(tool: str, kind: str, formulas: list[str]) -> dict[str, float]:
    """Seconds and total states of one pass of ``tool`` over ``formulas`` in this process."""
    if tool == "spot":
        import spot as spot_lib

        def run(text: str) -> int:
            return spot_lib.translate(text, *SPOT_OPTIONS[kind]).num_states()
    else:
        def run(text: str) -> int:
            return translate(text, kind).num_states()
    run("a U b")  # warm up: imports, the parser's tables
    t0 = time.perf_counter()
    states = sum(run(text) for text in formulas)
    return {"seconds": time.perf_counter() - t0, "states": states}


def _pass_seconds(tool: str, kind: str, args: argparse.Namespace) -> float:
    """The seconds of one pass of ``tool`` over the set, in a fresh process."""
    command = [sys.executable, __file__, "--formulas", str(args.formulas), "--one-pass", tool, kind]
    return json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)["seconds"]


def least_times(kind: str, args: argparse.Namespace, with_spot: bool) -> tuple[float, float]:
    """The least seconds of ``args.repeats`` passes of ltlmon and of Spot (``nan`` without
    it), each pass in a fresh process, the two tools' passes alternating: this machine's
    speed drifts by up to 2x within minutes, and a drift then slows both tools' passes
    alike instead of one tool's whole series."""
    ours = spot = float("inf")
    for _ in range(max(1, args.repeats)):
        ours = min(ours, _pass_seconds("ltlmon", kind, args))
        if with_spot:
            spot = min(spot, _pass_seconds("spot", kind, args))
    return ours, spot if with_spot else float("nan")


def _has_spot() -> bool:
    try:
        import spot  # noqa: F401
    except ImportError:
        return False
    return True


def live_spot_times(formulas: list[str], ours: dict[str, float], theirs: dict[str, float]) -> None:
    """Spot's states and translation time for the same formulas in this run, and ltlmon's
    time as a multiple of Spot's."""
    import spot as spot_lib

    for kind, options in SPOT_OPTIONS.items():
        states = sum(spot_lib.translate(t, *options).num_states() for t in formulas)
        print(f"spot {kind:5} {states:6d} states {theirs[kind]:8.2f} s   "
              f"ltlmon time / spot = {ours[kind] / theirs[kind]:.1f}")


if __name__ == "__main__":
    main()
