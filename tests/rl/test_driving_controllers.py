"""The scripted highway-env drivers behind the driving price-of-safety table."""

import pytest

pytest.importorskip("highway_env")
pytest.importorskip("stable_baselines3")

from ltlmon_rl.envs.driving_controllers import (  # noqa: E402
    CarefulDriver, FastDriver, RacingDriver, SlowDriver, action, side_lane_gaps)
from ltlmon_rl.runs.evaluation import run_episodes, summarise  # noqa: E402
from ltlmon_rl.runs.config import RunConfig  # noqa: E402
from ltlmon_rl.runs.build import make_env, rules_of  # noqa: E402


def _play(driver, episodes=3):
    config = RunConfig("highway-speed", "ppo", "", seed=10_000)
    rules = [r.name for r in rules_of(config)]
    env = make_env(config, evaluation=True)
    return summarise(run_episodes(env, driver, rules, episodes, 10_000), rules, "highway-speed")


def test_constant_drivers_and_lane_gaps():
    env = make_env(RunConfig("highway-speed", "ppo", "", seed=1), evaluation=True)
    assert SlowDriver()(None, env) == action(env, "SLOWER") == 4 and FastDriver()(None, env) == 3
    lanes = len(env.unwrapped.road.network.graph[env.unwrapped.vehicle.lane_index[0]][
        env.unwrapped.vehicle.lane_index[1]])
    lane = env.unwrapped.vehicle.lane_index[2]
    for side in (-1, 1):
        gaps = side_lane_gaps(env, side)
        assert (gaps is None) == (not 0 <= lane + side < lanes)
        if gaps is not None:
            assert all(g > -10 for g in gaps)


def test_careful_driver_collides_less_than_racing_and_goes_further_than_slow():
    careful, racing, slow = _play(CarefulDriver()), _play(RacingDriver()), _play(SlowDriver())
    assert careful["collision_rate"] < racing["collision_rate"]
    assert careful["distance_mean"] > slow["distance_mean"]


def test_meta_action_indexes_follow_the_scenario():
    env = make_env(RunConfig("intersection", "ppo", "", seed=1), evaluation=True)
    assert action(env, "SLOWER") == 0 and action(env, "FASTER") == 2
    with pytest.raises(ValueError, match="LANE_LEFT"):
        action(env, "LANE_LEFT")
