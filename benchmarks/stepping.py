"""Shared by the env-speed benchmarks (run them as ``python benchmarks/<name>.py``)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import gymnasium as gym


def steps_per_second(env: gym.Env, actions: Sequence[Any]) -> float:
    """Steps per second of ``env`` over ``actions`` from ``reset(seed=0)``, resetting when an episode ends."""
    env.reset(seed=0)
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return len(actions) / (time.perf_counter() - start)
