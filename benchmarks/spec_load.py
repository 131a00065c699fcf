"""Loading and compiling a spec of thousands of rules.

Usage: python benchmarks/spec_load.py [RULES] [DISTINCT]   (default 5000 rules, 50 distinct formulas)

Writes a spec of RULES rules whose formulas are DISTINCT different ones
(each used RULES/DISTINCT times: the same rule for many zones, robots or
lanes, under different names and weights), then times, in this process:
``load_spec`` (parse and validate), ``Spec.atoms`` and ``CostModel`` (one
monitor per rule), and the same for a spec of RULES rules all different
(``load_spec`` only: compiling thousands of different formulas takes what
each takes).  ``LTLMON_ROOT=/other/checkout`` measures another checkout's
ltlmon (the figures before caching were taken so).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, os.environ.get("LTLMON_ROOT", str(ROOT)))

import ltlmon  # noqa: E402  (after choosing the checkout)

TEMPLATES = ("G !hit{k}", "G(enter{k} -> F leave{k})", "(!blue U green{k}) & F yellow",
             "G(fast{k} -> X !fast{k})", "G(alarm{k} -> F[0..3] ack{k})")


def write_spec(path: Path, rules: int, distinct: int) -> None:
    lines = ['name = "many"']
    for i in range(rules):
        k = i % distinct
        formula = TEMPLATES[k % len(TEMPLATES)].format(k=k)
        lines += ["[[rules]]", f'name = "rule-{i}"', f'formula = "{formula}"', f"weight = {1 + i % 3}", ""]
    path.write_text("\n".join(lines), encoding="utf-8")


def timed(fn):
    t0 = time.perf_counter()
    c0 = time.process_time()
    result = fn()
    return result, time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    rules = int(sys.argv[1]) if len(sys.argv) > 1 else 5000
    distinct = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    print(f"ltlmon from {Path(ltlmon.__file__).parent}")
    with tempfile.TemporaryDirectory() as tmp:
        shared, unique = Path(tmp) / "shared.toml", Path(tmp) / "unique.toml"
        write_spec(shared, rules, distinct)
        write_spec(unique, rules, rules)
        print(f"spec of {rules} rules over {distinct} distinct formulas:")
        spec, wall, cpu = timed(lambda: ltlmon.load_spec(shared))
        print(f"  load_spec          wall {wall:7.2f} s  CPU {cpu:7.2f} s")
        atoms, wall, cpu = timed(lambda: spec.atoms)
        print(f"  Spec.atoms         wall {wall:7.2f} s  CPU {cpu:7.2f} s  ({len(atoms)} atoms)")
        model, wall, cpu = timed(lambda: ltlmon.CostModel(spec.rules))
        print(f"  CostModel          wall {wall:7.2f} s  CPU {cpu:7.2f} s  ({len(model.monitors)} monitors)")
        print(f"spec of {rules} rules, all different:")
        spec, wall, cpu = timed(lambda: ltlmon.load_spec(unique))
        print(f"  load_spec          wall {wall:7.2f} s  CPU {cpu:7.2f} s")
        _, wall, cpu = timed(lambda: spec.atoms)
        print(f"  Spec.atoms         wall {wall:7.2f} s  CPU {cpu:7.2f} s")


if __name__ == "__main__":
    main()
