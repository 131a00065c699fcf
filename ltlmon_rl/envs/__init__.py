"""Environments that label themselves with atomic propositions.

Self-labelling protocol (used by :class:`ltlmon_rl.LTLCostWrapper` when no
labeler is given): the environment, or a wrapper around it, has

* ``propositions``: a tuple of proposition names, and
* ``labels() -> dict[str, bool]``: the truth of every proposition in the
  current state (valid after ``reset`` and after each ``step``).

:func:`register_envs` registers the built-in environments with gymnasium
(``import ltlmon_rl`` does it) without importing MuJoCo or highway-env.
"""

from __future__ import annotations

import gymnasium

ZONES_ID = "ltlmon_rl/Zones-v0"
GRIDWORLD_ID = "ltlmon_rl/GridWorld-v0"
DRIVING_SCENARIOS = ("highway", "merge", "roundabout", "intersection")


def driving_env_id(scenario: str) -> str:
    """The gymnasium id :func:`register_envs` gives a driving scenario."""
    return f"ltlmon_rl/Driving-{scenario}-v0"


def register_envs() -> None:
    """Register the built-in environments with gymnasium (idempotent)."""
    registry = gymnasium.envs.registry
    if ZONES_ID not in registry:
        gymnasium.register(id=ZONES_ID, entry_point="ltlmon_rl.envs.zones:ZonesEnv", max_episode_steps=1000)
    if GRIDWORLD_ID not in registry:
        gymnasium.register(id=GRIDWORLD_ID, entry_point="ltlmon_rl.envs.gridworld:GridWorldEnv")
    for scenario in DRIVING_SCENARIOS:
        env_id = driving_env_id(scenario)
        if env_id not in registry:
            gymnasium.register(id=env_id, entry_point="ltlmon_rl.envs.driving:make_driving_env",
                               kwargs={"scenario": scenario})
