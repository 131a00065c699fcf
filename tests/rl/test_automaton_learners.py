"""What makes a learner read the monitor state: counterfactual monitor experience for the
cost critic, networks that embed or gate on the state, and the constraint reports."""

import warnings

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
torch = pytest.importorskip("torch")

from ltlmon import Rule, VectorCostModel  # noqa: E402
from ltlmon_rl.algos.counterfactual import counterfactual_rows  # noqa: E402
from ltlmon_rl.algos.env_chain import StateLayout  # noqa: E402
from ltlmon_rl.algos.features import AutomatonStateExtractor, extractor_kwargs  # noqa: E402
from ltlmon_rl.runs.config import RunConfig  # noqa: E402
from ltlmon_rl.runs.evaluation import evaluate, format_table  # noqa: E402
from ltlmon_rl.runs.training import train  # noqa: E402

FAST = {"n_steps": 64, "batch_size": 64, "n_epochs": 2}
RULES = [Rule("until", "!a W b", on_violation="stay"), Rule("never", "G !c", on_violation="reset")]


def _onehot_obs(env_part: np.ndarray, states: np.ndarray, sizes) -> np.ndarray:
    blocks = [np.eye(n, dtype=np.float32)[states[:, k]] for k, n in enumerate(sizes)]
    return np.concatenate([env_part.astype(np.float32)] + blocks, axis=1)


def test_state_layout_reads_and_writes_the_one_hot_blocks():
    layout = StateLayout(3, (3, 2))
    states = np.asarray([[0, 1], [2, 0], [1, 1]])
    obs = _onehot_obs(np.random.default_rng(0).normal(size=(3, 3)), states, layout.sizes)
    assert np.array_equal(layout.states(obs), states)
    moved = layout.with_state(obs, 0, np.asarray([2, 2, 0]))
    assert np.array_equal(layout.states(moved), [[2, 1], [2, 0], [0, 1]])
    assert np.array_equal(moved[:, :3], obs[:, :3]) and np.array_equal(layout.states(obs), states)


def test_counterfactual_rows_replay_every_other_state():
    model = VectorCostModel(RULES, 1)
    sizes = tuple(int(n) for n in model.bank.num_states)
    layout = StateLayout(2, sizes)
    rng = np.random.default_rng(3)
    n = 40
    states = np.stack([rng.integers(0, s, n) for s in sizes], axis=1)
    letters = rng.integers(0, 1 << len(model.atoms), n)
    done = rng.random(n) < 0.2
    obs = _onehot_obs(rng.normal(size=(n, 2)), states, sizes)
    next_obs = _onehot_obs(rng.normal(size=(n, 2)), states, sizes)
    rows = counterfactual_rows(model, layout, obs, next_obs, letters, done)
    assert len(rows) == n * sum(s - 1 for s in sizes)
    row_states, next_states = layout.states(rows.obs), layout.states(rows.next_obs)
    for i in range(len(rows)):
        k = rows.rule[i]
        source = np.flatnonzero((obs[:, :2] == rows.obs[i, :2]).all(axis=1))[0]
        assert row_states[i, k] != states[source, k]          # another state than the env's
        expected = row_states[i].copy()
        cost, nxt = model.step_from(expected[None], letters[source:source + 1], ended=done[source:source + 1])
        assert rows.cost[i] == pytest.approx(cost[0, k]) and next_states[i, k] == nxt[0, k]
        assert rows.not_done[i] == (not done[source])
        # the other rules' blocks are the env's own
        others = [j for j in range(len(sizes)) if j != k]
        assert np.array_equal(row_states[i, others], states[source, others])


def test_film_starts_state_blind_and_embed_does_not():
    space = __import__("gymnasium").spaces.Box(-np.inf, np.inf, (4 + 3 + 2,), np.float32)
    env_part = torch.randn(5, 4)
    a = torch.cat([env_part, torch.eye(3)[[0] * 5], torch.eye(2)[[0] * 5]], dim=1)
    b = torch.cat([env_part, torch.eye(3)[[2] * 5], torch.eye(2)[[1] * 5]], dim=1)
    film = AutomatonStateExtractor(space, 4, (3, 2), mode="film")
    assert torch.allclose(film(a), film(b))      # zero-initialised gates: one network at first
    with torch.no_grad():
        film.scale[0].weight[:, 2] = 1.0            # state 2 of rule 0 doubles every unit
    assert torch.allclose(film(b), 2 * film(a))
    embed = AutomatonStateExtractor(space, 4, (3, 2), mode="embed")
    assert embed.features_dim == 4 + 2 * 16
    assert not torch.allclose(embed(a), embed(b)) and torch.allclose(embed(a)[:, :4], env_part)
    with pytest.raises(ValueError, match="cannot hold"):
        AutomatonStateExtractor(space, 5, (3, 2))
    with pytest.raises(ValueError, match="unknown automaton_features"):
        extractor_kwargs("gated", 4, (3, 2))


