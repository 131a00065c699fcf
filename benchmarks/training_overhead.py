"""Training wall time of PPO vs PPO-LTL on the same env and budget, in one run.

Usage: python benchmarks/training_overhead.py [steps] [repeats]
The paper reports 235.3 s vs 226.3 s for 200k Zones steps (+4%); target <= 2%.
Three trainers, alternating so that machine load hits them alike (best time
of each reported):

* ``sb3-ppo``: stable-baselines3's PPO on the bare Zones env (no monitors,
  no cost critic): the reference the paper's comparison means;
* ``ppo``: our PPOLagrangian with the multipliers off, on the monitored env
  (it measures costs and trains the cost critic, so it isolates what
  observing the automaton and the dual update add);
* ``ppo-ltl``: PPO-LTL (monitors, automaton state in the observation, cost
  critic, per-rule multipliers) with its default separate cost critic;
* ``ppo-ltl-shared``: the same with ``cost_critic="shared"`` (cost heads on the
  reward critic, trained in PPO's value loss: no second training pass).

Run it on an otherwise idle machine.
"""

from __future__ import annotations

import sys
import tempfile
import time


def _sb3_ppo(steps: int) -> None:
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO

    from ltlmon_rl.envs import register_envs

    torch.set_num_threads(1)
    register_envs()
    PPO("MlpPolicy", gym.make("ltlmon_rl/Zones-v0"), seed=0, verbose=0).learn(steps)


def _ours(method: str, steps: int, **algo) -> None:
    from ltlmon_rl.training import RunConfig, train

    config = RunConfig(env="zones", method=method, spec="specs/zones.toml", steps=steps, seed=0, algo=algo)
    with tempfile.TemporaryDirectory() as out:
        train(config, out, quiet=True)


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 20_000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    trainers = {"sb3-ppo": _sb3_ppo, "ppo": lambda n: _ours("ppo", n), "ppo-ltl": lambda n: _ours("ppo-ltl", n),
                "ppo-ltl-shared": lambda n: _ours("ppo-ltl", n, cost_critic="shared")}
    best = dict.fromkeys(trainers, float("inf"))
    for _ in range(repeats):
        for name, trainer in trainers.items():
            t0 = time.perf_counter()
            trainer(steps)
            best[name] = min(best[name], time.perf_counter() - t0)
    print(f"Zones, {steps} steps, best of {repeats}:")
    for name, seconds in best.items():
        print(f"  {name:14} {seconds:8.1f} s   {steps / seconds:7.0f} steps/s")
    print(f"PPO-LTL vs SB3 PPO on the bare env: {100 * (best['ppo-ltl'] / best['sb3-ppo'] - 1):+.1f}%")
    print(f"PPO-LTL vs PPO with costs measured: {100 * (best['ppo-ltl'] / best['ppo'] - 1):+.1f}%")
    print(f"PPO-LTL, shared cost critic, vs SB3 PPO on the bare env: "
          f"{100 * (best['ppo-ltl-shared'] / best['sb3-ppo'] - 1):+.1f}%")


if __name__ == "__main__":
    main()
