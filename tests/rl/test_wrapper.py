"""LTLCostWrapper on a scripted grid world whose propositions are known."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from ltlmon.runtime.costs import Rule  # noqa: E402
from ltlmon.runtime.spec import parse_spec  # noqa: E402
from ltlmon_rl import FunctionLabeler, LTLCostWrapper  # noqa: E402
from ltlmon_rl.envs.gridworld import GridWorldEnv  # noqa: E402

UP, RIGHT, DOWN, LEFT = range(4)
RULES = [Rule("blue-until-green", "!blue U green", weight=1.0),
         Rule("no-blue-twice", "G(blue -> X G !blue)", weight=0.5, on_violation="stay")]
SHORT_ROUTE = [RIGHT, RIGHT, RIGHT, RIGHT]            # S . b . G along the top row
LONG_ROUTE = [DOWN, DOWN, RIGHT, RIGHT, RIGHT, RIGHT, UP, UP]


def run(env, actions):
    obs, info = env.reset(seed=0)
    out = [(obs, 0.0, False, info)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, terminated, info))
    return out


def test_costs_and_verdicts_on_the_short_route():
    env = LTLCostWrapper(GridWorldEnv(), RULES)
    steps = run(env, SHORT_ROUTE)
    costs = [info.get("cost") for _, _, _, info in steps[1:]]
    assert costs == [0.0, 1.0, 0.0, 0.0]  # stepping on blue (step 2) violates !blue U green
    info = steps[2][3]
    assert info["violations"] == ["blue-until-green"] and info["labels"]["blue"]
    assert info["costs"] == {"blue-until-green": 1.0, "no-blue-twice": 0.0}
    assert info["verdicts"]["blue-until-green"] == "violated"
    assert info["automaton_states"]["blue-until-green"] == 0  # restarted after the violation
    assert steps[-1][2] is True  # reached the goal


def test_the_long_route_satisfies_the_rule():
    env = LTLCostWrapper(GridWorldEnv(), RULES)
    steps = run(env, LONG_ROUTE)
    assert sum(info["cost"] for _, _, _, info in steps[1:]) == 0.0
    assert steps[-1][3]["verdicts"]["blue-until-green"] == "satisfied"


def test_stay_policy_and_reset():
    env = LTLCostWrapper(GridWorldEnv(), [Rule("once", "G !blue", on_violation="stay", weight=2.0)])
    steps = run(env, [RIGHT, RIGHT, LEFT, RIGHT])
    assert [info["cost"] for _, _, _, info in steps[1:]] == [0.0, 2.0, 0.0, 0.0]
    assert steps[-1][3]["verdicts"]["once"] == "violated"
    env.reset()
    _, _, _, _, info = env.step(RIGHT)
    _, _, _, _, info = env.step(RIGHT)
    assert info["cost"] == 2.0  # the monitor restarted with the episode


def test_observe_automaton_extends_a_box():
    base = GridWorldEnv()
    env = LTLCostWrapper(base, RULES, observe_automaton=True)
    sizes = env.monitor_sizes
    assert env.observation_space.shape == (base.observation_space.shape[0] + sum(sizes),)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    tail = obs[base.observation_space.shape[0]:]
    assert tail.sum() == len(RULES) and tail[0] == 1.0 and tail[sizes[0]] == 1.0  # both monitors at state 0
    for action in (DOWN, DOWN, RIGHT, RIGHT):  # to the green cell: the first rule is satisfied
        obs, *_, info = env.step(action)
    tail = obs[base.observation_space.shape[0]:]
    state = info["automaton_states"]["blue-until-green"]
    assert state != 0 and tail[state] == 1.0 and tail[:sizes[0]].sum() == 1.0


class DictGrid(gym.Wrapper):
    """The grid world with a Dict observation."""

    def __init__(self, env):
        super().__init__(env)
        self.observation_space = gym.spaces.Dict({"position": env.observation_space})

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return {"position": obs}, info

    def step(self, action):
        obs, *rest = self.env.step(action)
        return ({"position": obs}, *rest)


def test_observe_automaton_adds_a_dict_key_and_rejects_other_spaces():
    env = LTLCostWrapper(DictGrid(GridWorldEnv()), RULES, observe_automaton=True)
    assert set(env.observation_space.spaces) == {"position", "automaton"}
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)

    class Discrete(gym.Env):
        observation_space = gym.spaces.Discrete(3)
        action_space = gym.spaces.Discrete(2)
        propositions = ("blue", "green")

        def labels(self):
            return {"blue": False, "green": False}

    with pytest.raises(TypeError, match="needs a Box or a Dict"):
        LTLCostWrapper(Discrete(), RULES, observe_automaton=True)


def test_labeler_functions_and_missing_propositions():
    def labels(env):
        return {"blue": env.unwrapped.position == (0, 2), "green": False}

    env = LTLCostWrapper(GridWorldEnv(), RULES, labeler=labels, propositions=["blue", "green"])
    steps = run(env, [RIGHT, RIGHT])
    assert steps[-1][3]["cost"] == 1.0
    with pytest.raises(ValueError, match=r"does not provide the propositions \['green'\]"):
        LTLCostWrapper(GridWorldEnv(), RULES, labeler=FunctionLabeler(labels, ["blue"]))
    with pytest.raises(TypeError, match="must declare the propositions"):
        LTLCostWrapper(GridWorldEnv(), RULES, labeler=labels)
    with pytest.raises(TypeError, match="does not label itself"):
        LTLCostWrapper(gym.make("CartPole-v1"), RULES)


def test_spec_objects_and_files(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text('[[rules]]\nname = "no-blue"\nformula = "G !blue"\nweight = 3\n')
    for spec in (path, str(path), parse_spec(path.read_text())):
        env = LTLCostWrapper(GridWorldEnv(), spec)
        steps = run(env, [RIGHT, RIGHT])
        assert steps[-1][3]["costs"] == {"no-blue": 3.0}


def make_env():
    return LTLCostWrapper(GridWorldEnv(), RULES, observe_automaton=True)


def test_gymnasium_vector_env():
    envs = gym.vector.SyncVectorEnv([make_env, make_env])
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, make_env().observation_space.shape[0])
    _, _, _, _, info = envs.step(np.array([RIGHT, DOWN]))
    _, _, _, _, info = envs.step(np.array([RIGHT, DOWN]))
    assert info["cost"].tolist() == [1.0, 0.0]
    envs.close()


@pytest.mark.parametrize("vec", ["dummy", "subproc"])
def test_stable_baselines3_vec_envs(vec):
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    cls = DummyVecEnv if vec == "dummy" else SubprocVecEnv
    envs = cls([make_env, make_env])
    envs.reset()
    envs.step(np.array([RIGHT, DOWN]))
    _, _, _, infos = envs.step(np.array([RIGHT, DOWN]))
    assert [i["cost"] for i in infos] == [1.0, 0.0]
    assert infos[0]["violations"] == ["blue-until-green"]
    envs.close()
    assert sb3 is not None


def test_readme_rl_example_runs():
    pytest.importorskip("mujoco")
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    block = readme.split("## Reinforcement learning", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    namespace = {}
    exec(compile(block, "README.md", "exec"), namespace)
    info = namespace["info"]
    assert set(info["costs"]) == {"blue-until-green-then-yellow", "no-wall"}
    assert namespace["obs"].shape == namespace["env"].observation_space.shape


def test_a_past_rule_charges_and_its_state_joins_the_observation():
    # "no second blue visit": a blue step is violated when blue held at some earlier step
    rule = Rule("blue-once", "G(blue -> !Y O blue)", weight=1.0)
    env = LTLCostWrapper(GridWorldEnv(), [rule], observe_automaton=True)
    steps = run(env, [RIGHT, RIGHT, LEFT, RIGHT])   # onto blue (step 2), off, onto blue again (step 4)
    assert [info["cost"] for _, _, _, info in steps[1:]] == [0.0, 0.0, 0.0, 1.0]
    states = [info["automaton_states"]["blue-once"] for _, _, _, info in steps[1:]]
    assert states[0] != states[1]  # the monitor remembers the first visit
    plain = LTLCostWrapper(GridWorldEnv(), [rule])
    assert env.observation_space.shape[0] > plain.observation_space.shape[0]