@pytest.mark.parametrize("features", ["embed", "film"])
def test_networks_on_the_monitor_state_train_save_and_evaluate(tmp_path, features):
    config = RunConfig(env="gridworld-memory", method="ppo-ltl", spec="specs/gridworld.toml", steps=256,
                       algo={**FAST, "automaton_features": features})
    model = train(config, tmp_path, quiet=True)
    assert isinstance(model.policy.features_extractor, AutomatonStateExtractor)
    assert model.policy.features_extractor.mode == features
    result = evaluate(tmp_path, episodes=2)          # rebuilt from the config, weights filled in
    assert result["episodes"] == 2


@pytest.mark.parametrize("features", ["embed", "film"])
def test_a_policy_keeps_the_state_tables_own_initialisation(features):
    # SB3 re-initialises every Linear of a policy's extractor orthogonally while it builds
    from ltlmon_rl.runs.build import build_model

    config = RunConfig(env="gridworld-memory", method="ppo-ltl", spec="specs/gridworld.toml", steps=64,
                       algo={**FAST, "automaton_features": features})
    extractor = build_model(config).policy.features_extractor
    if features == "film":
        assert all(not t.weight.any() for t in (*extractor.scale, *extractor.shift))
    else:       # N(0, 1) entries, not an orthogonal matrix of gain sqrt(2)
        weights = torch.cat([t.weight.detach().flatten() for t in extractor.tables])
        gram = extractor.tables[0].weight.detach().T @ extractor.tables[0].weight.detach()
        assert 0.5 < float(weights.std()) < 1.5 and not torch.allclose(gram, 2 * torch.eye(len(gram)), atol=1e-3)


def test_a_state_network_needs_the_state_in_the_observation(tmp_path):
    config = RunConfig(env="gridworld-memory", method="ppo-lag", spec="specs/gridworld.toml", steps=64,
                       algo={**FAST, "automaton_features": "film"})
    with pytest.raises(ValueError, match="observe the automaton"):
        train(config, tmp_path, quiet=True)


def test_counterfactual_costs_train_the_separate_critic_on_more_rows(tmp_path):
    config = RunConfig(env="gridworld-memory", method="ppo-ltl", spec="specs/gridworld.toml", steps=1024,
                       algo={**FAST, "cost_critic": "separate", "counterfactual_costs": True})
    train(config, tmp_path, quiet=True)
    header, *rows = (tmp_path / "progress.csv").read_text().splitlines()
    column = header.split(",").index("train/counterfactual_rows")
    logged = [float(r.split(",")[column]) for r in rows if r.split(",")[column]]
    # gridworld.toml's one rule has 3 monitor states: 2 replays of each of a rollout's 4 x 64 steps
    assert logged and set(logged) == {512.0}


@pytest.mark.parametrize("method, algo, words", [
    ("ppo-ltl", {"counterfactual_costs": True}, "cost_critic='separate'"),
    ("ppo-lag", {"counterfactual_costs": True, "cost_critic": "separate"}, "not memoryless"),
])
def test_counterfactual_costs_refuse_what_they_cannot_replay(tmp_path, method, algo, words):
    config = RunConfig(env="gridworld-memory", method=method, spec="specs/gridworld.toml", steps=64,
                       observe_automaton=True, algo={**FAST, **algo})
    with pytest.raises(ValueError, match=words):
        train(config, tmp_path, quiet=True)


def test_a_multiplier_at_its_cap_warns_and_the_evaluation_says_which_limits_hold(tmp_path):
    config = RunConfig(env="gridworld", method="ppo-ltl", spec="specs/gridworld.toml", steps=256,
                       algo={**FAST, "lambda_max": 0.01, "lambda_init": 0.01})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        train(config, tmp_path, quiet=True)
    assert any("reached its cap lambda_max = 0.01" in str(w.message) for w in caught)
    header = (tmp_path / "progress.csv").read_text().splitlines()[0]
    assert "lagrange/blue-until-green/at_cap" in header
    result = evaluate(tmp_path, episodes=3)
    assert result["lambda_max"] == 0.01 and result["limits"] == {"blue-until-green": 0.0}
    text = format_table(result)
    assert "(at its cap)" in text
    met = result["rule_cost"]["blue-until-green"] <= 0.0
    assert ("(met by" if met else "(NOT met by") in text


