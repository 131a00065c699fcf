"""Nightly equivalence sweep: random formulas x every automaton type, each checked by Spot.

Usage: python benchmarks/equivalence_sweep.py [--n 10000] [--start 0] [--limit 20]
                                             [--types tgba,tba,buchi,ldba,monitor]

Not part of the test suite (10,000 formulas take hours).  Formula ``i`` of
the sweep is fixed: the formulas cycle through :data:`CONFIGS` (atom counts
and tree sizes of ``spot.randltl``, unsimplified, each configuration with its
own seed), so formula ``i`` is the ``i // len(CONFIGS)``-th of configuration
``i % len(CONFIGS)``, and ``--start S --n N`` runs formulas ``S .. S+N-1``: a
sweep can be split into chunks, or resumed where it stopped, and the chunks
add up to the whole.  Printed: per type, how many automata were checked, how
many are not equivalent (each with its formula and Spot's counterexample
word), how many timed out, and errors; ``--quiet`` drops the progress lines.

Checks, all by Spot (``spottl``, a benchmark-time oracle only):

* ``tgba``, ``tba``, ``buchi``: ``spot.are_equivalent`` of the automaton's
  HOA and the formula; the type's shape too (one acceptance set for ``tba``
  and ``buchi``, state-based acceptance for ``buchi``), counted as wrong
  apart.
* ``ldba``: equivalent, and semi-deterministic (``spot.is_semi_deterministic``).
* ``monitor``: the LTL3 monitor's states that are not *violated* recognise
  the words without a bad prefix of ``f``, the safety closure of ``f``; its
  states that are not *satisfied* recognise the words without a good prefix of
  ``f`` (a bad prefix of ``!f``), the closure of ``!f``.  Both safety languages
  equal the closures exactly when every prefix gets the right verdict.  Each
  closure is built from Spot's TGBA of the formula, its useless SCCs removed
  (``scc_filter``) and every state made accepting.  (Not Spot's own monitor,
  ``translate(g, "monitor", "det")``: in Spot 2.13 it accepts, on 2 of the
  first 1,000 formulas here, prefixes that no word of ``g`` extends: for
  ``g = !(((Fp0 -> X(0)) W p2) | F(p2 | (Gp2 U ((p1 xor p2) xor Fp0))))`` it
  accepts ``!p0 & !p1 & !p2`` forever, though after that first letter ``g`` needs
  ``F p0`` and ``G(p1 <-> F p0)``, so ``p1``.)

Each formula's translations and checks run in a forked child; a type that
takes more than ``--limit`` seconds (translation and check together) is
counted as a timeout, said to be ltlmon's translation's or Spot's check's
(complementing a large nondeterministic automaton can take Spot minutes), the
child is killed, and a fresh child does the formula's remaining types.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import subprocess
import sys
import time
from collections import Counter

import spot

import ltlmon
from ltlmon.algorithms.monitor import Verdict
from ltlmon.automata.automaton import Automaton, Edge

TYPES = ("tgba", "tba", "buchi", "ldba", "monitor")

#: (atoms, (least, largest tree size), seed) of spot.randltl, cycled over
CONFIGS = [
    (2, (5, 15), 101),
    (3, (5, 15), 102),
    (3, (10, 25), 103),
    (4, (10, 25), 104),
    (4, (15, 35), 105),
    (5, (10, 25), 106),
    (5, (20, 40), 107),
    (6, (15, 30), 108),
]


def formulas(start: int, n: int) -> list[str]:
    """Formulas ``start .. start+n-1`` of the sweep (see the module's docstring)."""
    if n <= 0:
        return []
    k = len(CONFIGS)
    last = start + n - 1
    per_config = []
    for c, (atoms, size, seed) in enumerate(CONFIGS):
        count = (last - c) // k + 1 if last >= c else 0      # formulas i <= last with i % k == c
        gen = spot.randltl(atoms, count, seed=seed, tree_size=size, simplify=0)
        per_config.append([str(f) for f in gen] if count else [])
    return [per_config[i % k][i // k] for i in range(start, start + n)]


def _safety_hoa(machine, drop: Verdict) -> str:
    """HOA of the monitor's states whose verdict is not ``drop``, all accepting."""
    keep = [q for q, v in enumerate(machine.verdicts) if v is not drop]
    if not keep:     # one state without edges: the empty language
        return Automaton(machine.alphabet, [[]], num_sets=0).to_str("hoa")
    number = {q: i for i, q in enumerate(keep)}
    edges = [[Edge(number[t], g) for g, t in machine.delta[q] if t in number] for q in keep]
    return Automaton(machine.alphabet, edges, num_sets=0).to_str("hoa")


def closure(g):
    """The words all of whose prefixes some word of ``g`` extends: Spot's TGBA of ``g``
    without its useless SCCs, every state accepting (König: an infinite run exists
    when every prefix has one, the automaton being finitely branching)."""
    aut = spot.scc_filter(spot.translate(g), True)
    aut.set_acceptance(0, spot.acc_code("t"))
    return aut


def translate(text: str, kind: str):
    """ltlmon's automaton of ``text`` of type ``kind``."""
    return ltlmon.translate(text, kind)


def check(text: str, kind: str, aut) -> tuple[str, str]:
    """``(verdict, detail)`` of ``aut``, ltlmon's automaton of ``text`` of type ``kind``:
    verdict "ok", "inequivalent" (detail: a word) or "wrong type"."""
    f = spot.formula(text)
    if kind == "monitor":
        for drop, g in ((Verdict.VIOLATED, f), (Verdict.SATISFIED, spot.formula.Not(f))):
            ours = spot.automaton(_safety_hoa(aut, drop))
            theirs = closure(g)
            if not spot.are_equivalent(ours, theirs):
                side = "not-violated" if drop is Verdict.VIOLATED else "not-satisfied"
                return "inequivalent", f"{side} states: {ours.exclusive_word(theirs)}"
        return "ok", ""
    theirs = spot.automaton(aut.to_hoa())
    if not spot.are_equivalent(theirs, f):
        return "inequivalent", str(theirs.exclusive_word(spot.translate(f)))
    if kind in ("tba", "buchi", "ldba") and aut.num_sets != 1:
        return "wrong type", f"{aut.num_sets} acceptance sets"
    if kind == "buchi" and not theirs.is_sba():
        return "wrong type", "not state-based"
    if kind == "ldba" and not spot.is_semi_deterministic(theirs):
        return "wrong type", "not semi-deterministic"
    return "ok", ""


def _child(text: str, kinds: list[str], conn) -> None:
    for kind in kinds:
        t0 = time.perf_counter()
        stage = "ltlmon"
        try:
            aut = translate(text, kind)
            conn.send((kind, "translated", f"{aut.num_states()} states", time.perf_counter() - t0))
            stage = "Spot's check"
            verdict, detail = check(text, kind, aut)
        except BaseException as exc:  # report, never hang the parent
            message = " ".join(str(exc).split())[:120]
            verdict, detail = "error", f"{stage}: {exc.__class__.__name__}: {message}"
        conn.send((kind, verdict, detail, time.perf_counter() - t0))
    conn.close()


def run_formula(text: str, kinds: list[str], limit: float) -> list[tuple[str, str, str, float]]:
    """``(type, verdict, detail, seconds)`` for each type of ``kinds``; a timeout says
    whether ltlmon's translation or Spot's check ran out of time."""
    ctx = mp.get_context("fork")
    results = []
    todo = list(kinds)
    while todo:
        parent, child = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_child, args=(text, todo, child))
        proc.start()
        child.close()
        started = time.perf_counter()
        translated = None
        while todo:
            try:
                ready = parent.poll(max(0.0, limit - (time.perf_counter() - started)))
                got = parent.recv() if ready else None
            except EOFError:
                got = (todo[0], "error", "child crashed", 0.0)
                ready = True
            if not ready:
                what = (f"Spot's check > {limit:g} s (translated: {translated})" if translated
                        else f"translation > {limit:g} s")
                results.append((todo.pop(0), "timeout", what, limit))
                break
            if got[1] == "translated":
                translated = got[2]
                continue
            results.append(got)
            todo.remove(got[0])
            started, translated = time.perf_counter(), None
            if got[2] == "child crashed":
                break
        if proc.is_alive():
            proc.kill()
        proc.join()
        parent.close()
    return results


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=10000, help="how many formulas")
    ap.add_argument("--start", type=int, default=0, help="index of the first formula")
    ap.add_argument("--limit", type=float, default=20.0, help="seconds per formula and type")
    ap.add_argument("--types", default=",".join(TYPES))
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    args = ap.parse_args()
    kinds = args.types.split(",")
    unknown = [k for k in kinds if k not in TYPES]
    if unknown:
        ap.error(f"unknown types {', '.join(unknown)}; expected some of {', '.join(TYPES)}")
    print(f"ltlmon ({ltlmon.__file__}) checked by Spot {spot.version()}")
    print("machine load: " + subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    print(f"formulas {args.start} .. {args.start + args.n - 1} of the sweep, types {', '.join(kinds)}, "
          f"{args.limit:g} s per formula and type")
    print("configurations (atoms, tree size, seed), cycled: "
          + "  ".join(f"({a}, {lo}-{hi}, {s})" for a, (lo, hi), s in CONFIGS))
    translate("a U b", "monitor")   # set-up (parser tables) before the children fork
    spot.translate("a U b")
    texts = formulas(args.start, args.n)
    counts: dict[str, Counter] = {k: Counter() for k in kinds}
    seconds: Counter = Counter()
    failures: list[tuple[int, str, str, str, str]] = []
    t0 = time.perf_counter()
    for offset, text in enumerate(texts):
        i = args.start + offset
        for kind, verdict, detail, took in run_formula(text, kinds, args.limit):
            counts[kind][verdict] += 1
            seconds[kind] += took
            if verdict != "ok":
                failures.append((i, kind, verdict, detail, text))
                print(f"  formula {i} {kind}: {verdict} {detail}   {text}", flush=True)
        if not args.quiet and (offset + 1) % 100 == 0:
            print(f"... {offset + 1} formulas, {time.perf_counter() - t0:.0f} s", flush=True)
    elapsed = time.perf_counter() - t0
    print(f"\n{len(texts)} formulas in {elapsed:.0f} s")
    print(f"{'type':8} {'checked':>8} {'ok':>8} {'inequivalent':>13} {'wrong type':>11} {'timeout':>8} "
          f"{'error':>6} {'seconds':>8}")
    for kind in kinds:
        c = counts[kind]
        print(f"{kind:8} {sum(c.values()):8d} {c['ok']:8d} {c['inequivalent']:13d} {c['wrong type']:11d} "
              f"{c['timeout']:8d} {c['error']:6d} {seconds[kind]:8.1f}")
    total = Counter()
    for c in counts.values():
        total.update(c)
    print(f"{'all':8} {sum(total.values()):8d} {total['ok']:8d} {total['inequivalent']:13d} "
          f"{total['wrong type']:11d} {total['timeout']:8d} {total['error']:6d}")
    for verdict in ("inequivalent", "wrong type", "error", "timeout"):
        rows = [r for r in failures if r[2] == verdict]
        if rows:
            print(f"\n{verdict}:")
            for i, kind, _, detail, text in rows:
                print(f"  {i:6d} {kind:8} {text}   ({detail})")
    sys.exit(1 if total["inequivalent"] or total["wrong type"] else 0)


if __name__ == "__main__":
    main()
