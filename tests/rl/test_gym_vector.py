"""LTLCostVectorWrapper: per env, step for step, what one LTLCostWrapper per sub-environment gives."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.vector import AsyncVectorEnv, AutoresetMode, SyncVectorEnv  # noqa: E402

from ltlmon.runtime.costs import Rule  # noqa: E402
from ltlmon_rl import FunctionLabeler, LTLCostWrapper  # noqa: E402
from ltlmon_rl.envs.gridworld import GridWorldEnv  # noqa: E402
from ltlmon_rl.wrappers.gym_vector import LTLCostVectorWrapper  # noqa: E402
from ltlmon_rl.wrappers.wrapper import LabelInfoWrapper  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
# every cost feature: restart after a violation, stay violated, a pending cost, and
# end-of-episode charges of an eventuality
RULES = [Rule("blue-until-green", "!blue U green", weight=1.0),
         Rule("never-blue", "G !blue", weight=0.5, on_violation="stay"),
         Rule("see-yellow", "F yellow", weight=2.0, on_violation="stay", at_end="charge", pending=0.01),
         Rule("green-then-goal", "G(green -> F goal)", weight=1.5, at_end="charge")]
LAYOUT = ("S.b.G", ".y#..", "..g..")
MAX_STEPS = (6, 9, 13)
N_ENVS = len(MAX_STEPS)
PER_RULE_KEYS = ("costs", "verdicts", "automaton_states")


def grid(max_steps: int) -> GridWorldEnv:
    return GridWorldEnv(layout=LAYOUT, max_steps=max_steps)


def reference(observe=False, memoryless=False, mode=AutoresetMode.NEXT_STEP):
    """One LTLCostWrapper per sub-environment, batched by gymnasium."""
    return SyncVectorEnv([lambda m=m: LTLCostWrapper(grid(m), RULES, observe_automaton=observe,
                                                     memoryless=memoryless) for m in MAX_STEPS],
                         autoreset_mode=mode)


def wrapped(observe=False, memoryless=False, mode=AutoresetMode.NEXT_STEP, vector=SyncVectorEnv,
            labeler=None):
    return LTLCostVectorWrapper(vector([lambda m=m: grid(m) for m in MAX_STEPS], autoreset_mode=mode), RULES,
                                labeler=labeler, observe_automaton=observe, memoryless=memoryless)


def masked(infos, key, n=N_ENVS):
    """``(values, mask)`` of a vector-info key, an all-false mask where the key is absent."""
    if key not in infos:
        return None, np.zeros(n, dtype=bool)
    return infos[key], infos[f"_{key}"]


def assert_same_infos(ref, ours):
    """Our batched infos say, env by env, what the per-env wrappers' batched infos say."""
    for key in ("cost", "cost_vector"):
        ref_values, ref_mask = masked(ref, key)
        values, mask = masked(ours, key)
        assert np.array_equal(ref_mask, mask), key
        if mask.any():
            assert np.allclose(ref_values[mask], values[mask]), key
            assert not values[~mask].any(), key
    for key in PER_RULE_KEYS:
        ref_values, ref_mask = masked(ref, key)
        values, mask = masked(ours, key)
        assert np.array_equal(ref_mask, mask), key
        if not mask.any():
            continue
        for rule in RULES:
            r_col, r_mask = masked(ref_values, rule.name)
            col, m = masked(values, rule.name)
            assert np.array_equal(r_mask & ref_mask, m & mask), (key, rule.name)
            sel = r_mask & ref_mask
            if key == "costs":
                assert np.allclose(r_col[sel], col[sel]), (key, rule.name)
            else:
                assert list(r_col[sel]) == list(col[sel]), (key, rule.name)
    # LTLCostWrapper lists the violated rules' names; we give a bool per rule
    ref_values, ref_mask = masked(ref, "violations")
    values, mask = masked(ours, "violations")
    assert np.array_equal(ref_mask, mask)
    for i in np.flatnonzero(mask):
        assert sorted(ref_values[i]) == sorted(r.name for r in RULES if values[r.name][i])
    ref_values, ref_mask = masked(ref, "ltl_episode")
    values, mask = masked(ours, "ltl_episode")
    assert np.array_equal(ref_mask, mask)
    for key in ("costs", "violated"):
        if mask.any():
            assert np.array_equal(values[f"_{key}"], mask)
            assert np.allclose(ref_values[key][mask], values[key][mask]), key


