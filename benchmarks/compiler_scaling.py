"""How ltlmon's TGBA translation scales on Spot's genltl families, beside Spot.

Usage: python benchmarks/compiler_scaling.py [--limit 2] [--max-n 24] [--families all|issue14|and-gf,...]

For each family (``all``, the default: every LTL pattern of ``spot.gen``, 53
families; ``issue14``: the families of issue 14's table, and u-right and
ccj-alpha, where ltlmon was ahead) and n = 1, 2, ... up to ``--max-n``, both
tools translate the formula to a TGBA in the same run (the two families with
two parameters, ms-example and sejk-f, take n for both).  The seven families
that are lists of formulas from the literature (dac-patterns, eh-patterns,
hkrss-patterns, lily-patterns, p-patterns, sb-patterns, sejk-patterns) are
not scaling families: each of their formulas (1 up to its list's length, not
capped by ``--max-n``) is tried, a failure stops nothing, and their "n" in
the summary is the number of formulas translated within the limit.  Each
translation runs in a forked child
that is killed after ``--limit`` seconds, so a hang cannot stall the script
(the parent translates one formula with each tool first, so that no child
times the tools' one-time set-up, such as ltlmon's parser).
A tool stops at its first n that fails.  Printed per n: seconds and states of
each tool (``-`` once it has stopped), then per family the largest n each
reached.  Last, the translation of formulas over 64 atoms, each checked for
equivalence with the formula by Spot.

Spot (``spottl``) is a benchmark-time oracle only; ltlmon never imports it.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import subprocess
import time

import spot
import spot.gen as gen

import ltlmon

ISSUE14 = ["and-gf", "and-fg", "gf-implies", "gf-equiv", "u-left", "r-left", "gh-r",
           "ms-phi-s", "rv-counter", "u-right", "ccj-alpha"]
#: every LTL pattern of spot.gen, by its genltl name
ALL = [gen.ltl_pattern_name(code) for code in range(gen.LTL_BEGIN, gen.LTL_END)]


def _code(family: str) -> int:
    return getattr(gen, "LTL_" + family.upper().replace("-", "_"))


def list_length(family: str) -> int:
    """How many formulas a list family holds; 0 for a scaling family."""
    return gen.ltl_pattern_max(_code(family))


def pattern(family: str, n: int) -> str:
    """The family's formula for ``n`` in Spot's syntax (which ltlmon reads)."""
    code = _code(family)
    args = (n,) * gen.ltl_pattern_argc(code)
    return str(gen.ltl_pattern(code, *args))


def _ltlmon(text: str):
    t0 = time.perf_counter()
    aut = ltlmon.translate(text, "tgba")
    return time.perf_counter() - t0, aut.num_states(), aut


def _spot(text: str):
    t0 = time.perf_counter()
    aut = spot.translate(spot.formula(text), "TGBA")
    return time.perf_counter() - t0, aut.num_states(), aut


TOOLS = {"ltlmon": _ltlmon, "spot": _spot}


def _child(tool: str, text: str, conn, hoa: bool) -> None:
    try:
        seconds, states, aut = TOOLS[tool](text)
        conn.send((seconds, states))        # what the time limit is about
        if hoa:
            conn.send(aut.to_str("hoa"))
    except BaseException as exc:  # report, never hang the parent
        conn.send(exc.__class__.__name__ + ": " + str(exc)[:200])
    conn.close()


def timed(tool: str, text: str, limit: float, hoa: bool = False) -> tuple[float, int, str] | str:
    """``(seconds, states, hoa)`` of ``tool`` on ``text`` (``hoa`` text only if asked, else
    ""), or why not (a string).  ``limit`` bounds the translation, not the printing of
    the HOA, which for the largest automata here (512 states, 50k edges) takes seconds."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(tool, text, child, hoa))
    proc.start()
    child.close()
    result: tuple | str = f"timeout > {limit:g} s"
    try:
        if parent.poll(limit):
            first = parent.recv()
            result = first if isinstance(first, str) or not hoa else (*first, parent.recv())
            if isinstance(result, tuple) and len(result) == 2:
                result = (*result, "")
    except EOFError:
        result = "crashed"
    if proc.is_alive():
        proc.kill()
    proc.join()
    return result


def cell(result) -> str:
    if result is None:
        return f"{'-':>17}"
    if isinstance(result, str):
        return f"{result[:17]:>17}"
    seconds, states, _ = result
    return f"{seconds:8.3f}s {states:4d} st"


