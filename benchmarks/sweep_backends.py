"""Experiment sweeps on local processes and on Ray: wall time on the same machine, and the same tables.

Usage: python benchmarks/sweep_backends.py [CONFIG] [--jobs 2] [--repeats 1]
       (default CONFIG: experiments/gridworld-smoke.toml, 10 runs: 5 methods x 2 seeds, 12000 steps)

Targets (issue 17): on 2 cores, the 10-run sweep on ``--backend ray`` takes at
most 1.1x the local backend with ``--jobs 2``, and finishes with the same
``table.md`` (less the training-time column, which is a measurement).

Each sweep is the user's command, ``python -m ltlmon_rl experiment CONFIG --backend
B --jobs N --no-cache --out DIR`` in a process of its own, timed from start to exit:
imports, Ray's start-up and shutdown (``--backend ray`` without ``--address``
starts a private Ray with ``jobs`` CPUs), the runs, the table and the plots.  Each
writes into an empty folder with the run cache off, so that each trains every run;
with ``--repeats N`` the order alternates (local, ray, then ray, local, ...) and the
median ratio is reported.  Ray's start-up is also timed on its own, in this
process: importing ray, ``ray.init``, the first (empty) task, ``ray.shutdown``.

Timings are meaningful only on an otherwise idle machine: the load average is
printed before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ltlmon_rl.experiments import Experiment, untimed
from ltlmon_rl.sweep.backends import local_ray_options
from ltlmon_rl.sweep.job import STATUS

ROOT = Path(__file__).resolve().parents[1]


def _load() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def ray_startup(cpus: int) -> dict[str, float]:
    """Seconds to import ray, start a local Ray, run a first empty task, and shut it down."""
    start = time.perf_counter()
    import ray

    imported = time.perf_counter()
    ray.init(**local_ray_options(cpus))
    started = time.perf_counter()
    ray.get(ray.remote(lambda: None).remote())
    first = time.perf_counter()
    ray.shutdown()
    stopped = time.perf_counter()
    return {"import": imported - start, "init": started - imported, "first task": first - started,
            "shutdown": stopped - first}


def sweep(config: str, out: Path, backend: str, jobs: int) -> dict[str, float]:
    """``ltlmon-rl experiment`` on ``backend``: its wall seconds from process start to exit
    (``total``), split into the lead-in before the first run began, the span while runs ran,
    and the tail after the last one ended; ``runs``: the runs' own seconds, summed."""
    command = [sys.executable, "-m", "ltlmon_rl", "experiment", config, "--backend", backend,
               "--jobs", str(jobs), "--no-cache", "--out", str(out)]
    start = time.time()
    subprocess.run(command, check=True, capture_output=True)
    end = time.time()
    begun, ended = [], []
    for run in (out / "runs").iterdir():
        begun.append((run / "config.json").stat().st_mtime)      # written as the run starts
        ended.append(json.loads((run / STATUS).read_text())["time"])   # its final status
    return {"total": end - start, "lead-in": min(begun) - start, "span": max(ended) - min(begun),
            "tail": end - max(ended), "runs": sum(e - b for b, e in zip(begun, ended))}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", default=str(ROOT / "experiments" / "gridworld-smoke.toml"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    os.chdir(ROOT)                 # the configs' spec paths are relative to the checkout
    exp = Experiment.load(args.config)
    runs = len(exp.seeds) * len(exp.methods)
    print(f"{exp.name}: {runs} runs ({len(exp.methods)} methods x {len(exp.seeds)} seeds, {exp.steps} steps each), "
          f"--jobs {args.jobs}, {os.cpu_count()} CPUs, Python {platform.python_version()}")
    print(f"load before: {_load()}")
    startup = ray_startup(args.jobs)
    print("Ray start-up on its own: " + ", ".join(f"{k} {v:.2f} s" for k, v in startup.items())
          + f" (total {sum(startup.values()):.2f} s)")
    ratios, same, parts = [], [], {"local": [], "ray": []}
    with tempfile.TemporaryDirectory() as tmp:
        for repeat in range(args.repeats):
            order = ["local", "ray"] if repeat % 2 == 0 else ["ray", "local"]
            for name in order:
                parts[name].append(sweep(args.config, Path(tmp) / f"r{repeat}" / name / exp.name, name, args.jobs))
            tables = [(Path(tmp) / f"r{repeat}" / name / exp.name / "table.md").read_text() for name in order]
            same.append(untimed(tables[0]) == untimed(tables[1]))
            local, ray = parts["local"][-1], parts["ray"][-1]
            ratios.append(ray["total"] / local["total"])
            print(f"repeat {repeat + 1} ({' then '.join(order)}): " + "; ".join(
                f"{name} {p['total']:.1f} s (lead-in {p['lead-in']:.1f}, runs span {p['span']:.1f}, "
                f"tail {p['tail']:.1f}, run seconds summed {p['runs']:.1f})" for name, p in (("local", local), ("ray", ray)))
                + f"; ray/local x{ratios[-1]:.3f}; table.md {'the same' if same[-1] else 'DIFFERENT'} less the "
                "training-time column")
    ratio = statistics.median(ratios)
    print(f"ray/local: x{ratio:.3f} (median of {len(ratios)}, range x{min(ratios):.3f}-x{max(ratios):.3f}); "
          f"target <= x1.10: {'met' if ratio <= 1.1 else 'MISSED'}")
    median = {name: {k: statistics.median(p[k] for p in parts[name]) for k in parts[name][0]} for name in parts}
    print("medians: " + "; ".join(f"{name}: " + ", ".join(f"{k} {v:.1f} s" for k, v in median[name].items())
                                  for name in median))
    edges = {name: median[name]["lead-in"] + median[name]["tail"] for name in median}
    print(f"Ray's cost outside the runs (lead-in + tail, medians): {edges['ray'] - edges['local']:+.1f} s; "
          f"inside them (run seconds summed): {median['ray']['runs'] / median['local']['runs']:.3f}x local's")
    print(f"tables: {'identical' if all(same) else 'DIFFERENT'} in {sum(same)} of {len(same)} repeats")
    print(f"load after: {_load()}")
    print("command: python benchmarks/sweep_backends.py " + " ".join(sys.argv[1:]))
    return 0 if all(same) else 1


if __name__ == "__main__":
    sys.exit(main())