def run_both(ref, ours, steps, seed=0, check_infos=True):
    """Step both on the same random actions; return (episodes ended, end charges of 'see-yellow')."""
    assert ref.observation_space == ours.observation_space
    assert ref.single_observation_space == ours.single_observation_space
    obs_r, info_r = ref.reset(seed=3)
    obs_o, info_o = ours.reset(seed=3)
    assert np.array_equal(obs_r, obs_o)
    for rule in RULES:
        assert np.array_equal(info_r["automaton_states"][rule.name], info_o["automaton_states"][rule.name])
    rng = np.random.default_rng(seed)
    episodes = charged = 0
    for _ in range(steps):
        actions = rng.integers(0, 4, size=N_ENVS)
        obs_r, rew_r, term_r, trunc_r, info_r = ref.step(actions)
        obs_o, rew_o, term_o, trunc_o, info_o = ours.step(actions)
        assert np.array_equal(obs_r, obs_o)
        assert np.array_equal(rew_r, rew_o)
        assert np.array_equal(term_r, term_o) and np.array_equal(trunc_r, trunc_o)
        if check_infos:
            assert_same_infos(info_r, info_o)
        if "ltl_episode" in info_r:
            ended = info_r["_ltl_episode"]
            episodes += int(ended.sum())
            charged += sum("see-yellow" in info_r["violations"][i] for i in np.flatnonzero(ended))
    return episodes, charged


@pytest.mark.parametrize("observe", [False, True])
@pytest.mark.parametrize("memoryless", [False, True])
def test_sync_agrees_with_one_wrapper_per_env(observe, memoryless):
    episodes, charged = run_both(reference(observe, memoryless), wrapped(observe, memoryless), 400)
    assert episodes > 30
    # end-of-episode charges happened (not in memoryless mode, which has no memory for them)
    assert (charged > 0) != memoryless


@pytest.mark.parametrize("labeler", ["self", FunctionLabeler(lambda env: env.labels(),
                                                             ("blue", "green", "yellow", "goal"))])
def test_a_labeler_on_each_sub_env_gives_the_same(labeler):
    ours = wrapped(observe=True, labeler=labeler)
    run_both(reference(observe=True), ours, 150)
    _, _, _, _, infos = ours.step(np.zeros(N_ENVS, dtype=int))
    assert set(infos["labels"]) >= {"blue", "_blue", "goal", "_goal"}


def test_labels_through_a_label_info_wrapper():
    """An env that does not report its labels: LabelInfoWrapper(env, labeler) inside the factory."""

    class Silent(gym.Wrapper):
        def reset(self, **kwargs):
            obs, _ = self.env.reset(**kwargs)
            return obs, {}

        def step(self, action):
            obs, reward, terminated, truncated, _ = self.env.step(action)
            return obs, reward, terminated, truncated, {}

    def labels(env):
        return env.unwrapped.labels()

    props = ("blue", "green", "yellow", "goal")
    with pytest.raises(KeyError, match="LabelInfoWrapper"):
        venv = LTLCostVectorWrapper(SyncVectorEnv([lambda: Silent(grid(6))]), RULES)
        venv.reset(seed=0)
        venv.step(np.zeros(1, dtype=int))
    ours = LTLCostVectorWrapper(
        SyncVectorEnv([lambda m=m: LabelInfoWrapper(Silent(grid(m)), labels, propositions=props)
                       for m in MAX_STEPS]), RULES, observe_automaton=True)
    run_both(reference(observe=True), ours, 120)


def test_numpy_bool_labels():
    """Labels as numpy bools: gymnasium batches them into object arrays, read all the same."""

    class NumpyLabels(gym.Wrapper):
        def step(self, action):
            obs, reward, terminated, truncated, info = self.env.step(action)
            labels = {k: np.bool_(v) for k, v in info["labels"].items()}
            return obs, reward, terminated, truncated, {"labels": labels}

    ours = LTLCostVectorWrapper(SyncVectorEnv([lambda m=m: NumpyLabels(grid(m)) for m in MAX_STEPS]), RULES,
                                observe_automaton=True)
    run_both(reference(observe=True), ours, 120)


