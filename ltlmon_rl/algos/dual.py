"""The dual step of both Lagrangian learners (PPO's per rollout, SAC's every ``dual_every``
steps) on the episodes that ended since the last one, and what it logs."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np


def dual_step(model: Any, episodes: Sequence[tuple[np.ndarray, np.ndarray]]) -> None:
    """Step ``model``'s multipliers on the mean cost per episode of ``episodes`` (pairs of
    per-rule costs and violation flags; none: no step), and log per rule the episode cost,
    the violation rate, the multiplier and whether it sits at its cap.

    At the cap the dual step cannot raise the price any more: the limit is no longer
    enforced more strongly, so the first time a rule's multiplier gets there a
    ``RuntimeWarning`` says so (once per rule and model)."""
    logger = model.logger
    if episodes:
        episode_costs = np.mean([c for c, _ in episodes], axis=0)
        violation_rate = np.mean([v for _, v in episodes], axis=0)
        if model.lagrangian:
            model.lagrange.update(episode_costs)
        for k, name in enumerate(model.rule_names):
            logger.record(f"cost/{name}/episode_cost", float(episode_costs[k]))
            logger.record(f"cost/{name}/violation_rate", float(violation_rate[k]))
        logger.record("cost/episode_cost_total", float(episode_costs.sum()))
        logger.record("cost/episodes", len(episodes))
    for k, name in enumerate(model.rule_names):
        logger.record(f"lagrange/{name}", float(model.multipliers[k]))
    if not model.lagrangian:
        return
    at_cap = model.lagrange.values >= model.lagrange.lambda_max
    warned = model.__dict__.setdefault("_warned_cap", set())
    for k, name in enumerate(model.rule_names):
        logger.record(f"lagrange/{name}/at_cap", float(at_cap[k]))
        if at_cap[k] and name not in warned:
            warned.add(name)
            warnings.warn(f"the multiplier of rule {name!r} reached its cap lambda_max = "
                          f"{model.lagrange.lambda_max:g} at {model.num_timesteps} steps: its limit "
                          f"{model.rules[k].limit:g} is no longer enforced more strongly (raise lambda_max, "
                          "or loosen the limit)", RuntimeWarning, stacklevel=3)