# -- SAC-Lagrangian and its counterfactual replay -----------------------------------------
SAC_FAST = {"learning_starts": 64, "batch_size": 32, "buffer_size": 2000, "policy_kwargs": {"net_arch": [32, 32]},
            "cost_net_arch": [32, 32], "dual_every": 4}


@pytest.mark.parametrize("method", ["sac", "sac-lag", "sac-ltl"])
def test_sac_methods_train_save_and_evaluate_on_zones(tmp_path, method):
    pytest.importorskip("mujoco")
    from ltlmon_rl.algos import SACLagrangian
    from ltlmon_rl.runs.evaluation import load_trained

    config = RunConfig(env="zones-memory-10hz", method=method, spec="specs/zones-safety.toml", steps=1024,
                       algo=SAC_FAST)
    model = train(config, tmp_path, quiet=True)
    assert isinstance(model, SACLagrangian) and model.num_timesteps >= 1024
    assert model.replay_buffer.fraction == (0.5 if method == "sac-ltl" else 0.0)
    header = (tmp_path / "progress.csv").read_text().splitlines()[0]
    assert "train/cost_critic_loss" in header and "cost/blue-before-green/violation_rate" in header
    # the safe loader rebuilds the run and fills every network: the same deterministic actions
    _, env, loaded, normalize = load_trained(tmp_path)
    obs, _ = env.reset(seed=5)
    for _ in range(5):
        a = model.predict(normalize(obs), deterministic=True)[0]
        assert np.allclose(a, loaded.predict(normalize(obs), deterministic=True)[0])
        obs, *_ = env.step(a)
    probe = torch.as_tensor(normalize(obs)[None], dtype=torch.float32)
    action = torch.zeros((1, env.action_space.shape[0]))
    assert torch.allclose(model.cost_critic(probe, action), loaded.cost_critic(probe, action))
    assert evaluate(tmp_path, episodes=1)["method"] == method


def test_a_resumed_sac_run_trains_on_its_saved_replay_buffer(tmp_path, capsys):
    pytest.importorskip("mujoco")
    from dataclasses import replace

    from ltlmon_rl.runs.model_io import load_model
    from ltlmon_rl.runs.replay_io import FIELDS, replay_path, restore_replay

    config = RunConfig(env="zones-memory-10hz", method="sac-ltl", spec="specs/zones-safety.toml", steps=1024,
                       algo=SAC_FAST)
    model = train(config, tmp_path, quiet=True, checkpoint_every=256)
    saved = replay_path(tmp_path / "model.zip")
    assert saved.exists()
    assert not list((tmp_path / "checkpoints").glob("*.replay.npz"))   # superseded by the final one
    assert list((tmp_path / "checkpoints").glob("*.zip"))
    # a model rebuilt from the file gets the same transitions back, row for row
    rebuilt = load_model(tmp_path / "model.zip", model.get_env(), config)
    assert rebuilt.replay_buffer.pos == 0 and not rebuilt.replay_buffer.full
    assert restore_replay(rebuilt, tmp_path / "model.zip") == "its replay buffer (1024 transitions)"
    for name in FIELDS:
        assert np.array_equal(getattr(rebuilt.replay_buffer, name), getattr(model.replay_buffer, name)), name
    assert rebuilt.replay_buffer.pos == model.replay_buffer.pos
    # a replay of another step count (a save cut off between the model and its replay) is refused
    rebuilt.num_timesteps += 4
    assert "is of step 1024, the model of step 1028" in restore_replay(rebuilt, tmp_path / "model.zip")
    # extending the budget resumes with the buffer, and says so in the run's log
    capsys.readouterr()
    train(replace(config, steps=1280), tmp_path, resume=True)
    # (resume prefers the checkpoint of equal steps, whose replay the final save superseded)
    assert "at 1024 steps, with its replay buffer (1024 transitions)" in capsys.readouterr().out


