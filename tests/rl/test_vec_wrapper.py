"""VecLTLCostWrapper: the same costs, episode summaries and observations as one LTLCostWrapper per env."""

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from ltlmon.runtime.costs import Rule  # noqa: E402
from ltlmon_rl import LTLCostWrapper, VecLTLCostWrapper  # noqa: E402
from ltlmon_rl.envs.gridworld import GridWorldEnv  # noqa: E402
from ltlmon_rl.wrappers.wrapper import LabelInfoWrapper  # noqa: E402

# every cost feature: restart after a violation, stay violated, a pending cost, and
# end-of-episode charges of an eventuality
RULES = [Rule("blue-until-green", "!blue U green", weight=1.0),
         Rule("never-blue", "G !blue", weight=0.5, on_violation="stay"),
         Rule("see-yellow", "F yellow", weight=2.0, on_violation="stay", at_end="charge", pending=0.01),
         Rule("green-then-goal", "G(green -> F goal)", weight=1.5, at_end="charge")]
LAYOUT = ("S.b.G", ".y#..", "..g..")
N_ENVS = 3


def grid(max_steps: int):
    return GridWorldEnv(layout=LAYOUT, max_steps=max_steps)


def per_env(observe: bool, memoryless: bool):
    return DummyVecEnv([lambda m=m: LTLCostWrapper(grid(m), RULES, observe_automaton=observe, memoryless=memoryless)
                        for m in (6, 9, 13)])


def vectorised(observe: bool, memoryless: bool):
    return VecLTLCostWrapper(DummyVecEnv([lambda m=m: LabelInfoWrapper(grid(m)) for m in (6, 9, 13)]), RULES,
                             observe_automaton=observe, memoryless=memoryless)


@pytest.mark.parametrize("observe", [False, True])
@pytest.mark.parametrize("memoryless", [False, True])
def test_same_costs_and_observations_as_one_wrapper_per_env(observe, memoryless):
    a, b = per_env(observe, memoryless), vectorised(observe, memoryless)
    assert a.observation_space == b.observation_space
    for venv in (a, b):
        venv.seed(3)
    obs_a, obs_b = a.reset(), b.reset()
    assert np.array_equal(obs_a, obs_b)
    rng = np.random.default_rng(0)
    episodes = charged = 0
    for _ in range(400):
        actions = rng.integers(0, 4, size=N_ENVS)
        obs_a, rew_a, done_a, infos_a = a.step(actions)
        obs_b, rew_b, done_b, infos_b = b.step(actions)
        assert np.array_equal(obs_a, obs_b) and np.array_equal(rew_a, rew_b) and np.array_equal(done_a, done_b)
        for ia, ib in zip(infos_a, infos_b):
            assert np.allclose(ia["cost_vector"], ib["cost_vector"]) and ia["cost"] == pytest.approx(ib["cost"])
            assert ia["costs"] == pytest.approx(ib["costs"]) and ia["verdicts"] == ib["verdicts"]
            assert ia["automaton_states"] == ib["automaton_states"]
            assert sorted(ia["violations"]) == sorted(ib["violations"])
            assert ("ltl_episode" in ia) == ("ltl_episode" in ib)
            if "ltl_episode" in ia:
                episodes += 1
                charged += "see-yellow" in ia["violations"]
                for key in ("costs", "violated"):
                    assert np.allclose(ia["ltl_episode"][key], ib["ltl_episode"][key])
                assert np.array_equal(ia["terminal_observation"], ib["terminal_observation"])
    assert episodes > 30
    # end-of-episode charges happened (not in memoryless mode, which has no memory for them)
    assert (charged > 0) != memoryless


