"""Driving scenarios: labels on scripted, seeded situations and episode metrics.

highway-env is slow (tens of steps/s), so each test builds a small scene
(few or no other cars) and takes a handful of steps.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("highway_env")

import gymnasium  # noqa: E402
from highway_env.vehicle.kinematics import Vehicle  # noqa: E402

from ltlmon_rl.envs import driving_env_id, register_envs  # noqa: E402

from ltlmon_rl.envs.driving import (  # noqa: E402
    PROPOSITIONS,
    SCENARIOS,
    DrivingLabeler,
    DrivingLabels,
    make_driving_env,
    state_labels,
)

LANE_LEFT, IDLE, LANE_RIGHT, FASTER, SLOWER = range(5)  # DiscreteMetaAction on the highway


def highway(**config):
    """An empty (or sparse) 3-lane highway; the ego drives at 25 m/s."""
    return make_driving_env("highway", config={"vehicles_count": 0, **config}, seed=0)


def place_ahead(env, gap: float, speed: float) -> Vehicle:
    """A plain (uncontrolled, constant-speed) vehicle `gap` m bumper to bumper ahead in the ego's lane."""
    ego = env.unwrapped.vehicle
    lane = ego.lane
    s, _ = lane.local_coordinates(ego.position)
    other = Vehicle(ego.road, lane.position(s + gap + Vehicle.LENGTH, 0), lane.heading_at(s), speed)
    ego.road.vehicles.append(other)
    return other


def test_forced_crash_sets_collision_and_ends_episode():
    env = highway(vehicles_count=1)
    _, info = env.reset()
    assert not info["labels"]["collision"]
    place_ahead(env, gap=10.0, speed=0.0)  # a stopped car 10 m ahead, the ego at 25 m/s
    for steps in range(1, 4):
        _, _, terminated, truncated, info = env.step(IDLE)
        if terminated:
            break
    assert terminated and info["labels"]["collision"] and env.labels()["collision"]
    metrics = info["episode_metrics"]
    assert metrics["collision"] and metrics["collisions"] == 1 and metrics["length"] == steps


def test_lane_change_true_only_on_the_step_the_lane_changes():
    env = highway(initial_lane_id=1)
    _, info = env.reset()
    ego = env.unwrapped.vehicle
    assert ego.lane_index[2] == 1 and not info["labels"]["lane_change"]
    lanes, changes = [], []
    for action in [LANE_LEFT, IDLE, IDLE, IDLE]:
        _, _, _, _, info = env.step(action)
        lanes.append(ego.lane_index[2])
        changes.append(info["labels"]["lane_change"])
    assert lanes[-1] == 0
    expected = [lane != before for lane, before in zip(lanes, [1] + lanes[:-1])]
    assert changes == expected and sum(changes) == 1


def test_overspeed_follows_the_lane_speed_limit():
    env = highway()
    env.reset()
    lanes = env.unwrapped.road.network.lanes_list()
    for lane in lanes:
        lane.speed_limit = 10.0
    _, _, _, _, info = env.step(IDLE)
    assert info["labels"]["overspeed"]
    for lane in lanes:
        lane.speed_limit = 35.0
    _, _, _, _, info = env.step(IDLE)
    assert not info["labels"]["overspeed"]


def test_right_lane():
    for lane_id, expected in [(2, True), (0, False), (1, False)]:
        env = highway(initial_lane_id=lane_id)
        _, info = env.reset()
        assert env.unwrapped.vehicle.lane_index[2] == lane_id
        assert info["labels"]["right_lane"] is expected


def test_tailgating_close_leader_at_speed():
    env = highway()
    _, info = env.reset()
    assert not info["labels"]["tailgating"]  # nobody ahead
    ego = env.unwrapped.vehicle
    place_ahead(env, gap=6.0, speed=ego.speed)  # 6 m at 25 m/s: 0.24 s headway
    assert state_labels(env)["tailgating"]
    _, _, terminated, _, info = env.step(IDLE)
    assert info["labels"]["tailgating"] and not terminated
    far = highway()
    far.reset()
    place_ahead(far, gap=40.0, speed=far.unwrapped.vehicle.speed)  # 1.6 s headway
    _, _, _, _, info = far.step(IDLE)
    assert not info["labels"]["tailgating"]


