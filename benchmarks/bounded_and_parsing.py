"""Parsing long chains and compiling bounded operators: ltlmon beside Spot, same run.

Usage: python benchmarks/bounded_and_parsing.py [--limit SECONDS] [--sizes 10,100,1000]

* parse time of chains of 1,000 and 5,000 conjuncts, disjuncts, and a mix
  (``p0 & ... & p4 | p5 & ... | ...``), ltlmon's ``parse`` against
  ``spot.formula``;
* for ``X[n] a``, ``G(req -> F[0..n] ack)`` and ``G(a -> G[1..n] !b)``: time
  and states of the TGBA (``translate(f, "tgba")``, Spot's ``translate(f,
  "TGBA")``) and of the monitor (``monitor_automaton(f)``, Spot's
  ``translate(f, "monitor", "det")``).  ltlmon's monitor is its LTL3 Moore
  machine; "safety" is its size in Spot's convention (the violated sink
  dropped), the number to compare with Spot's.  n = 10000 is ltlmon alone.

Spot's parser caps bounds at 254, so its formulas are built from ltlmon's
expansion node by node (the same formula).  Each ltlmon measurement stops
after ``--limit`` seconds (reported as ``>limit``).  Spot is an oracle for
this script only; ltlmon never calls it.
"""

from __future__ import annotations

import argparse
import multiprocessing
import time

import ltlmon
from ltlmon.logic import formula as fm

try:
    import spot
except ImportError:  # pragma: no cover - the benchmark still runs without Spot
    spot = None

FAMILIES = {
    "X[n] a": "X[{n}] a",
    "G(req -> F[0..n] ack)": "G(req -> F[0..{n}] ack)",
    "G(a -> G[1..n] !b)": "G(a -> G[1..{n}] !b)",
}


def timed(limit: float, fn, *args):
    """``(seconds, states)`` of ``fn(*args)`` (``states`` is the result's
    ``num_states()``, or None), run in a forked child that is stopped after
    ``limit`` seconds: ``(None, ">limit")``, or ``(None, reason)`` on an error.

    A child per measurement also stops Spot, whose C++ code no signal
    interrupts, and starts every measurement from the same warm parent.
    """
    ctx = multiprocessing.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)

    def child():
        try:
            t0 = time.perf_counter()
            result = fn(*args)
            seconds = time.perf_counter() - t0
            send.send((seconds, result.num_states() if hasattr(result, "num_states") else None))
        except ltlmon.LTLSyntaxError:
            send.send((None, "rejected"))  # the bound is above the parser's cap
        except Exception as err:  # noqa: BLE001 - reported, not hidden
            send.send((None, type(err).__name__))

    proc = ctx.Process(target=child)
    proc.start()
    answer = receive.recv() if receive.poll(limit) else (None, f">{limit:g}s")
    proc.kill()
    proc.join()
    return answer


def safety_states(text: str):
    """ltlmon's monitor, as (its states, its safety automaton's states)."""
    m = ltlmon.monitor_automaton(text)
    return _Pair(m.num_states(), m.safety_automaton().num_states())


class _Pair:
    def __init__(self, states: int, safety: int):
        self.states, self.safety = states, safety

    def num_states(self) -> str:
        return f"{self.states:6d} {self.safety:6d}"


def to_spot(f: fm.Formula):
    """The same formula as a Spot formula, built node by node (no parsing, no bound cap)."""
    build = {
        fm.NOT: lambda k: spot.formula.Not(k[0]), fm.X_OP: lambda k: spot.formula.X(k[0]),
        fm.F_OP: lambda k: spot.formula.F(k[0]), fm.G_OP: lambda k: spot.formula.G(k[0]),
        fm.AND: lambda k: spot.formula.And(k), fm.OR: lambda k: spot.formula.Or(k),
        fm.XOR: lambda k: spot.formula.Xor(*k), fm.IMPLIES: lambda k: spot.formula.Implies(*k),
        fm.EQUIV: lambda k: spot.formula.Equiv(*k), fm.U_OP: lambda k: spot.formula.U(*k),
        fm.R_OP: lambda k: spot.formula.R(*k), fm.W_OP: lambda k: spot.formula.W(*k),
        fm.M_OP: lambda k: spot.formula.M(*k),
    }
    made: dict[fm.Formula, object] = {}
    for node in f.subformulas():
        if node.op == fm.AP:
            made[node] = spot.formula.ap(node.name)
        elif node.op == fm.TRUE_OP:
            made[node] = spot.formula.tt()
        elif node.op == fm.FALSE_OP:
            made[node] = spot.formula.ff()
        else:
            made[node] = build[node.op]([made[c] for c in node.children])
    return made[f]


def fmt(seconds: float | None, reason="", width: int = 8) -> str:
    return f"{seconds:{width}.3f}" if seconds is not None else f"{reason:>{width}}"


def parsing(limit: float) -> None:
    print("== parse time (s) ==")
    print(f"{'chain':28} {'ltlmon':>8} {'spot':>8}")
    for n in (1000, 5000):
        cases = {
            f"{n} conjuncts": " & ".join(f"p{i}" for i in range(n)),
            f"{n} disjuncts": " | ".join(f"p{i}" for i in range(n)),
            f"{n} mixed (5 per &-run)": " | ".join(" & ".join(f"p{i}" for i in range(j, j + 5))
                                                  for j in range(0, n, 5)),
        }
        for name, text in cases.items():
            ours = timed(limit, ltlmon.parse, text)
            theirs = timed(limit, spot.formula, text) if spot else (None, "-")
            print(f"{name:28} {fmt(*ours)} {fmt(*theirs)}", flush=True)


def bounded(limit: float, sizes: list[int]) -> None:
    print("== bounded operators: seconds and states ==")
    print(f"{'formula':28} {'tgba s':>8} {'states':>6} {'spot s':>8} {'states':>6}   "
          f"{'monitor s':>9} {'states':>6} {'safety':>6} {'spot s':>8} {'states':>6}")
    for family, pattern in FAMILIES.items():
        for n in sizes + [10000]:
            text = pattern.format(n=n)
            aut = timed(limit, ltlmon.translate, text, "tgba")
            mon = timed(limit, safety_states, text)
            spot_aut = spot_mon = (None, "-")
            if spot is not None and n != 10000:
                try:
                    g = to_spot(ltlmon.parse(text))
                except ltlmon.LTLError:
                    g = to_spot(ltlmon.parse(pattern.format(n=1000)))  # old parsers cap bounds at 1000
                spot_aut = timed(limit, spot.translate, g, "TGBA")
                spot_mon = timed(limit, spot.translate, g, "monitor", "det")
            print(f"{text:28} {fmt(*aut)} {states(aut, 6)} {fmt(*spot_aut)} {states(spot_aut, 6)}   "
                  f"{fmt(*mon, width=9)} {states(mon, 13)} {fmt(*spot_mon)} {states(spot_mon, 6)}", flush=True)


def states(measured, width: int) -> str:
    seconds, count = measured
    return f"{count if seconds is not None else '-':>{width}}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limit", type=float, default=30.0, help="seconds per ltlmon measurement")
    ap.add_argument("--sizes", default="10,100,1000", help="bounds n compared with Spot")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    ltlmon.parse("a")  # build the parser once, outside the timings
    print(f"ltlmon {ltlmon.__file__}; spot {spot.version() if spot else 'not installed'}; "
          f"limit {args.limit:g} s per measurement")
    parsing(args.limit)
    bounded(args.limit, sizes)


if __name__ == "__main__":
    main()