def test_the_counterfactual_replay_relabels_from_the_monitors():
    from ltlmon_rl.algos.sac_lagrangian import CostReplayBuffer
    from gymnasium import spaces

    model = VectorCostModel(RULES, 1)
    sizes = tuple(int(n) for n in model.bank.num_states)
    layout = StateLayout(2, sizes)
    n_obs = 2 + sum(sizes)
    buffer = CostReplayBuffer(500, spaces.Box(-10, 10, (n_obs,), np.float32), spaces.Box(-1, 1, (1,), np.float32),
                              device="cpu", n_envs=1, num_costs=len(RULES))
    rng = np.random.default_rng(0)
    for t in range(300):
        states = np.stack([rng.integers(0, s, 1) for s in sizes], axis=1)
        obs = _onehot_obs(rng.normal(size=(1, 2)), states, sizes)
        letter = rng.integers(0, 1 << len(model.atoms), 1)
        costs, nxt = model.step_from(states, letter)
        buffer.stage(costs.astype(np.float32), letter, np.zeros(1, dtype=bool))
        buffer.add(obs, _onehot_obs(obs[:, :2], nxt, sizes), np.zeros((1, 1)), np.zeros(1), np.zeros(1),
                   [{}])
    def stored_row(obs_row):     # the stored transition of a sampled row, found by its env part
        return np.flatnonzero((buffer.observations[:300, 0, :2] == obs_row[:2]).all(axis=1))[0]

    plain = buffer.sample(64)        # no relabelling yet: the rows as stored
    for obs_row, cost_row in zip(plain.observations.numpy(), plain.costs.numpy()):
        i = stored_row(obs_row)
        assert np.array_equal(obs_row, buffer.observations[i, 0]) and np.array_equal(cost_row, buffer.costs[i, 0])
    buffer.enable_counterfactual(model, layout, fraction=1.0, seed=1)
    batch = buffer.sample(256)
    obs, next_obs, costs = (x.numpy() for x in (batch.observations, batch.next_observations, batch.costs))
    rows_states = layout.states(obs)
    # every row: its monitor states replaced, its costs and next states those of the monitors
    for i in range(len(obs)):
        stored = stored_row(obs[i])
        expected_costs, expected_next = model.step_from(rows_states[i:i + 1], buffer.letters[stored:stored + 1, 0])
        assert np.allclose(costs[i], expected_costs[0])
        assert np.array_equal(layout.states(next_obs[i:i + 1])[0], expected_next[0])
    assert len({tuple(s) for s in rows_states}) == sizes[0] * sizes[1]       # random states, all of them


def test_sac_refuses_normalised_observations(tmp_path):
    pytest.importorskip("mujoco")
    config = RunConfig(env="zones-memory-10hz", method="sac-ltl", spec="specs/zones-safety.toml", steps=64,
                       normalize={"observations": True}, algo=SAC_FAST)
    with pytest.raises(ValueError, match="no VecNormalize"):
        train(config, tmp_path, quiet=True)


def test_step_from_checks_its_states():
    model = VectorCostModel(RULES, 1)
    with pytest.raises(ValueError, match="out of range"):
        model.step_from(np.asarray([[0, 5]]), np.asarray([0]))
    with pytest.raises(ValueError, match="shape"):
        model.step_from(np.asarray([0, 0]), np.asarray([0]))


def test_sac_needs_a_continuous_env_preset(tmp_path):
    config = RunConfig(env="gridworld", method="sac-ltl", spec="specs/gridworld.toml", steps=64)
    with pytest.raises(ValueError, match="SAC needs continuous actions"):
        train(config, tmp_path, quiet=True)


def test_sac_lagrangian_takes_no_dual_step_on_the_random_warm_up(tmp_path):
    """Until learning_starts SB3 acts at random: the episodes that end then are no evidence
    about the policy, so the multipliers do not step on them; after it they do."""
    pytest.importorskip("mujoco")
    # 4 envs (the zones-sac preset) of 200-step episodes: the first 4 end at step 800, in the warm-up
    config = RunConfig(env="zones-memory-10hz", method="sac-lag", spec="specs/zones-safety.toml", steps=1000,
                       algo={**SAC_FAST, "learning_starts": 900, "dual_every": 8, "lambda_init": 1.0})
    model = train(config, tmp_path, quiet=True)
    assert model.n_envs == 4 and model.num_timesteps >= 1000
    assert np.all(model.lagrange.values == 1.0) and model._episodes == []
    model.learn(800, reset_num_timesteps=False)          # the next 4 episodes end at step 1600
    assert np.all(model.lagrange.values != 1.0)
