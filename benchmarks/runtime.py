"""Monitor runtime speed and memory.

Usage: python benchmarks/runtime.py
* single Monitor.step with an int bitmask, a set of true atoms and a mapping;
* MonitorBank.step for 1, 64 and 1024 environments × 1, 4 and 8 rules,
  reported as env·rule steps per second;
* memory of one monitor (its dense transition table) and of the bank.
Targets: <= 1 µs per bitmask step; >= 50 million env·rule steps/s in batch.
"""

from __future__ import annotations

import sys
import time
import tracemalloc

import numpy as np

from ltlmon import Monitor, MonitorBank

RULES = [
    "G !collision",
    "(!blue U green) & F yellow",
    "G(intersection -> F green)",
    "G(lane_change -> X G[1..5] !lane_change)",
    "G(off_road -> X !off_road)",
    "G !overspeed | F right_lane",
    "G(tailgating -> F[0..3] !tailgating)",
    "(!wall U goal) & G !wall",
]


def per_second(fn, min_time: float = 0.5) -> float:
    """Calls per second of ``fn`` (a callable doing ``n`` steps per call), best of 3."""
    best = 0.0
    for _ in range(3):
        calls, t0 = 0, time.perf_counter()
        while (elapsed := time.perf_counter() - t0) < min_time:
            fn()
            calls += 1
        best = max(best, calls / elapsed)
    return best


def single() -> None:
    m = Monitor(RULES[1])
    rng = np.random.default_rng(0)
    n = 10_000
    masks = [int(x) for x in rng.integers(0, 1 << len(m.atoms), size=n)]
    sets = [{a for i, a in enumerate(m.atoms) if x >> i & 1} for x in masks]
    maps = [{a: bool(x >> i & 1) for i, a in enumerate(m.atoms)} for x in masks]
    print(f"single monitor: {RULES[1]!r}, {m.num_states} states, {len(m.atoms)} atoms")
    for label, letters in (("int bitmask", masks), ("set of atoms", sets), ("mapping", maps)):
        def run(letters=letters):
            m.reset()
            for x in letters:
                m.step(x)
        rate = per_second(run) * n
        print(f"  {label:13} {rate / 1e6:6.2f} M steps/s  = {1e6 / rate:6.3f} µs/step")


def batch() -> None:
    print("MonitorBank.step (env·rule steps per second)")
    print(f"  {'envs':>6} {'rules':>6} {'M steps/s':>10} {'µs/call':>9}")
    rng = np.random.default_rng(1)
    for rules in (1, 4, 8):
        for envs in (1, 64, 1024):
            bank = MonitorBank(RULES[:rules], num_envs=envs)
            letters = rng.integers(0, 1 << len(bank.atoms), size=(64, envs))
            i = [0]

            def run(bank=bank, letters=letters, i=i):
                bank.step(letters[i[0] & 63])
                i[0] += 1
            calls = per_second(run, 0.3)
            print(f"  {envs:6d} {rules:6d} {calls * envs * rules / 1e6:10.2f} {1e6 / calls:9.2f}")


def memory() -> None:
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    monitors = [Monitor(r) for r in RULES]
    after = tracemalloc.take_snapshot()
    used = sum(s.size_diff for s in after.compare_to(before, "filename"))
    tracemalloc.stop()
    tables = sum(sys.getsizeof(m._table) for m in monitors)
    print(f"memory: {len(monitors)} monitors allocate {used / 1024:.1f} KiB while being built and kept; "
          f"their transition tables hold {tables / 1024:.1f} KiB "
          f"({', '.join(str(m.num_states) for m in monitors)} states)")
    bank = MonitorBank(RULES, num_envs=1024)
    print(f"MonitorBank of 8 rules × 1024 envs: tables {bank._next.nbytes / 1024:.1f} KiB, "
          f"state array {bank._rows.nbytes / 1024:.1f} KiB")


if __name__ == "__main__":
    single()
    batch()
    memory()
