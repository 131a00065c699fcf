"""highway-env driving scenarios that label themselves with the traffic-rule propositions.

The paper's driving rules (``specs/driving.toml``) were written for CARLA; here they
are evaluated on highway-env, which is fast enough to train on a laptop CPU.
:func:`make_driving_env` builds one of four scenarios with a config tuned for a
2-core machine and wraps it in :class:`DrivingLabels`, which

* implements the self-labelling protocol of :mod:`ltlmon_rl.envs`
  (``propositions`` and ``labels()``), and also puts the labels into
  ``info["labels"]`` on every reset and step;
* accumulates the paper's episode metrics (:meth:`DrivingLabels.episode_metrics`,
  and ``info["episode_metrics"]`` on the step that ends an episode).

The labels live on the wrapper, not on ``env.unwrapped`` (the highway-env
env knows nothing of them): they are computed once per step by the wrapper's
``step`` and cached. Step and query the object :func:`make_driving_env` returns.
``gymnasium.make("ltlmon_rl/Driving-<scenario>-v0")`` puts gymnasium's usual
order-enforcing and checker wrappers outside it; reach it there with
``env.get_wrapper_attr("labels")()`` or :class:`ltlmon_rl.SelfLabeler`, which
looks for the labeller along the wrapper chain.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import gymnasium
import numpy as np

PROPOSITIONS: tuple[str, ...] = (
    "collision",
    "off_road",
    "lane_change",
    "lane_invasion",
    "overspeed",
    "tailgating",
    "wrong_way",
    "right_lane",
    "heading_error",
    "steering_jerk",
)
"""The propositions of ``specs/driving.toml``, in its order."""

# Scenario -> (highway-env id, config overrides), tuned on a 2-core CPU box
# (benchmarks/driving_speed.py measures them). Stock highway-fast-v0 (20 cars)
# ran ~16 steps/s there, the other cars' IDM/MOBIL logic dominating, so the
# highway keeps 10 cars and the intersection spawns less traffic. The policy
# runs at highway-env's usual 1 Hz, so an env step is one second and the spec's
# step bounds (tailgating for at most 3 steps, no second lane change within 10)
# read as seconds. The simulation runs at 5 Hz, as in highway-fast-v0, on every
# road: lane-keeping of the ego and of the other cars on the roundabout and
# intersection curves was no worse than at the stock 15 Hz (others' mean
# |lateral offset| 0.17 vs 0.18 m on the roundabout), at 2-3x the speed.
SCENARIOS: dict[str, tuple[str, dict[str, Any]]] = {
    "highway": (
        "highway-fast-v0",
        {"vehicles_count": 10, "simulation_frequency": 5, "policy_frequency": 1, "duration": 30},
    ),
    "merge": (
        "merge-v0",
        {"simulation_frequency": 5, "policy_frequency": 1, "neighbour_vehicles_connected_lanes": True},
    ),
    "roundabout": (
        "roundabout-v0",
        {"simulation_frequency": 5, "policy_frequency": 1, "neighbour_vehicles_connected_lanes": True},
    ),
    "intersection": (
        "intersection-v0",
        {
            "simulation_frequency": 5,
            "policy_frequency": 1,
            "initial_vehicle_count": 6,
            "spawn_probability": 0.4,
            "neighbour_vehicles_connected_lanes": True,
        },
    ),
}

MERGE_TARGET_DISTANCE = 340.0
"""merge-v0 starts the ego at x = 30 m and ends the episode at x > 370 m."""


def _ego(env: Any) -> Any:
    return env.unwrapped.vehicle


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def _lane_frame(vehicle: Any) -> tuple[Any, float, float]:
    """The vehicle's current lane and its (longitudinal, lateral) coordinates on it."""
    lane = vehicle.lane
    s, r = lane.local_coordinates(vehicle.position)
    return lane, float(s), float(r)


def _lane_speed_limit(vehicle: Any) -> float:
    return float(getattr(vehicle.lane, "speed_limit", None) or 0.0)


def _is_rightmost(network: Any, lane_index: tuple) -> bool:
    """Highest index of the road segment, ignoring forbidden lanes (merge-v0's ramp) beside the ego."""
    _from, _to, lane_id = lane_index
    lanes = network.graph[_from][_to]
    right = max(i for i, lane in enumerate(lanes) if not lane.forbidden or i == lane_id)
    return lane_id == right


