"""ZonesEnv speed: env steps per second, single-threaded, random actions.

Usage: python benchmarks/zones_speed.py [steps]
Reports the bare ZonesEnv (physics + labels + observation; resets on wall contact
included), the registered ``ltlmon_rl/Zones-v0`` (with TimeLimit and gymnasium's
checker wrappers), and MuJoCo physics alone for comparison.  Target: > 2000 env steps/s.
"""

from __future__ import annotations

import sys
import time

import gymnasium as gym
import mujoco
import numpy as np

from ltlmon_rl.envs import ZONES_ID as ENV_ID, register_envs
from ltlmon_rl.envs.zones import ZonesEnv
from stepping import steps_per_second


def env_steps_per_second(env: gym.Env, steps: int) -> float:
    """Steps per second of ``env`` under uniform random actions."""
    return steps_per_second(env, np.random.default_rng(0).uniform(-1, 1, size=(steps, 2)).astype(np.float32))


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 20_000
    register_envs()
    bare = ZonesEnv()
    print(f"{'ZonesEnv':30s} {env_steps_per_second(bare, steps):8.0f} env steps/s "
          f"({bare.frame_skip} physics steps of {bare.model.opt.timestep} s each)")
    print(f"{'gym.make(' + ENV_ID + ')':30s} {env_steps_per_second(gym.make(ENV_ID), steps):8.0f} env steps/s")
    bare.reset(seed=0)
    start = time.perf_counter()
    mujoco.mj_step(bare.model, bare.data, nstep=steps)
    print(f"{'MuJoCo physics only':30s} {steps / (time.perf_counter() - start):8.0f} physics steps/s")


if __name__ == "__main__":
    main()
