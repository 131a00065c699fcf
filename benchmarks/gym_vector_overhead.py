"""LTLCostVectorWrapper overhead per vector step, relative to the vector env's own step (Zones, 16 envs).

Usage: python benchmarks/gym_vector_overhead.py [num_envs] [steps] [repeats]

A ``gymnasium.vector.SyncVectorEnv`` of ``num_envs`` Zones envs
(``gymnasium.make("ltlmon_rl/Zones-v0")``, 1000-step episodes, so autoresets
happen) with the rules of ``specs/zones.toml``, bare and under the wrapper in
its configurations: labels from ``infos["labels"]`` (the Zones env reports
them), with and without the per-rule info dicts, with ``observe_automaton``,
and with the env's own ``labels()`` called on each sub-env (``labeler="self"``).
The same actions from the same seeds; the variants take turns, ``repeats``
times, and the best (smallest) time per vector step of each is kept, measured
in process CPU time (one thread), so that other processes on the machine weigh
little.  Target (issue 37): overhead <= 10% at 16 envs.

A second table times the wrapper alone: the same wrapper on a vector env of
no-op envs (steps that cost nothing, labels in info), minus that bare vector env,
in microseconds per vector step.
"""

from __future__ import annotations

import os
import platform
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from gymnasium.vector import SyncVectorEnv  # noqa: E402

import ltlmon_rl  # noqa: E402,F401  (registers the environments)
from ltlmon_rl.wrappers.gym_vector import LTLCostVectorWrapper  # noqa: E402

SPEC = "specs/zones.toml"


def cpu_per_step(venv, actions: np.ndarray, seed: int = 0) -> tuple[float, float]:
    """(CPU seconds, wall seconds) per vector step over ``actions`` from ``reset(seed)``."""
    venv.reset(seed=seed)
    c0, w0 = time.process_time(), time.perf_counter()
    for a in actions:
        venv.step(a)
    return (time.process_time() - c0) / len(actions), (time.perf_counter() - w0) / len(actions)


def variants(make_vector, with_labeler: bool = True) -> dict[str, object]:
    out = {"bare": make_vector(),
           "costs (info dicts)": LTLCostVectorWrapper(make_vector(), SPEC),
           "costs, info_dicts=False": LTLCostVectorWrapper(make_vector(), SPEC, info_dicts=False),
           "observe_automaton": LTLCostVectorWrapper(make_vector(), SPEC, observe_automaton=True)}
    if with_labeler:
        out['labeler="self"'] = LTLCostVectorWrapper(make_vector(), SPEC, labeler="self")
    return out


def compare(num_envs: int, steps: int, repeats: int) -> None:
    def make():
        return SyncVectorEnv([lambda: gym.make("ltlmon_rl/Zones-v0") for _ in range(num_envs)])

    envs = variants(make)
    rng = np.random.default_rng(0)
    space = envs["bare"].action_space
    actions = rng.uniform(space.low, space.high, size=(steps, *space.shape)).astype(space.dtype)
    for venv in envs.values():  # warm-up
        cpu_per_step(venv, actions[:20])
    best = {name: (float("inf"), float("inf")) for name in envs}
    for _ in range(repeats):
        for name, venv in envs.items():
            cpu, wall = cpu_per_step(venv, actions)
            best[name] = (min(best[name][0], cpu), min(best[name][1], wall))
    bare_cpu, bare_wall = best["bare"]
    print(f"Zones (ltlmon_rl/Zones-v0, {SPEC}), SyncVectorEnv of {num_envs} envs, {steps} vector steps "
          f"({steps * num_envs} env steps), best of {repeats}:")
    print(f"  {'':26} {'CPU/step':>10} {'overhead':>9}   {'wall/step':>10} {'overhead':>9}")
    for name, (cpu, wall) in best.items():
        print(f"  {name:26} {cpu * 1e6:8.1f}us {100 * (cpu / bare_cpu - 1):+8.1f}%   "
              f"{wall * 1e6:8.1f}us {100 * (wall / bare_wall - 1):+8.1f}%")
    for venv in envs.values():
        venv.close()


class _Noop(gym.Env):
    """A Zones-shaped env whose step costs nothing and reports its labels in info."""

    observation_space = gym.spaces.Box(-1, 1, (89,), np.float32)
    action_space = gym.spaces.Box(-1, 1, (2,), np.float32)
    propositions = ("green", "yellow", "blue", "magenta", "wall", "goal")

    def __init__(self):
        self.obs = np.zeros(89, np.float32)
        self.state = dict.fromkeys(self.propositions, False)
        self.t = 0

    def labels(self):
        return dict(self.state)

    def reset(self, seed=None, options=None):
        self.t = 0
        return self.obs, {"labels": self.labels()}

    def step(self, action):
        self.t += 1
        return self.obs, 0.0, False, self.t >= 1000, {"labels": self.labels()}


def absolute(num_envs: int, steps: int, repeats: int) -> None:
    def make():
        return SyncVectorEnv([_Noop for _ in range(num_envs)])

    envs = variants(make)
    actions = np.zeros((steps, num_envs, 2), np.float32)
    best = {name: float("inf") for name in envs}
    for _ in range(repeats):
        for name, venv in envs.items():
            best[name] = min(best[name], cpu_per_step(venv, actions)[0])
    print(f"the wrapper alone (on a SyncVectorEnv of {num_envs} no-op envs, {steps} vector steps, "
          f"best of {repeats}):")
    for name, value in best.items():
        if name != "bare":
            print(f"  {name:26} {(value - best['bare']) * 1e6:8.1f}us per vector step")
    print(f"  (the bare no-op SyncVectorEnv itself: {best['bare'] * 1e6:.1f}us per vector step)")


if __name__ == "__main__":
    num_envs = int(sys.argv[1]) if len(sys.argv) > 1 else 16
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 400
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 7
    print(f"python {platform.python_version()}, numpy {np.__version__}, gymnasium {gym.__version__}, "
          f"{os.cpu_count()} CPUs; load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    absolute(num_envs, 3000, repeats)
    compare(num_envs, steps, repeats)
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
