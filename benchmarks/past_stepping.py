"""Stepping a past-time monitor from Python: ltlmon against reelay.

Usage: python benchmarks/past_stepping.py [--events N]

The target (the past-operators issue): ``Monitor.step`` with a dict letter is at
least 5x as fast as reelay's ``discrete_timed_monitor`` (boolean semantics) on the
same events.  Pairs, each checked to give the same answers on the events before it
is timed (ltlmon's LTL3 verdict of ``G(...)`` is "violated" exactly where reelay's
``historically(...)`` is false):

* ``G(p1 -> O p2)``        vs ``historically(({p1}) -> (once({p2})))``
* ``G(p1 -> O[0..10] p2)`` vs ``historically(({p1}) -> (once[0:10]({p2})))``
* the same two on events with extra keys (a time stamp, a float and a string
  beside p1, p2), as a logger would hand them to reelay; ltlmon's monitor is built
  with ``allow_unknown=True`` to ignore them.

reelay is timed both as ``discrete_timed_monitor`` builds it by default
(``condense=True``: an output only when the value changes) and with
``condense=False`` (an output per event); the ratio is against the faster of the two.
ltlmon with an int bitmask letter is shown for reference.  Each figure is the best of
3 passes over all the events, each pass from a fresh monitor (built outside the
timing; the build times are shown apart), the passes of ltlmon and reelay interleaved.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import random
import subprocess
import sys
import time
from importlib.metadata import version

import reelay

import ltlmon
from ltlmon import Monitor, Verdict

TARGET = 5.0

PAIRS = [
    ("G(p1 -> O p2)", "historically(({p1}) -> (once({p2})))"),
    ("G(p1 -> O[0..10] p2)", "historically(({p1}) -> (once[0:10]({p2})))"),
]


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"{one:.2f} {five:.2f} {fifteen:.2f}"


def header(argv: list[str], events: int) -> None:
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                cwd=here, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, cwd=here, check=True).stdout.strip()
        commit += " (working tree has uncommitted changes)" if dirty else ""
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as info:
            cpu = next(line.split(":", 1)[1].strip() for line in info if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    print(f"# {datetime.datetime.now():%Y-%m-%d %H:%M}, ltlmon {ltlmon.__version__} at {commit}")
    print(f"# command: python benchmarks/{os.path.basename(__file__)} {' '.join(argv)}".rstrip())
    print(f"# python {platform.python_version()}, reelay {version('reelay')}, {platform.platform()}")
    print(f"# cpu: {cpu}, {os.cpu_count()} cores; load average at start {load()}")
    if os.getloadavg()[0] >= 0.5:
        print(f"# NOTE: other processes were running on this {os.cpu_count()}-core machine (load average "
              f"{load()} before this run): the figures are contended and vary from run to run; the passes "
              "are interleaved so that the ratios within one run are fairer than the absolute rates")
    print(f"# {events} random events (p1 true with probability 0.5, p2 with 0.1, seed 2026); "
          f"each figure the best of 3 passes")


def ltlmon_pass(formula: str, letters, allow_unknown: bool):
    """A fresh ltlmon monitor and the pass over ``letters`` to time."""
    step = Monitor(formula, allow_unknown=allow_unknown).step

    def run():
        for x in letters:
            step(x)
    return run


def reelay_pass(pattern: str, events, condense: bool):
    """A fresh reelay monitor and the pass over ``events`` to time."""
    update = reelay.discrete_timed_monitor(pattern=pattern, condense=condense).update

    def run():
        for e in events:
            update(e)
    return run


def best_rates(makers: dict, n: int) -> dict:
    """Events per second of each ``makers[name]()`` pass, best of 3.  The passes are
    interleaved (round 1 of every contender, then round 2, ...), so that a burst of
    load from other processes hits them alike; building a monitor is not timed."""
    best = {name: float("inf") for name in makers}
    for _ in range(3):
        for name, make in makers.items():
            run = make()
            t0 = time.perf_counter()
            run()
            best[name] = min(best[name], time.perf_counter() - t0)
    return {name: n / t for name, t in best.items()}


def build_ms(make) -> float:
    """Milliseconds to build a monitor, best of 3 (ltlmon caches translations: its
    figure is a rebuild)."""
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        make()
        best = min(best, time.perf_counter() - t0)
    return best * 1e3


def check(formula: str, pattern: str, events, allow_unknown: bool) -> tuple[int, int]:
    """Both tools give the same answer on every event, twice: (1) the timed pair as
    timed (ltlmon's step verdict of ``G(f)`` is "violated" exactly where reelay's
    ``historically(...)`` is false; both stay so after the first violation), and
    (2) the body ``f`` alone at each position (ltlmon: the LTLf verdict of
    ``F(f & !X true)`` after each step; reelay: the pattern without its outer
    ``historically``), which is not stuck after a violation.  Returns the first
    violation of (1) and the number of positions where ``f`` is false (so that the
    check is seen not to be vacuous)."""
    m = Monitor(formula, allow_unknown=allow_unknown)
    r = reelay.discrete_timed_monitor(pattern=pattern, condense=False)
    first = -1
    for i, e in enumerate(events):
        ok = m.step(e) is not Verdict.VIOLATED
        if r.update(e)["value"] != ok:
            raise SystemExit(f"{formula} and {pattern} disagree at event {i}")
        if not ok and first < 0:
            first = i
    f = ltlmon.parse(formula)
    assert f.op == "G" and pattern.startswith("historically(") and pattern.endswith(")"), (formula, pattern)
    body = ltlmon.parse(f"F(({f.children[0]}) & !X true)")
    m = Monitor(body, allow_unknown=allow_unknown)
    r = reelay.discrete_timed_monitor(pattern=pattern[len("historically("):-1], condense=False)
    false = 0
    for i, e in enumerate(events):
        m.step(e)
        value = m.finish() is Verdict.SATISFIED
        if r.update(e)["value"] != value:
            raise SystemExit(f"{body} and {pattern[len('historically('):-1]} disagree at event {i}")
        false += not value
    return first, false


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--events", type=int, default=200_000)
    args = parser.parse_args(argv)
    header(argv, args.events)
    rng = random.Random(2026)
    # p2 rarer than p1, so that O[0..10] p2 is often false (11 events without p2: 31 %)
    plain = [{"p1": rng.random() < 0.5, "p2": rng.random() < 0.1} for _ in range(args.events)]
    extra = [{"time": i, "p1": e["p1"], "p2": e["p2"], "speed": 20.0 + (i % 7), "mode": "sport"}
             for i, e in enumerate(plain)]
    masks = [e["p1"] | e["p2"] << 1 for e in plain]  # the atoms in Monitor(...).atoms order, checked below
    results = []
    for formula, pattern in PAIRS:
        assert Monitor(formula).atoms == ("p1", "p2")
        for label, events, unknown in (("dict {p1, p2}", plain, False),
                                       ("dict + 3 extra keys", extra, True)):
            first, false = check(formula, pattern, events, unknown)
            rates = best_rates({
                "ltlmon": lambda: ltlmon_pass(formula, events, unknown),
                "condensed": lambda: reelay_pass(pattern, events, True),
                "per_event": lambda: reelay_pass(pattern, events, False),
            }, len(events))
            ours, condensed, per_event = rates["ltlmon"], rates["condensed"], rates["per_event"]
            theirs = max(condensed, per_event)
            results.append((formula, label, ours / theirs))
            print(f"\n{formula}  vs  reelay {pattern}   [{label}]")
            print(f"  answers equal on all events: first violation at event {first}; the body alone "
                  f"equal too, false at {false} events")
            print(f"  ltlmon Monitor.step(dict)           {ours / 1e6:7.3f} M events/s  {1e6 / ours:7.3f} µs/event")
            print(f"  reelay condense=True (the default)  {condensed / 1e6:7.3f} M events/s  "
                  f"{1e6 / condensed:7.3f} µs/event")
            print(f"  reelay condense=False               {per_event / 1e6:7.3f} M events/s  "
                  f"{1e6 / per_event:7.3f} µs/event")
            print(f"  ratio ltlmon / faster reelay        {ours / theirs:7.2f}x  (target >= {TARGET:g}x: "
                  f"{'met' if ours / theirs >= TARGET else 'NOT met'})")
        print(f"  building a monitor: ltlmon {build_ms(lambda: Monitor(formula)):.1f} ms, reelay "
              f"{build_ms(lambda: reelay.discrete_timed_monitor(pattern=pattern)):.1f} ms (not timed above)")
        bitmask = best_rates({"bitmask": lambda: ltlmon_pass(formula, masks, False)}, len(masks))["bitmask"]
        print(f"  (ltlmon Monitor.step(int bitmask)   {bitmask / 1e6:7.3f} M events/s  "
              f"{1e6 / bitmask:7.3f} µs/event, for reference)")
    print(f"\n# load average at end {load()}")
    worst = min(r for _, _, r in results)
    print(f"# smallest ratio {worst:.2f}x: target >= {TARGET:g}x {'met' if worst >= TARGET else 'NOT met'}")


if __name__ == "__main__":
    main(sys.argv[1:])