def test_pose_labels_wrong_way_heading_lane_invasion_off_road():
    env = highway(initial_lane_id=1)
    env.reset()
    ego = env.unwrapped.vehicle
    lane = ego.lane
    s, _ = lane.local_coordinates(ego.position)

    def pose(lateral: float, heading: float) -> dict[str, bool]:
        ego.position = lane.position(s, lateral)
        ego.heading = lane.heading_at(s) + heading
        ego.on_state_update()  # refresh the ego's lane as highway-env does after a move
        return state_labels(env)

    centred = pose(0.0, 0.0)
    assert not (centred["lane_invasion"] or centred["wrong_way"] or centred["heading_error"])
    assert pose(1.0, 0.0)["lane_invasion"] is False
    assert pose(1.8, 0.0)["lane_invasion"] is True  # > 4/2 - 0.3
    tilted = pose(0.0, math.radians(40))
    assert tilted["heading_error"] and not tilted["wrong_way"]
    reverse = pose(0.0, math.pi)
    assert reverse["wrong_way"] and reverse["heading_error"]
    # Beyond the leftmost lane's outer edge (lane 0 is centred at y = 0, 4 m wide).
    ego.position = ego.road.network.get_lane(("0", "1", 0)).position(s, -3.0)
    ego.heading = 0.0
    ego.on_state_update()
    assert state_labels(env)["off_road"]


def test_steering_jerk_meta_and_continuous():
    env = highway(initial_lane_id=1)
    env.reset()
    jerks = [env.step(a)[4]["labels"]["steering_jerk"] for a in [LANE_LEFT, LANE_RIGHT, IDLE]]
    assert jerks == [False, True, False]

    cont = highway(action={"type": "ContinuousAction"})
    cont.reset()
    jerks = [cont.step(a)[4]["labels"]["steering_jerk"] for a in [[0.0, 0.0], [0.0, 0.5], [0.0, 0.5]]]
    assert jerks == [False, True, False]  # 0.5 maps to pi/8 rad of steering


def test_labels_protocol_and_episode_metrics():
    env = highway(duration=3, initial_lane_id=2)
    assert isinstance(env, DrivingLabels) and env.propositions == PROPOSITIONS
    _, info = env.reset()
    assert set(env.labels()) == set(PROPOSITIONS) and env.labels() == info["labels"]
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, info = env.step(IDLE)
        steps += 1
        done = terminated or truncated
        assert env.labels() == info["labels"] and tuple(info["labels"]) == PROPOSITIONS
        assert done or "episode_metrics" not in info
    metrics = info["episode_metrics"]
    assert metrics == env.episode_metrics()
    assert truncated and metrics["length"] == steps == 3
    assert not metrics["collision"] and metrics["collisions"] == 0
    assert metrics["distance"] == pytest.approx(3 * 25.0, rel=0.05)  # 3 s at 25 m/s
    assert metrics["mean_speed"] == pytest.approx(25.0, rel=0.05)
    assert metrics["target_distance"] == pytest.approx(3 * 30.0)  # duration * speed limit
    assert metrics["route_completion"] == pytest.approx(metrics["distance"] / 90.0)
    assert 0.0 <= metrics["mean_lane_deviation"] < 0.1
    assert metrics["label_counts"]["right_lane"] == 3 and metrics["label_counts"]["lane_change"] == 0


@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
def test_every_scenario_resets_and_steps(scenario):
    env = make_driving_env(scenario, seed=1)
    _, info = env.reset()
    assert tuple(info["labels"]) == PROPOSITIONS
    for _ in range(2):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        assert tuple(info["labels"]) == PROPOSITIONS
        if terminated or truncated:
            assert info["episode_metrics"]["length"] >= 1
            break
    assert env.episode_metrics()["distance"] > 0


