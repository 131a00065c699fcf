"""Finite traces (LTLf): what users build, and ltlmon's DFAs beside MONA's, same run.

Usage: python benchmarks/finite_traces.py [--limit SECONDS] [--quick]

1. **Targets** (issue 33): ``ltlmon.monitor(f)`` (LTL3 verdicts plus the LTLf
   end verdict), ``CostModel([Rule(..., at_end="charge")])`` and the LTL3-only
   ``monitor_automaton(f)`` for the bounded rules at n = 1000 (and 500), and
   two past-time rules (issue 36's window target).
2. **Overhead of the LTLf half**: ``ltlmon.monitor(f)`` against
   ``monitor_automaton(f)`` on every formula of the literature set and of the
   families below: the worst ratio, and every formula over 1.5x + 0.5 s.
3. **DFA scaling**: ``translate(f, "dfa")`` and MONA (ltlf2dfa's LTLf-to-MONA
   encoding, run by ``tests/mona_oracle.py``) on bounded response, bounded
   invariance, ``X[n] a``, ``G(a -> X[n] b)``, conjunctions of untils and
   Declare templates over several activities: states and seconds of both.
   MONA's states are its DFA's, counted as ltlmon counts (its dummy first
   letter's state dropped, the empty trace free): equal sizes mean both
   found the minimal DFA.

Each measurement runs in a child forked from a warm parent (the parser
built, nothing translated) and is stopped after ``--limit`` seconds; a
family stops at its first timeout.  MONA is an oracle for this script only;
ltlmon never calls it.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import ltlmon
from bounded_and_parsing import timed

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from mona_oracle import mona_available, mona_dfa  # noqa: E402  (a test-time oracle)

LITERATURE = ROOT / "tests" / "data" / "literature.ltl"


class _Sized:
    """What ``timed`` reports: the states of whatever was built."""

    def __init__(self, states: int):
        self.states = states

    def num_states(self) -> int:
        return self.states


def build_monitor(text: str) -> _Sized:
    return _Sized(ltlmon.monitor(text).num_states)


def build_cost_model(text: str) -> _Sized:
    model = ltlmon.CostModel([ltlmon.Rule("rule", text, at_end="charge")])
    return _Sized(model.monitors[0].num_states)


def build_ltl3(text: str) -> _Sized:
    return _Sized(ltlmon.monitor_automaton(text).num_states())


def build_dfa(text: str) -> _Sized:
    return _Sized(ltlmon.translate(text, "dfa").num_states())


def build_mona(text: str, limit: float) -> _Sized:
    return _Sized(mona_dfa(text, timeout=limit).minimal_size_ignoring_empty_trace())


def cell(result) -> str:
    seconds, states = result
    if seconds is None:
        return f"{states:>16}"
    return f"{states:>7} {seconds:7.2f}s"


# -- 1. targets ----------------------------------------------------------------------
TARGETS = ["G(req -> F[0..1000] ack)", "G(a -> G[1..1000] !b)", "X[1000] a", "G(a -> X[500] b)",
           "G(a -> !Y O[0..1000] a)", "G(grant -> (!deny S req))"]  # the last two: past time


def targets(limit: float) -> None:
    print("\n## 1. building what users call (states, seconds; target <= 2 s)\n")
    print(f"{'formula':28} {'ltlmon.monitor':>16} {'CostModel charge':>16} {'monitor_automaton':>17}")
    for text in TARGETS:
        row = [timed(limit, fn, text) for fn in (build_monitor, build_cost_model, build_ltl3)]
        print(f"{text:28} " + " ".join(cell(r) for r in row))


# -- 2. overhead of the LTLf half ----------------------------------------------------------
def overhead(limit: float, formulas: list[str]) -> None:
    print(f"\n## 2. ltlmon.monitor(f) against monitor_automaton(f), {len(formulas)} formulas\n")
    worst, over, total = (0.0, ""), [], [0.0, 0.0]
    for text in formulas:
        both, ltl3 = timed(limit, build_monitor, text), timed(limit, build_ltl3, text)
        if both[0] is None or ltl3[0] is None:
            print(f"  not measured: {text} (monitor {both[1]}, monitor_automaton {ltl3[1]})")
            continue
        total[0] += both[0]
        total[1] += ltl3[0]
        ratio = both[0] / max(ltl3[0], 1e-3)
        if ratio > worst[0]:
            worst = (ratio, f"{text} ({both[0]:.3f} s vs {ltl3[0]:.3f} s)")
        if both[0] > 1.5 * ltl3[0] + 0.5:
            over.append(f"{text}: {both[0]:.2f} s vs {ltl3[0]:.2f} s")
    print(f"total: monitor {total[0]:.2f} s, monitor_automaton {total[1]:.2f} s "
          f"({total[0] / max(total[1], 1e-9):.2f}x)")
    print(f"largest ratio: {worst[0]:.2f}x, {worst[1]}")
    print(f"over 1.5x + 0.5 s: {len(over)}" + "".join(f"\n  {line}" for line in over))


# -- 3. DFA scaling ------------------------------------------------------------------
def conj_untils(k: int) -> str:
    return " & ".join(f"(p{2 * i} U p{2 * i + 1})" for i in range(k))


DECLARE = {  # the Declare templates as LTLf (van der Aalst, Pesic & Schonenberg 2009)
    "response": "G({a} -> F {b})",
    "precedence": "(!{b} U {a}) | G !{b}",
    "succession": "G({a} -> F {b}) & ((!{b} U {a}) | G !{b})",
    "chain response": "G({a} -> X {b})",
    "chain precedence": "G(X {b} -> {a})",
    "alternate response": "G({a} -> X(!{a} U {b}))",
    "not coexistence": "!(F {a} & F {b})",
    "responded existence": "F {a} -> F {b}",
}


def declare_model(k: int) -> str:
    """Every template once over a ring of ``k`` activities (a0 -> a1 -> ... -> a0),
    the templates taken in turn: a process model of ``k`` constraints."""
    names = list(DECLARE.values())
    parts = [names[i % len(names)].format(a=f"a{i}", b=f"a{(i + 1) % k}") for i in range(k)]
    return " & ".join(f"({p})" for p in parts)


FAMILIES = {
    "G(req -> F[0..n] ack)": (lambda n: f"G(req -> F[0..{n}] ack)", [5, 10, 15, 20, 50, 100, 1000]),
    "G(a -> G[1..n] !b)": (lambda n: f"G(a -> G[1..{n}] !b)", [5, 10, 15, 20, 50, 100, 1000]),
    "X[n] a": (lambda n: f"X[{n}] a", [5, 10, 15, 20, 50, 100, 1000]),
    "G(a -> X[n] b)": (lambda n: f"G(a -> X[{n}] b)", [2, 4, 6, 8, 10, 12]),
    "(p0 U p1) & ... (n untils)": (conj_untils, [1, 2, 4, 6, 8]),
    "Declare model, n constraints": (declare_model, [2, 4, 6, 8, 10]),
}


def scaling(limit: float, quick: bool) -> None:
    print("\n## 3. DFA: ltlmon translate(f, 'dfa') and MONA (states, seconds)\n")
    for name, (make, sizes) in FAMILIES.items():
        print(f"{name}")
        print(f"  {'n':>5} {'ltlmon':>16} {'MONA':>16}")
        stopped = {"ltlmon": False, "mona": False}
        for n in sizes[:3] if quick else sizes:
            text = make(n)
            row = []
            for tool, fn, extra in (("ltlmon", build_dfa, ()), ("mona", build_mona, (limit,))):
                if stopped[tool]:
                    row.append((None, "-"))
                    continue
                result = timed(limit, fn, text, *extra)
                stopped[tool] = result[0] is None
                row.append(result)
            same = "" if None in (row[0][0], row[1][0]) or row[0][1] == row[1][1] else "  SIZES DIFFER"
            print(f"  {n:5d} {cell(row[0])} {cell(row[1])}{same}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limit", type=float, default=10.0, help="seconds per measurement")
    ap.add_argument("--quick", action="store_true", help="small sizes only, a few literature formulas")
    args = ap.parse_args()
    if not mona_available():
        sys.exit("this benchmark needs MONA (apt-get install mona) and ltlf2dfa (pip install ltlf2dfa)")
    ltlmon.parse("a")  # the parser is built once, outside the timings
    print(f"ltlmon {ltlmon.__file__}; limit {args.limit:g} s per measurement; {time.strftime('%Y-%m-%d')}")
    targets(args.limit)
    formulas = [line.strip() for line in LITERATURE.read_text().splitlines()
                if line.strip() and not line.startswith("#")]
    formulas += [make(n) for make, sizes in FAMILIES.values() for n in sizes if n <= 100]
    overhead(args.limit, formulas[:10] if args.quick else formulas)
    scaling(args.limit, args.quick)


if __name__ == "__main__":
    main()