def test_same_step_autoreset():
    """SAME_STEP: the last step's costs from final_info's labels; the reset observation carries the
    initial monitor states and final_obs the terminal ones."""
    mode = AutoresetMode.SAME_STEP
    ref, ours = reference(observe=True, mode=mode), wrapped(observe=True, mode=mode)
    ref.reset(seed=3)
    ours.reset(seed=3)
    rng = np.random.default_rng(1)
    episodes = 0
    for _ in range(200):
        actions = rng.integers(0, 4, size=N_ENVS)
        obs_r, rew_r, _, _, info_r = ref.step(actions)
        obs_o, rew_o, term_o, trunc_o, info_o = ours.step(actions)
        assert np.array_equal(obs_r, obs_o) and np.array_equal(rew_r, rew_o)
        dones = term_o | trunc_o
        if not dones.any():
            assert_same_infos(info_r, info_o)
            continue
        episodes += int(dones.sum())
        final = info_r["final_info"]  # the per-env wrappers' last-step infos
        for i in np.flatnonzero(dones):
            assert np.allclose(final["cost_vector"][i], info_o["cost_vector"][i])
            assert np.allclose(final["ltl_episode"]["costs"][i], info_o["ltl_episode"]["costs"][i])
            assert np.array_equal(info_r["final_obs"][i], info_o["final_obs"][i])
        for i in np.flatnonzero(~dones):
            assert np.allclose(info_r["cost_vector"][i], info_o["cost_vector"][i])
    assert episodes > 10
    with pytest.raises(ValueError, match="SAME_STEP"):
        wrapped(mode=mode, labeler="self")


def test_disabled_autoreset_and_partial_reset():
    mode = AutoresetMode.DISABLED
    ref, ours = reference(observe=True, mode=mode), wrapped(observe=True, mode=mode)
    ref.reset(seed=3)
    ours.reset(seed=3)
    rng = np.random.default_rng(2)
    resets = 0
    for _ in range(150):
        actions = rng.integers(0, 4, size=N_ENVS)
        obs_r, _, term, trunc, info_r = ref.step(actions)
        obs_o, _, _, _, info_o = ours.step(actions)
        assert np.array_equal(obs_r, obs_o)
        assert_same_infos(info_r, info_o)
        dones = term | trunc
        if dones.any():
            resets += 1
            options = {"reset_mask": dones.copy()}
            obs_r, _ = ref.reset(options=dict(options))
            obs_o, info = ours.reset(options=options)
            assert "reset_mask" in options  # the caller's options are left alone
            assert np.array_equal(obs_r, obs_o)
            assert np.array_equal(info["_automaton_states"], dones)
    assert resets > 5


def test_async_vector_env():
    try:
        ours = wrapped(observe=True, vector=AsyncVectorEnv)
    except (OSError, RuntimeError) as err:  # pragma: no cover - no processes here
        pytest.skip(f"AsyncVectorEnv unavailable: {err}")
    ref = reference(observe=True)
    try:
        episodes, charged = run_both(ref, ours, 60)
    finally:
        ours.close()
        ref.close()
    assert episodes > 5 and charged > 0
    with pytest.raises(TypeError, match="LabelInfoWrapper"):
        wrapped(vector=AsyncVectorEnv, labeler="self").close()


def test_end_of_episode_charge_on_the_last_step():
    venv = wrapped()
    venv.reset(seed=0)
    # UP runs into the wall: 6 steps in the first env, nothing true but the start cell
    for _ in range(6):
        _, _, term, trunc, infos = venv.step(np.zeros(N_ENVS, dtype=int))
    dones = term | trunc
    assert dones.tolist() == [True, False, False]
    assert infos["_ltl_episode"].tolist() == [True, False, False]
    # F yellow never held: charged 2.0 at the end, plus the pending 0.01 of its 6 undecided steps
    assert infos["ltl_episode"]["costs"][0].tolist() == pytest.approx([0.0, 0.0, 2.06, 0.0])
    assert infos["ltl_episode"]["violated"][0].tolist() == [False, False, True, False]
    assert infos["cost_vector"][0].tolist() == pytest.approx([0.0, 0.0, 2.01, 0.0])
    assert infos["cost"][0] == pytest.approx(2.01)
    assert infos["violations"]["see-yellow"].tolist() == [True, False, False]
    assert venv.last_events[:, 2].tolist() == [True, False, False]
    # the autoreset step: the first env is reset, reads nothing and costs nothing
    _, reward, _, _, infos = venv.step(np.zeros(N_ENVS, dtype=int))
    assert reward[0] == 0.0 and infos["_cost"].tolist() == [False, True, True]
    assert infos["cost_vector"][0].tolist() == [0.0] * 4
    assert [infos["automaton_states"][r.name][0] for r in RULES] == [0] * 4
    # the next episode is charged afresh
    for _ in range(6):
        _, _, _, _, infos = venv.step(np.zeros(N_ENVS, dtype=int))
    assert infos["ltl_episode"]["costs"][0].tolist() == pytest.approx([0.0, 0.0, 2.06, 0.0])


