"""Shield and mask wrappers, and the memoryless (raw) cost of the PPO-Lagrangian baseline."""

import pytest

pytest.importorskip("gymnasium")

from ltlmon.runtime.costs import Rule  # noqa: E402
from ltlmon_rl import LTLCostWrapper  # noqa: E402
from ltlmon_rl.envs.gridworld import GridWorldEnv  # noqa: E402
from ltlmon_rl.wrappers.shield import MaskWrapper, ShieldWrapper  # noqa: E402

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
    from ltlmon_rl.wrappers.shield import _restore, _snapshots

    register_envs()
    rules = [Rule("blue-until-green", "!blue U green"), Rule("no-wall", "G !wall")]
    env = ShieldWrapper(LTLCostWrapper(gym.make("ltlmon_rl/Zones-v0"), rules), seed=0)
    env._shortcut = None        # always simulate (the constant-label shortcut is tested below)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    costly = episodes = 0
    for _ in range(1500):
        action = rng.uniform(-1, 1, 2).astype(np.float32)
        action[0] = abs(action[0])                   # drive, so zones, goals and walls happen
        reference = copy.deepcopy(env.env).step(action)
        assert env.predicted_cost(action) == reference[4]["cost"]
        # the twin only predicts: it skips its observations (predict_only), turned back on
        # here so that they are compared too
        if _ == 0:
            assert not env._twin.unwrapped._observing
            env._twin.unwrapped._observing = True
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
    from ltlmon_rl.wrappers.labelers import FunctionLabeler
    from ltlmon_rl.wrappers.shield import _snapshots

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


def _zones_states(env_name: str, count: int, seed: int = 0):
    """``count`` states of a registered Zones env driven by a goal-seeker with random
    detours: yields the env (its state is the state) after each step."""
    import numpy as np

    from ltlmon_rl.envs.zones_controllers import GreedyController
    from ltlmon_rl.registry import ENVS

    env = ENVS[env_name].make(seed)
    controller, rng = GreedyController(), np.random.default_rng(seed)
    env.reset(seed=seed)
    for _ in range(count):
        action = controller(None, env) if rng.random() < 0.7 else rng.uniform(-1, 1, 2).astype(np.float32)
        if any(env.step(action)[2:4]):
            env.reset()
        yield env


@pytest.mark.parametrize("env_name", ["zones-blocked", "zones-blocked-10hz"])
def test_labels_fixed_for_never_promises_what_some_actions_break(env_name):
    """Whenever ZonesEnv says its labels cannot change within n steps, no action
    sequence tried (full throttle ahead or back, random, and the promised fixed
    action) changes a watched label or ends the episode within them."""
    pytest.importorskip("mujoco")
    import numpy as np

    rng = np.random.default_rng(1)
    promised = refused = 0
    stop = np.zeros(2, dtype=np.float32)
    for env in _zones_states(env_name, 400):
        zones = env.unwrapped
        for steps, watched, action in ((1, None, None), (5, ("blue", "green", "wall"), None), (10, ("blue",), stop),
                                      (20, None, stop)):   # coasting: the segment, not the disc
            if not zones.labels_fixed_for(steps, watched, action):
                refused += 1
                continue
            promised += 1
            before = {k: v for k, v in zones.labels().items() if watched is None or k in watched}
            state = zones.snapshot()
            plans = [[action] * steps] if action is not None else [
                [np.array([1.0, 0.0], np.float32)] * steps, [np.array([-1.0, 0.0], np.float32)] * steps,
                [rng.uniform(-1, 1, 2).astype(np.float32) for _ in range(steps)]]
            for plan in plans:
                for a in plan:
                    _, _, terminated, _, info = zones.step(a)
                    assert not terminated
                    assert {k: info["labels"][k] for k in before} == before
                zones.restore(state)
    assert promised > 50 and refused > 50       # both answers were exercised


