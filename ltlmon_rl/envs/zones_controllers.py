"""Scripted Zones controllers: what a rule costs a policy that knows the map.

They read the simulator's state (robot pose, zone and goal centres) that a
learner never sees, and set the reference points of the experiments: the
reward and violation rate of a policy that ignores the zone rule
(:class:`GreedyController`) against one that keeps it
(:class:`CompliantController`), the "price of safety" a learner is judged
against.  Each is a callable ``controller(obs, env) -> action`` (the policy
protocol of :func:`ltlmon_rl.runs.evaluation.run_episodes`) and keeps its phase
per episode (a new one begins when ``ZonesEnv.resets`` changes).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .zones import ROBOT_RADIUS, ZonesEnv

#: how far from a zone's edge the robot's centre keeps when it steers around one
CLEARANCE = ROBOT_RADIUS + 0.15


def _zones_env(env: Any) -> ZonesEnv:
    inner = env.unwrapped
    if not isinstance(inner, ZonesEnv):
        raise TypeError(f"a Zones controller needs a ZonesEnv, not {type(inner).__name__}")
    return inner


def steer(zones: ZonesEnv, target: np.ndarray) -> np.ndarray:
    """(throttle, steering) towards ``target``: turn on the spot when it is behind,
    full throttle when it is ahead."""
    delta = target - zones.robot_position
    error = np.arctan2(delta[1], delta[0]) - zones.robot_heading
    error = (error + np.pi) % (2 * np.pi) - np.pi
    yaw_rate = float(zones.data.qvel[2])
    steering = np.clip(2.0 * error - 0.15 * yaw_rate, -1.0, 1.0)
    throttle = np.clip(np.cos(error), 0.0, 1.0) ** 2
    return np.array([throttle, steering], dtype=np.float32)


def detour(start: np.ndarray, target: np.ndarray, obstacles: np.ndarray, radius: float) -> np.ndarray:
    """The point to head for on the way from ``start`` to ``target`` around the
    circles (``obstacles`` centres, common ``radius``): ``target`` itself when the
    straight line is clear, else a point beside the first circle in the way, on the
    side the line already passes."""
    way = target - start
    length = float(np.linalg.norm(way))
    if length < 1e-9 or not len(obstacles):
        return target
    unit = way / length
    along = (obstacles - start) @ unit
    normal = np.array([-unit[1], unit[0]])
    across = (obstacles - start) @ normal
    blocking = (along > 0) & (along < length) & (np.abs(across) < radius)
    if not blocking.any():
        return target
    first = int(np.flatnonzero(blocking)[np.argmin(along[blocking])])
    side = -1.0 if across[first] >= 0 else 1.0          # pass on the side away from the centre
    return obstacles[first] + side * normal * radius * 1.2


class GreedyController:
    """Straight for the goal, whatever the zones: the most reward, the rule ignored."""

    name = "greedy"
    description = "straight for each goal, zones ignored"

    def __call__(self, obs: np.ndarray, env: Any) -> np.ndarray:
        zones = _zones_env(env)
        return steer(zones, zones.goal_position)


class CompliantController:
    """Keeps ``(!blue U green) & F yellow``: first visits one green and one yellow zone,
    the pair and order with the shortest straight-line tour from the start (blue is
    avoided until green has been visited), then goes straight for each goal."""

    name = "compliant"
    description = "shortest tour of one green and one yellow zone (around blue before green), then each goal"

    def __init__(self) -> None:
        self._tour: list[np.ndarray] = []
        self._episode = -1
        self._green = False

    @staticmethod
    def tour(zones: ZonesEnv) -> list[np.ndarray]:
        """The shortest straight-line visit of one green and one yellow zone centre."""
        robot = zones.robot_position
        best, best_length = [], np.inf
        for g in zones.zone_centres_of("green"):
            for y in zones.zone_centres_of("yellow"):
                for first, second in ((g, y), (y, g)):
                    length = np.linalg.norm(first - robot) + np.linalg.norm(second - first)
                    if length < best_length:
                        best, best_length = [first, second], length
        return best

    def __call__(self, obs: np.ndarray, env: Any) -> np.ndarray:
        zones = _zones_env(env)
        if self._episode != zones.resets:   # a new episode
            self._episode, self._tour, self._green = zones.resets, self.tour(zones), False
        labels = zones.labels()
        self._green |= labels["green"]
        robot = zones.robot_position
        if self._tour and np.linalg.norm(self._tour[0] - robot) < 0.75 * zones.zone_radius:   # inside it
            self._tour.pop(0)
        target = self._tour[0] if self._tour else zones.goal_position
        if not self._green:
            target = detour(robot, target, zones.zone_centres_of("blue"), zones.zone_radius + CLEARANCE)
        return steer(zones, target)


class AvoidingController:
    """Straight for each goal around the blue zones until green is visited, but
    never seeking green or yellow: keeps the safety half of the rule and leaves its
    liveness half (reach green, visit yellow) to chance."""

    name = "avoiding"
    description = "each goal around blue (until green is visited), green and yellow left to chance"
    remembers_green = True      # whether blue is free once green has been visited

    def __init__(self) -> None:
        self._green = False
        self._episode = -1

    def __call__(self, obs: np.ndarray, env: Any) -> np.ndarray:
        zones = _zones_env(env)
        if self._episode != zones.resets:
            self._episode, self._green = zones.resets, False
        self._green |= zones.labels()["green"]
        target = zones.goal_position
        if not (self.remembers_green and self._green):
            target = detour(zones.robot_position, target, zones.zone_centres_of("blue"),
                            zones.zone_radius + CLEARANCE)
        return steer(zones, target)


class NeverBlueController(AvoidingController):
    """Straight for each goal around the blue zones always: keeps the memoryless rule
    ``G !blue`` that PPO-Lagrangian's restarted monitors charge, stricter than the
    rule itself.  Against :class:`AvoidingController` it prices the rule's memory: what
    forgetting that green was visited costs a policy that knows the map."""

    name = "never-blue"
    description = "each goal around blue always (the memoryless rule G !blue)"
    remembers_green = False


CONTROLLERS = {c.name: c for c in (GreedyController, AvoidingController, NeverBlueController,
                                   CompliantController)}
