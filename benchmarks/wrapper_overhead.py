"""LTLCostWrapper overhead: env steps/s with and without the wrapper, in one run.

Usage: python benchmarks/wrapper_overhead.py [zones_steps] [driving_steps]
Same actions, same seeds, interleaved repetitions (best of 5) so that the
machine's load affects both sides alike.  Targets: <= 2% on Zones, <= 1% on
the driving config.
"""

from __future__ import annotations

import sys
import time

import gymnasium as gym
import numpy as np

import ltlmon_rl  # noqa: F401  (registers the environments)
from ltlmon_rl import LTLCostWrapper
from stepping import steps_per_second


def compare(label: str, make, spec: str, steps: int, repeats: int = 5) -> None:
    bare, wrapped, product = make(), LTLCostWrapper(make(), spec), LTLCostWrapper(make(), spec, observe_automaton=True)
    actions = [bare.action_space.sample() for _ in range(steps)]
    best = {"bare": 0.0, "wrapped": 0.0, "observe_automaton": 0.0}
    for _ in range(repeats):
        for name, env in (("bare", bare), ("wrapped", wrapped), ("observe_automaton", product)):
            best[name] = max(best[name], steps_per_second(env, actions))
    print(f"{label}: {steps} steps, best of {repeats}")
    for name, value in best.items():
        overhead = 100 * (best["bare"] / value - 1)
        print(f"  {name:18} {value:9.1f} steps/s   overhead {overhead:+5.1f}%")


class _Noop(gym.Env):
    """An environment whose step costs nothing: what remains is the wrapper's own time."""

    observation_space = gym.spaces.Box(-1, 1, (89,), np.float32)
    action_space = gym.spaces.Box(-1, 1, (2,), np.float32)
    propositions = ("green", "yellow", "blue", "magenta", "wall", "goal")

    def __init__(self):
        self.obs = np.zeros(89, np.float32)
        self.state = dict.fromkeys(self.propositions, False)

    def labels(self):
        return dict(self.state)

    def reset(self, seed=None, options=None):
        return self.obs, {}

    def step(self, action):
        return self.obs, 0.0, False, False, {}


def absolute(spec: str, steps: int = 50_000) -> None:
    action = np.zeros(2, np.float32)
    bare = _Noop()
    for observe in (False, True):
        env = LTLCostWrapper(_Noop(), spec, observe_automaton=observe)
        env.reset()
        best_wrapped = best_bare = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(steps):
                env.step(action)
            best_wrapped = min(best_wrapped, (time.perf_counter() - t0) / steps)
            t0 = time.perf_counter()
            for _ in range(steps):
                bare.step(action)
            best_bare = min(best_bare, (time.perf_counter() - t0) / steps)
        print(f"  wrapper time per step ({'observe_automaton' if observe else 'costs only'}): "
              f"{(best_wrapped - best_bare) * 1e6:.2f} µs")


if __name__ == "__main__":
    print("LTLCostWrapper on a no-op env, specs/zones.toml (2 rules, 6 propositions):")
    absolute("specs/zones.toml")
    zones_steps = int(sys.argv[1]) if len(sys.argv) > 1 else 5000
    driving_steps = int(sys.argv[2]) if len(sys.argv) > 2 else 150
    compare("Zones (ltlmon_rl/Zones-v0, specs/zones.toml)", lambda: gym.make("ltlmon_rl/Zones-v0"),
            "specs/zones.toml", zones_steps)
    try:
        from ltlmon_rl.envs.driving import make_driving_env
    except ImportError as err:
        print(f"driving skipped: {err}")
    else:
        compare("driving (highway, specs/driving.toml)", lambda: make_driving_env("highway"),
                "specs/driving.toml", driving_steps, repeats=3)