def test_register_driving_is_idempotent_and_make_finds_the_labeller():
    register_envs()
    register_envs()
    assert all(driving_env_id(s) in gymnasium.envs.registry for s in SCENARIOS)
    env = gymnasium.make(driving_env_id("highway"), config={"vehicles_count": 0})
    _, info = env.reset(seed=0)
    assert env.get_wrapper_attr("propositions") == PROPOSITIONS
    assert info["labels"] == env.get_wrapper_attr("labels")()
    _, _, _, _, info = env.step(IDLE)
    assert info["labels"] == env.get_wrapper_attr("labels")()


def test_deepcopy_twin_is_independent():
    """The shields look ahead on a deep copy of the whole chain, labeller history included."""
    env = highway(initial_lane_id=1)
    env.reset()
    twin = copy.deepcopy(env)
    _, _, _, _, info = twin.step(LANE_LEFT)
    assert info["labels"]["lane_change"] and twin.episode_metrics()["length"] == 1
    assert env.unwrapped.vehicle.lane_index[2] == 1 and env.episode_metrics()["length"] == 0
    _, _, _, _, info = env.step(IDLE)
    assert not info["labels"]["lane_change"]


def test_predict_only_skips_observations_not_labels():
    """A shield's twin beyond its first lookahead step computes no observations; its
    labels, rewards and metrics stay those of a full step."""
    import numpy as np

    env, twin = highway(initial_lane_id=1), None
    env.reset()
    twin = copy.deepcopy(env)
    twin.predict_only()
    obs, reward, _, _, info = twin.step(LANE_LEFT)
    full_obs, full_reward, _, _, full_info = env.step(LANE_LEFT)
    assert not np.asarray(obs).any() and np.asarray(full_obs).any() and obs.shape == full_obs.shape
    assert reward == full_reward and info["labels"] == full_info["labels"]
    assert twin.episode_metrics() == env.episode_metrics()
    assert env.step(IDLE)[0].any()                    # the original still observes


def test_cost_wrapper_charges_the_driving_rules():
    from ltlmon_rl import LTLCostWrapper

    spec = Path(__file__).resolve().parents[2] / "specs" / "driving.toml"
    env = LTLCostWrapper(highway(initial_lane_id=1), str(spec))
    env.reset()
    costs = [env.step(action)[4]["cost"] for action in [LANE_LEFT, IDLE, LANE_RIGHT]]
    assert costs[0] == 0.0 and costs[-1] > 0.0  # the second lane change within 10 steps: no-weaving


def test_unknown_scenario():
    with pytest.raises(ValueError, match="unknown driving scenario"):
        make_driving_env("parking")


def test_lane_change_ignores_road_topology():
    """merge-v0: the ramp joining the highway and a new segment of the same lane are not lane changes."""
    env = make_driving_env("merge", seed=0)
    env.reset()
    ego = env.unwrapped.vehicle
    net = ego.road.network
    labeler = DrivingLabeler()

    def move_to(lane_index: tuple, s: float) -> bool:
        lane = net.get_lane(lane_index)
        ego.position, ego.heading = lane.position(s, 0.0), lane.heading_at(s)
        ego.on_state_update()
        assert ego.lane_index == lane_index
        return labeler(env)["lane_change"]

    ramp_end = net.get_lane(("k", "b", 0)).length - 2.0
    visits = [(("k", "b", 0), ramp_end), (("b", "c", 2), 3.0), (("b", "c", 1), 20.0),
              (("c", "d", 1), 2.0), (("c", "d", 0), 10.0)]
    assert [move_to(*visit) for visit in visits] == [False, False, True, False, True]


def test_labeler_is_callable_on_its_own():
    env = highway(initial_lane_id=2)
    env.reset()
    labeler = DrivingLabeler(lane_margin=0.5)
    labels = labeler(env)
    assert tuple(labels) == PROPOSITIONS and labels["right_lane"] and not labels["lane_change"]
