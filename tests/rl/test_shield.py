"""Shield and mask wrappers, and the memoryless (raw) cost of the PPO-Lagrangian baseline."""

import pytest

pytest.importorskip("gymnasium")

from ltlmon.runtime.costs import Rule  # noqa: E402
from ltlmon_rl import LTLCostWrapper  # noqa: E402
from ltlmon_rl.envs.gridworld import GridWorldEnv  # noqa: E402
from ltlmon_rl.shield import MaskWrapper, ShieldWrapper  # noqa: E402

UP, RIGHT, DOWN, LEFT = range(4)
RULES = [Rule("blue-until-green", "!blue U green")]


def test_shield_steers_around_a_violation():
    env = ShieldWrapper(LTLCostWrapper(GridWorldEnv(), RULES))
    env.reset(seed=0)
    _, _, _, _, info = env.step(RIGHT)
    assert not info["shield_intervened"]
    _, _, _, _, info = env.step(RIGHT)   # into blue: replaced
    assert info["shield_intervened"] and info["cost"] == 0.0 and info["shield_interventions"] == 1
    assert not env.unwrapped.labels()["blue"]
    env.reset()
    assert env.interventions == 0


def test_mask_uses_the_fallback():
    env = MaskWrapper(LTLCostWrapper(GridWorldEnv(), RULES), fallback=LEFT)
    env.reset(seed=0)
    env.step(RIGHT)
    _, _, _, _, info = env.step(RIGHT)
    assert info["shield_intervened"] and env.unwrapped.position == (0, 0)
    with pytest.raises(ValueError, match="not in the action space"):
        MaskWrapper(LTLCostWrapper(GridWorldEnv(), RULES), fallback=7)
    with pytest.raises(TypeError, match="LTLCostWrapper"):
        ShieldWrapper(GridWorldEnv())


def test_memoryless_costs_forget_the_past():
    # After green, !blue U green is satisfied; with memory, blue later costs nothing,
    # without memory every blue step costs.
    layout = ("S.b.G", ".....", "..g..")
    for memoryless, expected in ((False, 0.0), (True, 1.0)):
        env = LTLCostWrapper(GridWorldEnv(layout=layout), RULES, memoryless=memoryless)
        env.reset(seed=0)
        total = 0.0
        for a in [DOWN, DOWN, RIGHT, RIGHT, UP, UP]:  # green at (2,2), then up to blue at (0,2)
            total += env.step(a)[4]["cost"]
        assert total == expected


def test_snapshot_lookahead_predicts_exactly_what_a_deep_copy_predicts():
    """On Zones the shield's persistent twin (restored from snapshots) must see
    the same next step as a fresh deep copy: observation, reward, costs, verdicts."""
    import copy

    import gymnasium as gym
    import numpy as np

    from ltlmon_rl.envs import register_envs
    from ltlmon_rl.shield import _restore, _snapshots

    register_envs()
    rules = [Rule("blue-until-green", "!blue U green"), Rule("no-wall", "G !wall")]
    env = ShieldWrapper(LTLCostWrapper(gym.make("ltlmon_rl/Zones-v0"), rules), seed=0)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    costly = episodes = 0
    for _ in range(1500):
        action = rng.uniform(-1, 1, 2).astype(np.float32)
        action[0] = abs(action[0])                   # drive, so zones, goals and walls happen
        reference = copy.deepcopy(env.env).step(action)
        assert env.predicted_cost(action) == reference[4]["cost"]
        _restore(env._twin, _snapshots(env.env))     # the fast path is taken on Zones
        obs, reward, terminated, truncated, info = env._twin.step(action)
        assert np.array_equal(obs, reference[0]) and reward == reference[1]
        assert (terminated, truncated) == reference[2:4]
        for key in ("costs", "verdicts", "automaton_states", "labels", "goal_distance"):
            assert info[key] == reference[4][key]
        costly += reference[4]["cost"] > 0
        if env.step(action)[2]:
            episodes += 1
            env.reset()
    assert costly > 0 and episodes > 0               # the comparison covered violations and resets


def test_a_stateful_labeler_falls_back_to_deep_copies():
    from ltlmon_rl.labelers import FunctionLabeler
    from ltlmon_rl.shield import _snapshots

    # a labeler declares every name it returns: any other would be an unknown atom
    grid = GridWorldEnv()
    labeler = FunctionLabeler(lambda e: e.unwrapped.labels(), grid.propositions)
    env = ShieldWrapper(LTLCostWrapper(grid, RULES, labeler=labeler))
    env.reset(seed=0)
    assert _snapshots(env.env) is None
    env.step(RIGHT)
    _, _, _, _, info = env.step(RIGHT)
    assert info["shield_intervened"] and info["cost"] == 0.0


def _towards_blue(horizon: int | None, steps: int = 150) -> bool:
    """Drive at full throttle at a blue zone from 1.5 m; True if the robot ever enters it."""
    import gymnasium as gym
    import numpy as np

    from ltlmon_rl.envs import register_envs

    register_envs()
    env = LTLCostWrapper(gym.make("ltlmon_rl/Zones-v0"), [Rule("no-blue", "G !blue")])
    if horizon is not None:
        env = ShieldWrapper(env, seed=0, horizon=horizon)
    env.reset(seed=1)
    blue = env.unwrapped.zone_centres_of("blue")[0]
    inward = -blue / np.linalg.norm(blue)
    x, y = blue + 1.5 * inward
    env.reset(seed=1, options={"robot_pose": (x, y, float(np.arctan2(-inward[1], -inward[0])))})
    assert np.allclose(env.unwrapped.zone_centres_of("blue")[0], blue)   # same layout again
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
        if info["labels"]["blue"]:
            return True
        if terminated or truncated:
            break
    return False


def test_a_longer_horizon_brakes_in_time_where_one_step_cannot():
    pytest.importorskip("mujoco")
    assert _towards_blue(None)          # unshielded, the robot drives into the zone
    assert _towards_blue(1)             # one step ahead, every candidate still enters
    assert not _towards_blue(40)        # 0.8 s ahead with coasting, it stops outside


def test_horizon_must_be_positive():
    with pytest.raises(ValueError, match="horizon"):
        ShieldWrapper(LTLCostWrapper(GridWorldEnv(), RULES), horizon=0)
    with pytest.raises(ValueError, match="horizon"):
        MaskWrapper(LTLCostWrapper(GridWorldEnv(), RULES), horizon=2.5)