@pytest.mark.parametrize("wrapper", [ShieldWrapper, MaskWrapper])
def test_the_constant_label_shortcut_predicts_what_full_simulation_predicts(wrapper):
    pytest.importorskip("mujoco")
    import numpy as np

    from ltlmon_rl.wrappers.shield import _cost_if_labels_fixed
    from ltlmon_rl.runs.config import RunConfig
    from ltlmon_rl.runs.build import make_env

    env = make_env(RunConfig("zones-blocked-10hz", "ppo-shield" if wrapper is ShieldWrapper else "ppo-mask",
                             "specs/zones-safety.toml", seed=3, shield={"horizon": 10}))
    shield = env.env
    assert isinstance(shield, wrapper) and shield._shortcut is not None
    rng = np.random.default_rng(0)
    env.reset(seed=3)
    taken = costly = 0
    for _ in range(300):
        action = rng.uniform(-1, 1, 2).astype(np.float32)
        action[0] = abs(action[0])
        fast = shield.predicted_cost(action)
        taken += _cost_if_labels_fixed(*shield._shortcut, shield.horizon, None) is not None
        saved = shield._shortcut, shield._twin_shortcut
        shield._shortcut = shield._twin_shortcut = None
        assert fast == shield.predicted_cost(action)        # the full 10-step simulation
        shield._shortcut, shield._twin_shortcut = saved
        costly += fast > 0
        if any(env.step(action)[2:4]):
            env.reset()
    assert taken > 0 and costly > 0


def _shielded_driving_trajectory(fast: bool, horizon: int, steps: int = 12) -> list:
    """Observations, rewards, costs and interventions of a shielded highway drive that
    always asks for FASTER; ``fast`` False neither adopts the stepped copy nor lets the
    twin skip its observations."""
    import numpy as np

    from ltlmon_rl.wrappers import shield as shield_module
    from ltlmon_rl.runs.config import RunConfig
    from ltlmon_rl.runs.build import make_env

    config = RunConfig(env="highway-speed", method="ppo-shield", spec="specs/driving.toml", steps=1, seed=5,
                       shield={"horizon": horizon})
    env = make_env(config)
    shield = env.env
    if not fast:
        lookahead = shield._lookahead
        shield._lookahead = lambda action: (lookahead(action)[0], None)
    env.reset(seed=5)
    first = shield.env
    trajectory = []
    predict_only = shield_module._predict_only
    if not fast:
        shield_module._predict_only = lambda twin: None
    try:
        for _ in range(steps):
            obs, reward, terminated, truncated, info = env.step(3)           # FASTER
            trajectory.append((np.asarray(obs).tolist(), reward, info["cost"], info["shield_intervened"]))
            if terminated or truncated:
                break
    finally:
        shield_module._predict_only = predict_only
    assert (shield.env is first) == (not fast)      # adopted copies replaced the env
    return trajectory


@pytest.mark.parametrize("horizon", [1, 2])
def test_adopting_the_stepped_copy_is_the_same_drive_as_stepping_the_env(horizon):
    """Adopting the lookahead's copy after its first step, and letting the twin skip its
    observations beyond it, drive exactly as stepping the real env after each prediction."""
    pytest.importorskip("highway_env")
    adopted = _shielded_driving_trajectory(True, horizon)
    assert adopted == _shielded_driving_trajectory(False, horizon)
    assert any(intervened for *_, intervened in adopted)     # the shield acted on the way


def test_a_punishing_shield_charges_the_first_vetoed_proposal_of_each_rule_per_episode():
    import numpy as np

    rules = [Rule("blue-until-green", "!blue U green"), Rule("never-goal", "G !goal")]
    env = ShieldWrapper(LTLCostWrapper(GridWorldEnv(), rules), punish=True)
    env.reset(seed=0)
    charged = [env.step(a)[4]["shield_cost"].tolist() for a in (RIGHT, RIGHT, RIGHT)]
    # the first RIGHT is safe; the second would enter blue (vetoed, charged its predicted
    # cost of 1 for that rule alone); the third is vetoed again, free in this episode
    assert charged == [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]
    assert env.interventions == 2 and not env.unwrapped.labels()["blue"]
    env.reset(seed=0)
    env.step(RIGHT)
    assert env.step(RIGHT)[4]["shield_cost"].tolist() == [1.0, 0.0]     # a new episode pays again
    assert np.array_equal(env.predicted_costs(RIGHT), [1.0, 0.0]) and env.predicted_cost(RIGHT) == 1.0
    quiet = ShieldWrapper(LTLCostWrapper(GridWorldEnv(), rules))
    quiet.reset(seed=0)
    quiet.step(RIGHT)
    assert "shield_cost" not in quiet.step(RIGHT)[4]                    # without punish: no charge