def test_observe_automaton_shapes():
    base = grid(6).observation_space.shape[0]
    ours = wrapped(observe=True)
    sizes = ours.monitor_sizes
    assert len(sizes) == len(RULES)
    single = LTLCostWrapper(grid(6), RULES, observe_automaton=True)
    assert sizes == single.monitor_sizes
    assert ours.single_observation_space.shape == (base + sum(sizes),)
    assert ours.observation_space.shape == (N_ENVS, base + sum(sizes))
    obs, _ = ours.reset(seed=0)
    assert obs.shape == (N_ENVS, base + sum(sizes)) and obs.dtype == np.float32
    assert ours.observation_space.contains(obs)
    tail = obs[:, base:]
    starts = np.cumsum((0,) + sizes[:-1])
    assert (tail.sum(axis=1) == len(RULES)).all() and (tail[:, starts] == 1.0).all()
    for _ in range(3):
        obs, *_ = ours.step(np.full(N_ENVS, 2))  # DOWN, DOWN to the yellow cell: "F yellow" satisfied
        assert ours.observation_space.contains(obs)
        onehot = ours.automaton_onehot()
        assert np.array_equal(obs[:, base:], onehot)
        assert np.array_equal(onehot.argmax(axis=1) if len(RULES) == 1 else
                              np.stack([onehot[:, s:s + n].argmax(axis=1) for s, n in zip(starts, sizes)], 1),
                              ours.last_states)
    assert wrapped().observation_space == SyncVectorEnv([lambda: grid(6)] * N_ENVS).observation_space


def test_observe_automaton_on_a_dict_observation():
    class DictGrid(gym.ObservationWrapper):
        def __init__(self, env):
            super().__init__(env)
            self.observation_space = gym.spaces.Dict({"position": env.observation_space})

        def observation(self, obs):
            return {"position": obs}

    ours = LTLCostVectorWrapper(SyncVectorEnv([lambda: DictGrid(grid(6))] * 2), RULES, observe_automaton=True)
    obs, _ = ours.reset(seed=0)
    total = sum(ours.monitor_sizes)
    assert ours.single_observation_space["automaton"].shape == (total,)
    assert obs["automaton"].shape == (2, total) and obs["position"].shape == (2, 15)
    obs, *_ = ours.step(np.array([1, 1]))
    assert ours.observation_space.contains(obs)


def test_missing_labels_are_named_or_read_as_false():
    rules = [Rule("no-red", "G !red")]
    venv = LTLCostVectorWrapper(SyncVectorEnv([lambda: grid(6)]), rules)
    venv.reset(seed=0)
    with pytest.raises(KeyError, match="red"):
        venv.step(np.zeros(1, dtype=int))
    venv = LTLCostVectorWrapper(SyncVectorEnv([lambda: grid(6)]), rules, missing_as_false=True)
    venv.reset(seed=0)
    _, _, _, _, infos = venv.step(np.zeros(1, dtype=int))
    assert infos["cost"].tolist() == [0.0]
    with pytest.raises(ValueError, match="red"):
        LTLCostVectorWrapper(SyncVectorEnv([lambda: grid(6)]), rules, labeler="self")


def test_info_dicts_off_keeps_the_arrays():
    venv = LTLCostVectorWrapper(SyncVectorEnv([lambda m=m: grid(m) for m in MAX_STEPS]), RULES,
                                info_dicts=False)
    venv.reset(seed=0)
    for _ in range(3):
        _, _, _, _, infos = venv.step(np.ones(N_ENVS, dtype=int))
    assert {"cost", "cost_vector"} <= set(infos) and "costs" not in infos and "verdicts" not in infos
    assert venv.last_costs.shape == (N_ENVS, len(RULES)) and venv.last_states.shape == (N_ENVS, len(RULES))


def test_cleanrl_example_runs():
    """The CleanRL-style PPO-Lagrangian example, for a tiny budget."""
    script = ROOT / "examples" / "cleanrl_ppo_lagrangian.py"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    result = subprocess.run([sys.executable, str(script), "--total-timesteps", "512", "--num-envs", "4",
                             "--num-steps", "64", "--seed", "1"], cwd=ROOT, env=env,
                            capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-4000:]
    assert "lambda" in result.stdout and "iteration 2/2" in result.stdout
