"""CPU time of PPO-LTL vs stable-baselines3's own PPO with the same preset, on Zones.

Usage: python benchmarks/training_overhead.py [rollouts] [warmup] [repeats]   (defaults 40, 2, 3)

Target (issue 12): PPO-LTL at most 3% over SB3's PPO; the paper reports +4%
(235.3 s vs 226.3 s for 200k steps).  All learners use the default Zones preset
(``ltlmon_rl/presets/zones.toml``: 8 envs in a DummyVecEnv, VecNormalize on
observations and reward, n_steps 256 (2048 steps per rollout), batch 256, 10
epochs, 64x64 networks):

* ``sb3-ppo``: SB3's ``PPO`` on the bare Zones envs (no monitors, no cost critic);
* ``ppo``: ours with the multipliers off (monitors measured, cost head trained);
* ``ppo-ltl``: PPO-LTL (monitors, automaton state in the observation, shared
  cost critic, per-rule multipliers), built by ``ltlmon_rl.runs.build.build_model``.

On this shared 2-core VM the speed of the same run drifts by 10-30% from one
minute to the next, so separate runs one after another cannot resolve 3%.  The
three learners therefore live in one process and train in turn, one rollout
each (``learn(2048, reset_num_timesteps=False)``: SB3's whole loop, collection,
training, logging), for ``rollouts`` rounds after ``warmup`` untimed ones; each
learner's ``time.process_time`` is summed over its own turns, so all three see
the same machine.  Env and model construction (imports, the monitors' build)
are a one-off outside the comparison.  The learners' behaviour also moves the
env's cost (goals reached, resets: two SB3 PPOs with other seeds differed by
2.5%), so the whole comparison is repeated with seeds 0, 1, 2, ... and the
median of the per-repeat overheads is reported.
"""

from __future__ import annotations

import sys
import tempfile
import time


def _sb3_ppo(seed: int = 0):
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from ltlmon_rl.registry import ENVS, load_preset

    preset = load_preset("zones")
    algo = {k: v for k, v in preset["algo"].items() if k not in ("cost_critic", "lambda_lr")}
    norm = preset["normalize"]
    venv = DummyVecEnv([lambda: Monitor(ENVS["zones"].make(None)) for _ in range(preset["n_envs"])])
    venv = VecNormalize(venv, norm_obs=norm["observations"], norm_reward=norm["reward"], clip_obs=norm["clip_obs"],
                        gamma=algo["gamma"])
    return PPO("MlpPolicy", venv, seed=seed, verbose=0, **algo)


def _ours(method: str, out: str, seed: int = 0):
    from stable_baselines3.common.logger import configure

    from ltlmon_rl.runs.config import RunConfig
    from ltlmon_rl.runs.build import build_model

    model = build_model(RunConfig(env="zones", method=method, seed=seed))
    model.set_logger(configure(out, ["csv"]))  # as train() logs
    return model


def _compare(rollouts: int, warmup: int, seed: int) -> dict[str, float]:
    """CPU seconds of each learner over ``rollouts`` turns, all learners seeded ``seed``."""
    with tempfile.TemporaryDirectory() as out:
        learners = {"sb3-ppo": _sb3_ppo(seed), "ppo": _ours("ppo", out + "/ppo", seed),
                    "ppo-ltl": _ours("ppo-ltl", out + "/ltl", seed)}
        cpu = dict.fromkeys(learners, 0.0)
        for round_ in range(warmup + rollouts):
            # rotate the order so that no learner always follows the same one
            names = list(learners)
            names = names[round_ % 3:] + names[:round_ % 3]
            for name in names:
                model = learners[name]
                start = time.process_time()
                model.learn(model.n_steps * model.n_envs, reset_num_timesteps=False)
                if round_ >= warmup:
                    cpu[name] += time.process_time() - start
        for model in learners.values():
            model.get_env().close()
    return cpu


def main() -> None:
    import statistics

    import torch

    rollouts = int(sys.argv[1]) if len(sys.argv) > 1 else 40
    warmup = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    torch.set_num_threads(1)
    runs = [_compare(rollouts, warmup, seed) for seed in range(repeats)]
    steps = rollouts * 2048
    print(f"Zones, default preset, {rollouts} rollouts of 2048 steps ({steps} steps) per learner after {warmup} "
          f"warm-up rollouts, the learners taking turns in one process; {repeats} repeats (seeds 0..{repeats - 1}):")
    for name in runs[0]:
        seconds = [r[name] for r in runs]
        print(f"  {name:8} {', '.join(f'{x:.1f}' for x in seconds)} s CPU   "
              f"{steps / statistics.median(seconds):6.0f} steps per CPU second (median)")
    for name, what in (("ppo-ltl", "PPO-LTL"), ("ppo", "PPO (costs measured)")):
        overheads = [100 * (r[name] / r["sb3-ppo"] - 1) for r in runs]
        print(f"{what} vs SB3 PPO: {statistics.median(overheads):+.1f}% CPU time (median; per repeat "
              f"{', '.join(f'{x:+.1f}%' for x in overheads)})")
    print(f"command: python benchmarks/training_overhead.py {rollouts} {warmup} {repeats}")


if __name__ == "__main__":
    main()
