"""Time and peak memory of ``ltlmon check`` on a long trace.

Usage: python benchmarks/check_stream.py [LINES]   (default 1,000,000)

Generates a 3-rule spec and a JSON-lines trace of LINES random letters (a
mix of list and object lines, fixed seed) in a temporary directory, then
runs ``python -m ltlmon check`` as a child process on the file and on
stdin, and reports its wall time, its CPU time (user + system) and its peak
resident memory (``os.wait4``'s rusage of that child alone).  Target
(issue 15): at most 3 s and 100 MB for 1M lines.  A bare ``python -c
"import ltlmon"`` is measured too, as the floor.  On a shared machine the
wall time includes waiting for a core; the CPU time does not.
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = """\
name = "bench"
[propositions]
green = "in a green zone"
yellow = "in a yellow zone"
blue = "in a blue zone"
wall = "touching a wall"

[[rules]]
name = "blue-until-green"
formula = "(!blue U green) & F yellow"

[[rules]]
name = "no-wall"
formula = "G !wall"
on_violation = "reset"

[[rules]]
name = "leave-blue"
formula = "G(blue -> X !blue)"
"""
ATOMS = ("green", "yellow", "blue", "wall")


def write_trace(path: Path, lines: int, seed: int = 0) -> None:
    rng = random.Random(seed)
    with path.open("w", encoding="utf-8") as fh:
        for _ in range(lines):
            # walls and blue are rare, so that violations are events, not every step
            true = [a for a, p in zip(ATOMS, (0.3, 0.3, 0.05, 0.01)) if rng.random() < p]
            if rng.random() < 0.5:
                fh.write(json.dumps(true) + "\n")
            else:
                fh.write(json.dumps({a: a in true for a in ATOMS}) + "\n")


def measure(args: list[str], stdin_path: Path | None = None) -> tuple[float, float, float, int, str]:
    """(wall seconds, CPU seconds, peak RSS in MB, exit code, first stdout line after the
    table) of one child process."""
    stdin = stdin_path.open("rb") if stdin_path else subprocess.DEVNULL
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    try:
        t0 = time.perf_counter()
        child = subprocess.Popen([sys.executable, *args], stdin=stdin, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, cwd=ROOT, env=env)
        out = child.stdout.read().decode()
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - t0
    finally:
        if stdin_path:
            stdin.close()
    code = os.waitstatus_to_exitcode(status)
    summary = next((line for line in out.splitlines() if " steps, " in line), out.strip()[-200:])
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024, code, summary


def main() -> None:
    lines = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    with tempfile.TemporaryDirectory() as tmp:
        spec, trace = Path(tmp) / "bench.toml", Path(tmp) / "trace.jsonl"
        spec.write_text(SPEC, encoding="utf-8")
        write_trace(trace, lines)
        size = trace.stat().st_size / 1e6
        print(f"ltlmon check, 3-rule spec, {lines:,} trace lines ({size:.1f} MB), best of 3")
        floor = measure(["-c", "import ltlmon"])
        runs = {
            "file": (["-m", "ltlmon", "check", str(spec), str(trace)], None),
            "stdin": (["-m", "ltlmon", "check", str(spec), "-"], trace),
        }
        for name, (args, stdin) in runs.items():
            results = [measure(args, stdin) for _ in range(3)]
            wall, cpu = min(r[0] for r in results), min(r[1] for r in results)
            rss = max(r[2] for r in results)
            code, summary = results[0][3], results[0][4]
            print(f"  {name:5}  wall {wall:6.2f} s  CPU {cpu:6.2f} s  peak RSS {rss:6.1f} MB  exit {code}")
        print(f"  summary line: {summary}")
        print(f"  floor: python -c 'import ltlmon': wall {floor[0]:.2f} s, CPU {floor[1]:.2f} s, "
              f"peak RSS {floor[2]:.1f} MB")


if __name__ == "__main__":
    main()