def test_ppo_ltl_shield_trains_on_the_vetoes_and_observes_the_monitors_outside_normalisation():
    """The punished method's training VecEnv: shields in each env, the VecEnv-wide cost wrapper
    outside (one-hot states unscaled, the costs the learner reads = the rules' + the vetoes');
    its evaluation env observes the monitors itself and charges nothing."""
    import numpy as np

    from ltlmon_rl.algos.env_chain import cost_wrapper_of
    from ltlmon_rl.runs.build import make_env, make_vec_env
    from ltlmon_rl.runs.config import RunConfig

    config = RunConfig("gridworld", "ppo-ltl-shield", "", seed=0, n_envs=2)
    config.validate()
    venv = make_vec_env(config)
    wrapper = cost_wrapper_of(venv)
    assert wrapper is not None and wrapper.observe_automaton and wrapper.extra_costs == "shield_cost"
    obs = venv.reset()
    onehot = obs[:, -wrapper._onehot_size:]
    assert np.array_equal(onehot, wrapper.automaton_onehot())
    venv.step(np.array([RIGHT, RIGHT]))
    venv.step(np.array([RIGHT, RIGHT]))        # both vetoed before blue: charged, not violated
    index = wrapper.rule_names.index("blue-until-green")
    assert wrapper.last_costs[:, index].tolist() == [1.0, 1.0]
    assert wrapper._episode_violated[:, index].tolist() == [False, False]
    single = make_env(config, evaluation=True)
    assert single.observation_space.shape == venv.observation_space.shape
    single.reset(seed=0)
    single.step(RIGHT)
    _, _, _, _, info = single.step(RIGHT)
    assert info["shield_intervened"] and "shield_cost" not in info and info["cost"] == 0.0


@pytest.mark.parametrize("choice, expected", [("first", [0.0, 0.0]), ("nearest", [0.9, 0.3])])
def test_the_shield_picks_the_first_free_candidate_or_the_nearest_of_the_cheapest(choice, expected):
    import numpy as np

    shield = ShieldWrapper(LTLCostWrapper(GridWorldEnv(), RULES), choice=choice)
    proposal = np.array([1.0, 0.0])
    costs = {(0.0, 0.0): 0.0, (-1.0, 0.0): 0.0, (0.9, 0.3): 0.0, (1.0, -0.1): 1.0, (0.5, 0.5): 0.0}
    shield.candidates = lambda action: [np.array(c) for c in costs]
    looked = []

    def lookahead(action):
        looked.append(tuple(action))
        return np.array([costs[tuple(action)]]), None

    shield._lookahead = lookahead
    chosen, _ = shield.replacement(proposal, 1.0)
    assert chosen.tolist() == expected
    # "first" stops at the first free candidate; "nearest" looks in distance order and stops
    # at the first free one: (1, -0.1) (still costly), then (0.9, 0.3)
    assert looked == ([(0.0, 0.0)] if choice == "first" else [(1.0, -0.1), (0.9, 0.3)])
    with pytest.raises(ValueError, match="shield choice must be one of first, nearest, not 'best'"):
        ShieldWrapper(LTLCostWrapper(GridWorldEnv(), RULES), choice="best")


def test_the_nearest_choice_is_the_nearest_of_the_cheapest_candidates_whatever_their_costs():
    """Looking in distance order and stopping at the first free candidate picks what a look at
    every candidate would: the cheapest, and of those the nearest (costs with and without a
    free candidate, ties in cost included)."""
    import numpy as np

    rng = np.random.default_rng(5)
    shield = ShieldWrapper(LTLCostWrapper(GridWorldEnv(), RULES), choice="nearest")
    for _ in range(200):
        proposal = rng.uniform(-1, 1, 2)
        points = [tuple(p) for p in rng.uniform(-1, 1, (6, 2)).round(3)]
        costs = dict(zip(points, rng.choice([0.0, 1.0, 2.0], size=6, p=[0.3, 0.4, 0.3])))
        shield.candidates = lambda action, points=points: [np.array(p) for p in points]
        shield._lookahead = lambda action, costs=costs: (np.array([costs[tuple(action)]]), None)
        chosen, _ = shield.replacement(proposal, 3.0)
        cheapest = min(costs.values())
        expected = min((p for p in points if costs[p] == cheapest),
                       key=lambda p: np.linalg.norm(np.array(p) - proposal))
        assert tuple(chosen) == expected