def scaling(families: list[str], limit: float, max_n: int) -> None:
    print(f"TGBA, {limit:g} s per formula, n <= {max_n}; seconds and states per tool")
    summary = []
    for family in families:
        length = list_length(family)
        print(f"\n{family}    e.g. n=2: {pattern(family, 2)[:200]}")
        if length:
            print(f"(a list of {length} formulas: each is tried, \"n\" below counts those translated)")
        print(f"{'n':>3}  {'ltlmon':>17}  {'spot':>17}  ratio")
        best = {tool: 0 for tool in TOOLS}
        alive = dict.fromkeys(TOOLS, True)
        worst_ratio = 0.0
        for n in range(1, (length or max_n) + 1):
            text = pattern(family, n)
            row = {}
            for tool in TOOLS:
                row[tool] = timed(tool, text, limit) if alive[tool] else None
                if isinstance(row[tool], tuple):
                    best[tool] = best[tool] + 1 if length else n
                elif alive[tool] and not length:
                    alive[tool] = False
            ours, theirs = row["ltlmon"], row["spot"]
            ratio = ""
            if isinstance(ours, tuple) and isinstance(theirs, tuple):
                r = ours[1] / max(theirs[1], 1)
                worst_ratio = max(worst_ratio, r)
                ratio = f"{r:5.2f}"
            print(f"{n:3d}  {cell(ours)}  {cell(theirs)}  {ratio}")
            if not any(alive.values()):
                break
        summary.append((family, best["ltlmon"], best["spot"], worst_ratio))
    print(f"\n{'family':24} {'ltlmon n':>8} {'spot n':>7} {'max states ratio':>17}  target met")
    for family, ours, theirs, ratio in summary:
        met = ours >= theirs and ratio <= 1.1
        print(f"{family:24} {ours:8d} {theirs:7d} {ratio:17.2f}  {'yes' if met else 'no'}")
    met = sum(1 for _, ours, theirs, ratio in summary if ours >= theirs and ratio <= 1.1)
    print(f"target met on {met} of {len(summary)} families")


def many_atoms(limit: float) -> None:
    """Formulas over 64 atoms: translated within ``limit``, and equivalent (Spot)?"""
    xs = [f"x{i}" for i in range(62)]
    formulas = [
        "G(req -> F ack) & " + " & ".join(f"G!({a} & {b})" for a, b in zip(xs[::2], xs[1::2])),
        "G((" + " | ".join(xs) + ") -> X(req U ack))",
        "F(" + " & ".join(xs[:32]) + ") & G(" + " | ".join(xs[32:] + ["req", "ack"]) + ")",
    ]
    print(f"\nformulas over 64 atoms, TGBA, {limit:g} s each")
    for text in formulas:
        atoms = len(spot.atomic_prop_collect(spot.formula(text)))
        ours = timed("ltlmon", text, limit, hoa=True)
        theirs = timed("spot", text, limit)
        verdict = ""
        if isinstance(ours, tuple):
            equivalent = spot.are_equivalent(spot.automaton(ours[2]), spot.translate(text))
            verdict = "equivalent" if equivalent else "NOT EQUIVALENT"
        print(f"{atoms} atoms  ltlmon {cell(ours)}  spot {cell(theirs)}  {verdict}   {text[:60]}...")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--limit", type=float, default=2.0, help="seconds per formula and tool")
    ap.add_argument("--max-n", type=int, default=24)
    ap.add_argument("--families", default="all",
                    help="all (every spot.gen LTL pattern), issue14, or a comma-separated list")
    ap.add_argument("--no-atoms", action="store_true", help="skip the formulas over 64 atoms")
    args = ap.parse_args()
    families = {"all": ALL, "issue14": ISSUE14}.get(args.families) or args.families.split(",")
    unknown = [f for f in families if f not in ALL]
    if unknown:
        ap.error(f"unknown families {', '.join(unknown)}; spot.gen has {', '.join(ALL)}")
    print(f"ltlmon ({ltlmon.__file__}) vs Spot {spot.version()}")
    print("machine load: " + subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    # one translation per tool here, before the children fork: they inherit the loaded
    # state (ltlmon builds its Lark parser on first use, 0.06-0.1 s), as they do the imports
    _ltlmon("a U b")
    _spot("a U b")
    scaling(families, args.limit, args.max_n)
    if not args.no_atoms:
        many_atoms(args.limit * 5)


if __name__ == "__main__":
    main()
