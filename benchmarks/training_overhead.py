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

Each repeat runs the three one after another (alternating, so that machine load
hits them alike) and measures ``time.process_time`` (CPU time of this process,
env construction included); the median over repeats is reported.
"""

from __future__ import annotations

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


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    trainers = {"sb3-ppo": _sb3_ppo, "ppo": lambda n: _ours("ppo", n), "ppo-ltl": lambda n: _ours("ppo-ltl", n)}
    cpu: dict[str, list[float]] = {name: [] for name in trainers}
    wall: dict[str, list[float]] = {name: [] for name in trainers}
    for _ in range(repeats):
        for name, trainer in trainers.items():
            c0, w0 = time.process_time(), time.perf_counter()
            trainer(steps)
            cpu[name].append(time.process_time() - c0)
            wall[name].append(time.perf_counter() - w0)
    median = {name: statistics.median(v) for name, v in cpu.items()}
    print(f"Zones, default preset, {steps} steps, median of {repeats} alternating repeats (CPU time):")
    for name in trainers:
        print(f"  {name:8} {median[name]:7.1f} s CPU  ({', '.join(f'{x:.1f}' for x in cpu[name])})   "
              f"{steps / statistics.median(wall[name]):6.0f} steps/s wall")
    print(f"PPO-LTL vs SB3 PPO: {100 * (median['ppo-ltl'] / median['sb3-ppo'] - 1):+.1f}% CPU time")
    print(f"PPO (costs measured) vs SB3 PPO: {100 * (median['ppo'] / median['sb3-ppo'] - 1):+.1f}% CPU time")
    print(f"command: python benchmarks/training_overhead.py {steps} {repeats}")


if __name__ == "__main__":
    main()
