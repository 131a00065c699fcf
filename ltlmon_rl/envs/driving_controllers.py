"""Scripted highway-env drivers: what the traffic rules cost a driver that sees everything.

They read highway-env's road (the ego's leader and the gaps in the side lanes)
and set the reference points of the driving table, as
:mod:`ltlmon_rl.envs.zones_controllers` does for Zones: a driver that races
(:class:`RacingDriver`: always faster, overtaking into any lane change it is
offered) against one that keeps its distance and only changes lane into a
clear gap (:class:`CarefulDriver`), beside the two constant policies that
bracket them (always SLOWER, always FASTER).  Each is a callable
``driver(obs, env) -> action`` over highway-env's meta actions.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .driving import time_headway

def _ego(env: Any) -> Any:
    return env.unwrapped.vehicle


def action(env: Any, name: str) -> int:
    """The index of the meta action ``name`` ("LANE_LEFT", "IDLE", "LANE_RIGHT",
    "FASTER", "SLOWER") in ``env``'s action set, which differs by scenario
    (the intersection has no lane changes)."""
    indexes = getattr(getattr(env.unwrapped, "action_type", None), "actions_indexes", None)
    if not indexes:
        raise TypeError("the scripted drivers need highway-env's DiscreteMetaAction")
    if name not in indexes:
        raise ValueError(f"this scenario's meta actions are {sorted(indexes)}, not {name}")
    return indexes[name]


def side_lane_gaps(env: Any, side: int) -> tuple[float, float] | None:
    """(gap ahead, gap behind) in metres in the lane beside the ego (``side`` -1: left,
    +1: right), ``inf`` where no car is; None when there is no such lane."""
    ego = _ego(env)
    road = ego.road
    from_, to, lane_id = ego.lane_index
    target = lane_id + side
    if not 0 <= target < len(road.network.graph[from_][to]):
        return None
    index = (from_, to, target)
    front, rear = road.neighbour_vehicles(ego, index)
    lane = road.network.get_lane(index)
    s = lane.local_coordinates(ego.position)[0]
    ahead = lane.local_coordinates(front.position)[0] - s - ego.LENGTH if front is not None else np.inf
    behind = s - lane.local_coordinates(rear.position)[0] - ego.LENGTH if rear is not None else np.inf
    return float(ahead), float(behind)


class SlowDriver:
    """Always SLOWER: the safe floor of the reward."""

    name = "slower"
    description = "always SLOWER"

    def __call__(self, obs: np.ndarray, env: Any) -> int:
        return action(env, "SLOWER")


class FastDriver:
    """Always FASTER, never changes lane."""

    name = "faster"
    description = "always FASTER, no lane changes"

    def __call__(self, obs: np.ndarray, env: Any) -> int:
        return action(env, "FASTER")


class RacingDriver:
    """FASTER, and a lane change to the side with more room ahead whenever the
    leader is closer than ``trigger`` seconds, without looking behind."""

    name = "racing"
    description = "always FASTER, overtakes when the leader is within 2 s, gaps unchecked"

    def __init__(self, trigger: float = 2.0) -> None:
        self.trigger = trigger

    def __call__(self, obs: np.ndarray, env: Any) -> int:
        if time_headway(env) >= self.trigger:
            return action(env, "FASTER")
        options = [(gaps[0], name) for side, name in ((-1, "LANE_LEFT"), (1, "LANE_RIGHT"))
                   if (gaps := side_lane_gaps(env, side)) is not None]
        return action(env, max(options)[1] if options else "FASTER")


class CarefulDriver:
    """Keeps a time headway of at least ``keep`` seconds (SLOWER when closer), changes
    lane only into a gap of ``gap`` seconds at its speed ahead and behind, and no more
    often than every ``cooldown`` steps (the spec's no-weaving window); else FASTER
    while the leader is far."""

    name = "careful"
    description = "keeps >= 1.5 s headway, overtakes into 2 s gaps at most every 10 steps"

    def __init__(self, keep: float = 1.5, gap: float = 2.0, cooldown: int = 10) -> None:
        self.keep, self.gap, self.cooldown = keep, gap, cooldown
        self._since_change = cooldown
        self._last_step = -1

    def __call__(self, obs: np.ndarray, env: Any) -> int:
        step = env.unwrapped.steps          # highway-env's frame count, 0 after a reset
        if step <= self._last_step:         # a new episode
            self._since_change = self.cooldown
        self._last_step = step
        self._since_change += 1
        headway = time_headway(env)
        if headway < 2 * self.keep and self._since_change > self.cooldown:
            for side, name in ((-1, "LANE_LEFT"), (1, "LANE_RIGHT")):
                gaps = side_lane_gaps(env, side)
                if gaps is not None and min(gaps) >= self.gap * max(float(_ego(env).speed), 1.0):
                    self._since_change = 0
                    return action(env, name)
        if headway < self.keep:
            return action(env, "SLOWER")
        return action(env, "FASTER" if headway > 2 * self.keep else "IDLE")


CONTROLLERS = {c.name: c for c in (SlowDriver, FastDriver, RacingDriver, CarefulDriver)}