def time_headway(env: Any) -> float:
    """Bumper-to-bumper gap to the leading vehicle in the ego's lane over the ego speed [s].

    ``inf`` when there is no leader or the ego is (nearly) stopped. The leader comes
    from ``road.neighbour_vehicles`` (which also searches connected segments when
    ``neighbour_vehicles_connected_lanes`` is set); the gap is measured along the
    ego's lane.
    """
    ego = _ego(env)
    front, _ = ego.road.neighbour_vehicles(ego, ego.lane_index)
    if front is None or ego.speed <= 0.5:
        return math.inf
    gap = ego.lane_distance_to(front) - (ego.LENGTH + front.LENGTH) / 2
    return float(gap) / float(ego.speed)


def state_labels(
    env: Any,
    *,
    lane_margin: float = 0.3,
    min_headway: float = 1.0,
    heading_threshold: float = math.radians(30.0),
    speed_tolerance: float = 0.0,
) -> dict[str, bool]:
    """The propositions that depend on the current state only (all but ``lane_change``, ``steering_jerk``).

    ``env`` is a highway-env env or any wrapper of one; its first controlled vehicle is the ego.
    """
    ego = _ego(env)
    lane, s, r = _lane_frame(ego)
    angle = abs(_wrap(float(ego.heading) - float(lane.heading_at(s))))
    limit = getattr(lane, "speed_limit", None)
    return {
        "collision": bool(ego.crashed),
        "off_road": not bool(ego.on_road),
        "lane_invasion": abs(r) > lane.width_at(s) / 2 - lane_margin,
        "overspeed": limit is not None and float(ego.speed) > limit + speed_tolerance,
        "tailgating": time_headway(env) < min_headway,
        "wrong_way": angle > math.pi / 2,
        "right_lane": _is_rightmost(ego.road.network, ego.lane_index),
        "heading_error": angle > heading_threshold,
    }


class DrivingLabeler:
    """Labels the ego vehicle's state with :data:`PROPOSITIONS`.

    Two propositions look one or two steps back, so an instance keeps a little
    history: call :meth:`reset` after the env resets and then call the instance
    exactly once per reset and per step (``action`` = the action just taken,
    ``None`` on reset). :class:`DrivingLabels` does this for you.

    * ``lane_change``: the lane id changed within the ego's road segment since the
      previous step. Road topology is not a lane change: moving onto the next segment
      keeps the id (``("a","b",1)`` to ``("b","c",1)``), and a ramp joining a road
      (merge-v0's ``("k","b",0)`` to ``("b","c",2)``) or entering/leaving the
      roundabout ring switches to a lane the previous road has no counterpart of.
      Across consecutive segments a different id that exists on both counts (a
      lane change made at the segment boundary).
    * ``steering_jerk``: for meta actions (``DiscreteMetaAction``, whose steering
      comes from highway-env's lane controller, not the agent), LANE_LEFT and
      LANE_RIGHT alternate within two steps (this needs ``action``); otherwise
      (continuous or discretised steering) the ego's applied steering angle changed
      by more than ``steering_threshold`` rad (default 0.1, 1/16 of the
      ContinuousAction range) since the last step.
    """

    propositions: tuple[str, ...] = PROPOSITIONS

    def __init__(
        self,
        *,
        lane_margin: float = 0.3,
        min_headway: float = 1.0,
        heading_threshold: float = math.radians(30.0),
        steering_threshold: float = 0.1,
        speed_tolerance: float = 0.0,
    ) -> None:
        self.lane_margin = lane_margin
        self.min_headway = min_headway
        self.heading_threshold = heading_threshold
        self.steering_threshold = steering_threshold
        self.speed_tolerance = speed_tolerance
        self.reset()

    def reset(self) -> None:
        """Forget the previous step (the next call labels a fresh episode's first state)."""
        self._prev_lane: tuple | None = None
        self._prev_steering: float | None = None
        self._meta_history: list[str] = []  # the last two meta actions, newest last

    def _lane_change(self, env: Any) -> bool:
        prev, cur = self._prev_lane, _ego(env).lane_index
        if prev is None or prev == cur:
            return False
        if prev[:2] == cur[:2]:
            return True
        if prev[1] != cur[0]:  # joined an unconnected road: entering/leaving a roundabout
            return False
        graph = _ego(env).road.network.graph
        shared = min(len(graph[prev[0]][prev[1]]), len(graph[cur[0]][cur[1]]))
        return prev[2] != cur[2] and max(prev[2], cur[2]) < shared

    def _steering_jerk(self, env: Any, action: Any) -> bool:
        base = env.unwrapped
        actions = getattr(base.action_type, "actions", None)  # DiscreteMetaAction's index -> name
        if actions is not None:
            if action is None:
                return False
            name = actions[int(np.asarray(action).item())]
            jerk = name in ("LANE_LEFT", "LANE_RIGHT") and (
                {"LANE_LEFT", "LANE_RIGHT"} - {name} <= set(self._meta_history[-2:])
            )
            self._meta_history = (self._meta_history + [name])[-2:]
            return jerk
        steering = float(_ego(env).action.get("steering", 0.0))
        prev, self._prev_steering = self._prev_steering, steering
        return prev is not None and abs(steering - prev) > self.steering_threshold

    def __call__(self, env: Any, action: Any = None) -> dict[str, bool]:
        labels = state_labels(
            env,
            lane_margin=self.lane_margin,
            min_headway=self.min_headway,
            heading_threshold=self.heading_threshold,
            speed_tolerance=self.speed_tolerance,
        )
        labels["lane_change"] = self._lane_change(env)
        labels["steering_jerk"] = self._steering_jerk(env, action)
        self._prev_lane = _ego(env).lane_index
        return {p: bool(labels[p]) for p in PROPOSITIONS}


