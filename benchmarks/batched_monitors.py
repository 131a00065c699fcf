"""Batched monitor stepping: numpy, torch and JAX banks, env·rule steps per second.

Usage: python benchmarks/batched_monitors.py [--envs 1024,4096,16384] [--steps 300]

The 8 rules of ``benchmarks/runtime.py`` (12 atoms in all) over N environments;
one step advances every rule's monitor in every environment.  Rows:

* ``numpy (allocating)``: the step as ``MonitorBank`` did it before (gathers that
  allocate their results; int64 tables), rebuilt here from the same tables, for a
  same-run comparison;
* ``numpy``: ``MonitorBank(rules, n)``; ``torch``: ``backend="torch"`` on the CPU
  (and on the GPU when torch sees one); ``jax``: ``bank_jax.step`` under
  ``jax.jit`` (CPU, or the default device), the letters already on the device.

Each figure is the best of 5 timings of ``--steps`` steps (the shared machine's noise
moves single timings by up to 2x); targets (issue 37):
numpy >= 800 M env·rule steps/s at 4096 envs x 8 rules; torch and JAX on the CPU
within 2x of numpy.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from runtime import RULES  # noqa: E402

from ltlmon.runtime.bank import MonitorBank, bank_tables, _machines  # noqa: E402


def best_of(fn, letters, steps: int, sync=lambda x: x) -> float:
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        out = None
        for i in range(steps):
            out = fn(letters[i % len(letters)])
        sync(out)
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", default="1024,4096,16384")
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args()
    rules = len(RULES)
    print(f"{time.strftime('%Y-%m-%d %H:%M')}, {platform.processor() or platform.machine()}, "
          f"numpy {np.__version__}; {rules} rules; command: python benchmarks/batched_monitors.py")
    print(f"{'backend':24} {'envs':>6} {'M steps/s':>10} {'us/step':>9}")
    print(f"load average at start {' '.join(open('/proc/loadavg').read().split()[:3])}")
    tables = bank_tables(_machines(RULES))
    rates: dict[tuple[int, str], float] = {}
    for envs in [int(e) for e in args.envs.split(",")]:
        rng = np.random.default_rng(0)
        letters = [rng.integers(0, 1 << len(tables["atoms"]), envs) for _ in range(16)]
        rows_of = {}

        def report(name, seconds):
            rates[envs, name] = envs * rules / seconds / 1e6
            print(f"{name:24} {envs:6d} {rates[envs, name]:10.1f} {seconds * 1e6:9.1f}", flush=True)

        # the former step: allocating gathers over int64 tables
        nxt, verdict_at = tables["next"].astype(np.int64), tables["verdict_at"]
        projection = tables["projection"].astype(np.int64)
        rows_of["old"] = np.broadcast_to(tables["offset"].astype(np.int64), (envs, rules)).copy()

        def old(x):
            rows_of["old"] = nxt[rows_of["old"] + projection[x]]
            return verdict_at[rows_of["old"]]

        report("numpy (allocating)", best_of(old, letters, args.steps))
        bank = MonitorBank(RULES, envs)
        report("numpy", best_of(lambda x: bank.step(x, check=False), letters, args.steps))
        try:
            import torch
        except ImportError:
            print("torch: not installed")
        else:
            torch.set_num_threads(1)
            devices = ["cpu"] + (["cuda"] if torch.cuda.is_available() else [])
            for device in devices:
                tbank = MonitorBank(RULES, envs, backend="torch", device=device)
                on = [torch.as_tensor(x, device=device) for x in letters]
                sync = (lambda out: torch.cuda.synchronize()) if device == "cuda" else (lambda out: out)
                report(f"torch ({device})", best_of(lambda x: tbank.step(x, check=False), on, args.steps, sync))
        try:
            import jax
            import jax.numpy as jnp
        except ImportError:
            print("jax: not installed")
        else:
            from ltlmon.runtime import bank_jax

            jt = bank_jax.tables(RULES)
            state = {"rows": bank_jax.initial_rows(jt, envs)}
            jstep = jax.jit(bank_jax.step)
            on = [jnp.asarray(x, dtype=jnp.int32) for x in letters]

            def jax_step(x):
                state["rows"], verdicts = jstep(jt, state["rows"], x)
                return verdicts

            jax_step(on[0]).block_until_ready()  # compile outside the timing
            report(f"jax ({jax.default_backend()}, jit)",
                   best_of(jax_step, on, args.steps, lambda out: out.block_until_ready()))

    if 4096 in {envs for envs, _ in rates}:
        numpy_rate = rates[4096, "numpy"]
        verdict = "met" if numpy_rate >= 800 else "NOT met"
        print(f"targets at 4096 envs: numpy {numpy_rate:.0f} M/s (>= 800: {verdict}); "
              + "; ".join(f"{name} {numpy_rate / rate:.2f}x slower than numpy "
                          f"(<= 2x: {'met' if numpy_rate / rate <= 2 else 'NOT met'})"
                          for (envs, name), rate in rates.items()
                          if envs == 4096 and name.startswith(("torch (cpu", "jax (cpu"))))


if __name__ == "__main__":
    main()