@pytest.mark.parametrize("build", [per_env, vectorised])
def test_memoryless_costs_observe_monitors_that_remember(build):
    """ppo-lag's costs restart their monitors every step; what it observes (with the automaton
    state) is the monitors that run through the episode, as evaluation shows them."""
    runs = {}
    for observe, memoryless in [(True, True), (True, False), (False, True)]:
        venv = build(observe, memoryless)
        venv.seed(3)
        rng = np.random.default_rng(0)
        record = [(venv.reset(), None, None)]
        for _ in range(200):
            obs, _, dones, infos = venv.step(rng.integers(0, 4, size=N_ENVS))
            terminal = [np.asarray(i.get("terminal_observation", ())) for i in infos]
            record.append((obs, np.array([i["cost_vector"] for i in infos]), terminal))
        runs[observe, memoryless] = record
    width = grid(6).observation_space.shape[0]
    seen_states = set()
    for (obs, costs, terminal), (full_obs, _, full_terminal), (_, plain_costs, _) in zip(
            runs[True, True], runs[True, False], runs[False, True]):
        assert np.array_equal(obs, full_obs)                   # the observation of the monitors that remember
        if costs is not None:
            assert np.array_equal(costs, plain_costs)          # the costs of the restarted ones
            assert all(np.array_equal(t, f) for t, f in zip(terminal, full_terminal))
        seen_states.add(obs[:, width:].tobytes())
    assert len(seen_states) > 5                                # the states do change


def test_end_of_episode_charge_once_per_episode():
    venv = vectorised(observe=False, memoryless=False)
    venv.reset()
    # UP runs into the wall: 6 steps in the first env, nothing true but the start cell
    for step in range(6):
        _, _, dones, infos = venv.step(np.zeros(N_ENVS, dtype=int))
    assert dones.tolist() == [True, False, False]
    episode = infos[0]["ltl_episode"]
    # F yellow never held: charged 2.0 at the end, plus the pending 0.01 of its 6 undecided steps
    assert episode["costs"].tolist() == pytest.approx([0.0, 0.0, 2.06, 0.0])
    assert episode["violated"].tolist() == [False, False, True, False]
    assert infos[0]["cost_vector"].tolist() == pytest.approx([0.0, 0.0, 2.01, 0.0])


def test_missing_labels_are_named():
    import gymnasium as gym

    class NoLabels(gym.Wrapper):
        def step(self, action):
            obs, reward, terminated, truncated, info = self.env.step(action)
            return obs, reward, terminated, truncated, {k: v for k, v in info.items() if k != "labels"}

    venv = VecLTLCostWrapper(DummyVecEnv([lambda: NoLabels(grid(5))]), RULES)
    venv.reset()
    with pytest.raises(KeyError, match="LabelInfoWrapper"):
        venv.step(np.zeros(1, dtype=int))


@pytest.mark.parametrize("name", ["gridworld", "gridworld-memory", "zones", "highway"])
def test_built_in_envs_report_their_labels_in_info(name):
    # the training VecEnv reads info["labels"] without a LabelInfoWrapper
    from ltlmon_rl.wrappers.labelers import SelfLabeler
    from ltlmon_rl.registry import ENVS

    if name == "zones":
        pytest.importorskip("mujoco")
    if name == "highway":
        pytest.importorskip("highway_env")
    env = ENVS[name].make(0)
    labeler = SelfLabeler(env)
    _, info = env.reset(seed=0)
    assert info["labels"] == dict(labeler(env))
    for _ in range(5):
        *_, info = env.step(env.action_space.sample())
        assert info["labels"] == dict(labeler(env))


def test_extra_costs_join_the_step_and_episode_costs_but_not_the_violations():
    class Charged(LabelInfoWrapper):
        def step(self, action):
            obs, reward, terminated, truncated, info = super().step(action)
            info["extra"] = np.array([0.25])
            return obs, reward, terminated, truncated, info

    rules = [Rule("blue-until-green", "!blue U green")]
    venv = VecLTLCostWrapper(DummyVecEnv([lambda: Charged(GridWorldEnv())]), rules, extra_costs="extra")
    venv.reset()
    venv.step(np.array([1]))                   # RIGHT: safe, charged the extra cost only
    assert venv.last_costs.tolist() == [[0.25]] and not venv._episode_violated.any()
    venv.step(np.array([1]))                   # RIGHT into blue: the rule's cost as well
    assert venv.last_costs.tolist() == [[1.25]] and venv._episode_costs.tolist() == [[1.5]]
    assert venv._episode_violated.tolist() == [[True]]
    plain = VecLTLCostWrapper(DummyVecEnv([lambda: LabelInfoWrapper(GridWorldEnv())]), rules, extra_costs="extra")
    plain.reset()
    with pytest.raises(KeyError, match="info\\['extra'\\]"):
        plain.step(np.array([1]))