def _route_length(env: Any) -> float | None:
    """Length of the ego's planned route from its current position, or None without a route.

    intersection-v0 ends an episode 25 m into the exit lane (``has_arrived``), so the
    last lane counts only up to there.
    """
    base = env.unwrapped
    ego = base.vehicle
    route = getattr(ego, "route", None)
    if not route:
        return None
    net = ego.road.network
    lanes = [net.get_lane((f, t, i if i is not None else 0)) for f, t, i in route]
    total = sum(float(lane.length) for lane in lanes)
    total -= float(lanes[0].local_coordinates(ego.position)[0])
    if hasattr(base, "has_arrived"):
        total -= float(lanes[-1].length) - 25.0
    return max(total, 1.0)


def _fresh_metrics() -> dict[str, Any]:
    """Per-episode sums; speed_limit sums the ego lane's limit per step (duration-based target)."""
    return {"length": 0, "collisions": 0, "distance": 0.0, "speed": 0.0, "deviation": 0.0,
            "speed_limit": 0.0, "label_counts": {p: 0 for p in PROPOSITIONS}}


class DrivingLabels(gymnasium.Wrapper):
    """Self-labelling and episode metrics around a highway-env env.

    Metrics (:meth:`episode_metrics`, also ``info["episode_metrics"]`` when the
    episode terminates or is truncated):

    * ``length``: steps taken; ``collisions``: crash events (0 or 1 when crashes end
      the episode); ``collision``: any crash;
    * ``distance`` [m]: progress along the road, the sum over steps of the ego's
      displacement projected on the lane direction at the segment's midpoint (exact on
      straight and circular lanes, negative when driving backwards);
    * ``route_completion`` in [0, 1]: ``distance / target_distance``, where the target
      is, unless given: the ego's planned route (roundabout, intersection), 340 m
      for merge-v0 (start to end of the episode), otherwise the distance covered
      at the speed limit in the allotted time, ``duration * mean speed limit``
      (highway: 30 s * 30 m/s = 900 m);
    * ``mean_speed`` [m/s], ``mean_lane_deviation`` [m] (mean |lateral offset from
      the lane centre|) over the steps; ``target_distance`` [m]; ``label_counts``:
      steps on which each proposition held (reset state excluded).
    """

    def __init__(
        self,
        env: gymnasium.Env,
        labeler: DrivingLabeler | None = None,
        *,
        target_distance: float | None = None,
        seed: int | None = None,
    ) -> None:
        super().__init__(env)
        self.labeler = labeler if labeler is not None else DrivingLabeler()
        self.propositions: tuple[str, ...] = PROPOSITIONS
        self.target_distance = target_distance
        self._seed = seed
        if seed is not None:
            self.action_space.seed(seed)
        self._labels: dict[str, bool] = {}
        self._fixed: float | None = None
        self._metrics = _fresh_metrics()

    def labels(self) -> dict[str, bool]:
        """Truth of every proposition in the current state (after reset and after each step)."""
        return dict(self._labels)

    def episode_metrics(self) -> dict[str, Any]:
        """Metrics of the episode so far (complete once it has ended)."""
        m = self._metrics
        n = m["length"]
        target = self._target
        return {
            "length": n,
            "collisions": m["collisions"],
            "collision": m["collisions"] > 0,
            "distance": m["distance"],
            "route_completion": float(np.clip(m["distance"] / target, 0.0, 1.0)) if target else 0.0,
            "target_distance": target,
            "mean_speed": m["speed"] / n if n else 0.0,
            "mean_lane_deviation": m["deviation"] / n if n else 0.0,
            "label_counts": dict(m["label_counts"]),
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        if seed is None:
            seed = self._seed  # make_driving_env's seed applies to the first reset only
        self._seed = None
        obs, info = self.env.reset(seed=seed, options=options)
        self.labeler.reset()
        self._labels = self.labeler(self.env, None)
        ego = _ego(self.env)
        self._prev_position = np.array(ego.position, dtype=float)
        self._prev_crashed = bool(ego.crashed)
        self._fixed = self._fixed_target()
        self._metrics = _fresh_metrics()
        info = dict(info)
        info["labels"] = dict(self._labels)
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._labels = self.labeler(self.env, action)
        self._update_metrics()
        info = dict(info)
        info["labels"] = dict(self._labels)
        if terminated or truncated:
            info["episode_metrics"] = self.episode_metrics()
        return obs, reward, terminated, truncated, info

    def predict_only(self) -> None:
        """From now on this copy is stepped for its labels and costs only (a shield's
        lookahead, :mod:`ltlmon_rl.wrappers.shield`): observations are zeros instead of
        highway-env's, which are about 40% of a step.  Labels, rewards and episode
        ends do not read them."""
        space = self.observation_space
        dummy = np.zeros(space.shape, dtype=space.dtype)
        self.env.unwrapped.observation_type.observe = lambda: dummy

    def _fixed_target(self) -> float | None:
        """The target distance known at reset, or None for the duration-based one."""
        if self.target_distance is not None:
            return float(self.target_distance)
        return _route_length(self.env)

    @property
    def _target(self) -> float:
        if self._fixed is not None:
            return self._fixed
        m = self._metrics
        limit = m["speed_limit"] / m["length"] if m["length"] else _lane_speed_limit(_ego(self.env))
        return float(self.env.unwrapped.config.get("duration", 0.0)) * limit

    def _update_metrics(self) -> None:
        m = self._metrics
        ego = _ego(self.env)
        lane, _, r = _lane_frame(ego)
        position = np.array(ego.position, dtype=float)
        mid = (position + self._prev_position) / 2
        heading = float(lane.heading_at(lane.local_coordinates(mid)[0]))
        step_distance = float(np.dot(position - self._prev_position, [math.cos(heading), math.sin(heading)]))
        self._prev_position = position
        m["length"] += 1
        m["distance"] += step_distance
        m["speed"] += float(ego.speed)
        m["deviation"] += abs(r)
        if ego.crashed and not self._prev_crashed:
            m["collisions"] += 1
        self._prev_crashed = bool(ego.crashed)
        for p, value in self._labels.items():
            m["label_counts"][p] += int(value)
        m["speed_limit"] += _lane_speed_limit(ego)


def make_driving_env(
    scenario: str = "highway",
    render_mode: str | None = None,
    config: dict | None = None,
    seed: int | None = None,
    *,
    labeler: DrivingLabeler | None = None,
    target_distance: float | None = None,
) -> gymnasium.Env:
    """A self-labelling highway-env scenario: "highway", "merge", "roundabout" or "intersection".

    ``config`` updates the tuned :data:`SCENARIOS` config (shallowly, like highway-env's
    own ``configure``); e.g. ``{"action": {"type": "ContinuousAction"}}`` switches
    from the default meta actions to continuous throttle/steering, and
    ``{"vehicles_count": 20}`` restores more traffic. ``seed`` seeds the first reset
    and the action space. ``labeler`` replaces the default :class:`DrivingLabeler`
    (other thresholds); ``target_distance`` fixes the route-completion target.
    The -v0 ids are used with ``neighbour_vehicles_connected_lanes`` on, which is
    all that the connected-lane variants (merge-v1, roundabout-v1, intersection-v2) change.
    """
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown driving scenario {scenario!r}; expected one of {sorted(SCENARIOS)}")
    import highway_env  # noqa: F401  (registers the highway-env ids)

    env_id, defaults = SCENARIOS[scenario]
    full = {**defaults, **(config or {})}
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*out of date.*")  # merge-v0 etc., chosen on purpose
        env = gymnasium.make(env_id, config=full, render_mode=render_mode)
    if target_distance is None and scenario == "merge":
        target_distance = MERGE_TARGET_DISTANCE
    return DrivingLabels(env, labeler, target_distance=target_distance, seed=seed)
