"""CPU time of PPO-LTL vs stable-baselines3's own PPO with the same preset, on Zones.

Usage: python benchmarks/training_overhead.py [steps] [repeats]   (defaults 100000, 5)

Target (issue 12): PPO-LTL at most 3% over SB3's PPO; the paper reports +4%
(235.3 s vs 226.3 s for 200k steps).  Both trainers use the default Zones preset
(``ltlmon_rl/presets/zones.toml``: 8 envs in a DummyVecEnv, VecNormalize on
observations and reward, n_steps 256, batch 256, 10 epochs, 64x64 networks):

* ``sb3-ppo``: SB3's ``PPO`` on the bare Zones envs (no monitors, no cost critic);
* ``ppo``: our trainer, multipliers off (monitors measured, cost head trained);
* ``ppo-ltl``: PPO-LTL (monitors, automaton state in the observation, shared
  cost critic, per-rule multipliers), through ``ltlmon_rl.training.train``.

On this shared 2-core VM the same run's CPU time varies by 10-30% from one
minute to the next, so runs one after another cannot resolve 3%.  Each repeat
therefore runs SB3's PPO and one of ours *at the same time*, each pinned to its
own core (swapped every repeat), so that both see the machine's state of the
moment; each measures ``time.process_time`` (its own CPU time, env construction
included).  Reported: the median over repeats of the per-pair ratio.
"""

from __future__ import annotations

import multiprocessing
import os
import statistics
import sys
import tempfile
import time


def _sb3_ppo(steps: int) -> None:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from ltlmon_rl.registry import ENVS, load_preset

    torch.set_num_threads(1)
    preset = load_preset("zones")
    algo = {k: v for k, v in preset["algo"].items() if k not in ("cost_critic", "lambda_lr")}
    norm = preset["normalize"]
    venv = DummyVecEnv([lambda: Monitor(ENVS["zones"].make(None)) for _ in range(preset["n_envs"])])
    venv = VecNormalize(venv, norm_obs=norm["observations"], norm_reward=norm["reward"], clip_obs=norm["clip_obs"],
                        gamma=algo["gamma"])
    PPO("MlpPolicy", venv, seed=0, verbose=0, **algo).learn(steps)
    venv.close()


def _ours(method: str, steps: int) -> None:
    from ltlmon_rl.training import RunConfig, train

    with tempfile.TemporaryDirectory() as out:
        train(RunConfig(env="zones", method=method, steps=steps, seed=0), out, quiet=True)


TRAINERS = {"sb3-ppo": _sb3_ppo, "ppo": lambda n: _ours("ppo", n), "ppo-ltl": lambda n: _ours("ppo-ltl", n)}


def _timed(name: str, steps: int, core: int, results) -> None:
    os.sched_setaffinity(0, {core})
    c0, w0 = time.process_time(), time.perf_counter()
    TRAINERS[name](steps)
    results.put((name, time.process_time() - c0, time.perf_counter() - w0))


def _pair(a: str, b: str, steps: int, swap: bool) -> dict[str, tuple[float, float]]:
    """CPU and wall time of trainers ``a`` and ``b`` run at the same time on cores 0 and 1."""
    context = multiprocessing.get_context("spawn")
    results = context.Queue()
    cores = (1, 0) if swap else (0, 1)
    procs = [context.Process(target=_timed, args=(name, steps, core, results)) for name, core in zip((a, b), cores)]
    for p in procs:
        p.start()
    out = {}
    for _ in procs:
        name, cpu, wall = results.get()
        out[name] = (cpu, wall)
    for p in procs:
        p.join()
    return out


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    ratios: dict[str, list[float]] = {"ppo-ltl": [], "ppo": []}
    cpu: dict[str, list[float]] = {"sb3-ppo": [], "ppo-ltl": [], "ppo": []}
    wall: dict[str, list[float]] = {"sb3-ppo": [], "ppo-ltl": [], "ppo": []}
    for r in range(repeats):
        for ours in ("ppo-ltl", "ppo"):
            times = _pair("sb3-ppo", ours, steps, swap=r % 2 == 1)
            ratios[ours].append(times[ours][0] / times["sb3-ppo"][0])
            for name, (c, w) in times.items():
                cpu[name].append(c)
                wall[name].append(w)
    print(f"Zones, default preset, {steps} steps, {repeats} repeats; SB3 PPO and ours run at the same time, "
          f"one per core:")
    for name in cpu:
        print(f"  {name:8} median {statistics.median(cpu[name]):6.1f} s CPU "
              f"({', '.join(f'{x:.1f}' for x in cpu[name])}), {steps / statistics.median(wall[name]):5.0f} steps/s")
    for name, what in (("ppo-ltl", "PPO-LTL"), ("ppo", "PPO (costs measured)")):
        print(f"{what} vs SB3 PPO: {100 * (statistics.median(ratios[name]) - 1):+.1f}% CPU time (median of "
              f"per-pair ratios: {', '.join(f'{100 * (x - 1):+.1f}' for x in ratios[name])})")
    print(f"command: python benchmarks/training_overhead.py {steps} {repeats}")


if __name__ == "__main__":
    main()
