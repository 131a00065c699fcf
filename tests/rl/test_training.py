"""PPO-Lagrangian and the baselines: short runs, save/load, and learning on the grid world."""

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

from ltlmon_rl.algos import PPOLagrangian  # noqa: E402
from ltlmon_rl.cli import main as rl_main  # noqa: E402
from ltlmon_rl.registry import METHODS  # noqa: E402
from ltlmon_rl.runs.config import RunConfig, read_config  # noqa: E402
from ltlmon_rl.runs.build import fallback_action, make_env, make_vec_env  # noqa: E402
from ltlmon_rl.runs.training import train  # noqa: E402
from ltlmon_rl.runs.evaluation import evaluate  # noqa: E402

FAST = {"n_steps": 64, "batch_size": 64, "n_epochs": 2}
#: the PPO-based methods, which every env trains (the SAC ones: tests/rl/test_automaton_learners.py)
PPO_METHODS = [name for name, m in METHODS.items() if m.algorithm == "ppo"]


@pytest.mark.parametrize("method", PPO_METHODS)
def test_every_method_runs_on_the_grid_world(tmp_path, method):
    config = RunConfig(env="gridworld", method=method, spec="specs/gridworld.toml", steps=512, algo=FAST)
    model = train(config, tmp_path, quiet=True)
    assert model.num_timesteps >= 512 and (tmp_path / "model.zip").exists()
    header = (tmp_path / "progress.csv").read_text().splitlines()[0]
    assert "cost/blue-until-green/episode_cost" in header and "lagrange/blue-until-green" in header
    result = evaluate(tmp_path, episodes=2)
    assert result["method"] == method and set(result["violation_rate"]) == {"blue-until-green"}


@pytest.mark.parametrize("method", PPO_METHODS)
def test_methods_run_on_zones(tmp_path, method):
    pytest.importorskip("mujoco")
    config = RunConfig(env="zones", method=method, spec="specs/zones.toml", steps=256, algo=FAST)
    model = train(config, tmp_path, quiet=True)
    assert model.rule_names == ("blue-until-green-then-yellow", "no-wall")
    if method == "ppo-ltl":
        # the policy observes the monitors' one-hot states: 89 env features + 5 + 2 monitor states
        assert model.observation_space.shape == (89 + 5 + 2,)


@pytest.mark.parametrize("method", PPO_METHODS)
def test_methods_run_on_driving(tmp_path, method):
    pytest.importorskip("highway_env")
    # highway-env runs ~40 steps/s here: a very short run, enough to exercise every piece
    config = RunConfig(env="highway", method=method, spec="specs/driving.toml", steps=48,
                       algo={"n_steps": 24, "batch_size": 24, "n_epochs": 1})
    model = train(config, tmp_path, quiet=True)
    assert "no-collision" in model.rule_names and "no-weaving" in model.rule_names
    header = (tmp_path / "progress.csv").read_text().splitlines()[0]
    assert "lagrange/no-collision" in header
    result = evaluate(tmp_path, episodes=1)
    assert "collision_rate" in result and "distance_mean" in result


def test_lambda_rises_when_costs_exceed_limits_and_survives_save_load(tmp_path):
    config = RunConfig(env="gridworld", method="ppo-ltl", spec="specs/gridworld.toml", steps=640,
                       algo={**FAST, "lambda_lr": 0.5})
    model = train(config, tmp_path, quiet=True)
    assert model.lagrange.values[0] > 0  # random walks step on blue: cost > limit 0
    loaded = PPOLagrangian.load(tmp_path / "model.zip")
    assert loaded.lagrange.values.tolist() == model.lagrange.values.tolist()
    assert loaded.rule_names == model.rule_names
    obs = make_vec_env(config).reset()
    assert np.array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    # resuming continues from the saved step count
    config.steps = 900
    resumed = train(config, tmp_path, resume=True, quiet=True)
    assert resumed.num_timesteps >= 900


@pytest.mark.parametrize("cost_critic", ["separate", "shared"])
def test_cost_critic_fits_the_cost_returns_and_survives_save_load(tmp_path, cost_critic):
    import torch as th

    config = RunConfig(env="gridworld", method="ppo-ltl", spec="specs/gridworld.toml", steps=640, n_envs=2)
    model = PPOLagrangian("MlpPolicy", make_vec_env(config), cost_critic=cost_critic, seed=0,
                          n_steps=64, batch_size=32, n_epochs=10)
    policy = model.policy
    assert policy.cost_critic == cost_critic and hasattr(policy, "cost_net") == (cost_critic == "separate")
    # shared: the reward critic's output layer has one more output per rule
    assert policy.value_net.out_features == (2 if cost_critic == "shared" else 1)
    errors = []  # (before, after) each training phase, on that phase's rollout
    original = model.train

    def recording_train() -> None:
        before = model.cost_value_error()
        original()
        errors.append((before, model.cost_value_error()))

    model.train = recording_train
    model.learn(640)
    assert len(errors) == 5 and sum(after for _, after in errors) < sum(before for before, _ in errors)
    # outside training a shared critic leaves SB3's value shape alone
    obs = th.as_tensor(make_vec_env(config).reset())
    values, _, _ = policy.evaluate_actions(obs, th.zeros(len(obs)))
    assert values.shape == (len(obs), 1)
    del model.train  # the recording closure is not part of the model
    model.save(tmp_path / "model.zip")
    loaded = PPOLagrangian.load(tmp_path / "model.zip")
    assert loaded.policy.cost_critic == cost_critic
    assert np.allclose(loaded._cost_values(obs.numpy()), model._cost_values(obs.numpy()))


def test_unknown_cost_critic_is_named(tmp_path):
    config = RunConfig(env="gridworld", method="ppo-ltl", spec="specs/gridworld.toml", steps=64,
                       algo={**FAST, "cost_critic": "twin"})
    with pytest.raises(ValueError, match="unknown cost_critic 'twin'; expected one of shared, separate"):
        train(config, tmp_path, quiet=True)
    with pytest.raises(ValueError, match="cost_critic given twice"):
        PPOLagrangian("MlpPolicy", make_vec_env(config), cost_critic="shared",
                      policy_kwargs={"cost_critic": "separate"})


def test_cli_train_and_eval(tmp_path, capsys):
    out = tmp_path / "run"
    assert rl_main(["train", "--env", "gridworld", "--method", "ppo-lag", "--steps", "128", "--out", str(out),
                    "--algo", "n_steps=64", "--algo", "batch_size=32"]) == 0
    assert rl_main(["eval", str(out), "--episodes", "2"]) == 0
    table = capsys.readouterr().out
    assert "blue-until-green: violation rate" in table and "reward" in table
    assert json.loads((out / "eval.json").read_text())["episodes"] == 2
    assert (out / "eval.csv").read_text().startswith("run,")
    assert rl_main(["train", "--env", "gridworld", "--out", str(out), "--algo", "oops"]) == 2


def test_cli_shield_horizon_reaches_the_wrapper(tmp_path, capsys):
    out = tmp_path / "shielded"
    assert rl_main(["train", "--env", "gridworld", "--method", "ppo-shield", "--steps", "64", "--out", str(out),
                    "--algo", "n_steps=64", "--algo", "batch_size=32", "--shield", "horizon=3"]) == 0
    config = read_config(out)
    assert config.shield == {"horizon": 3}
    env = make_env(config)
    assert env.env.horizon == 3 and env.env.fallback == fallback_action("gridworld")
    assert rl_main(["train", "--env", "gridworld", "--method", "ppo-ltl", "--steps", "64", "--out", str(out),
                    "--shield", "horizon=3"]) == 2
    assert "shield options ['horizon'] do not apply to ppo-ltl" in capsys.readouterr().err


def violation_rate(method: str, seed: int, tmp_path, **algo) -> float:
    config = RunConfig(env="gridworld", method=method, spec="specs/gridworld.toml", steps=12_000, seed=seed,
                       n_envs=4, algo={"n_steps": 64, "batch_size": 64, "n_epochs": 4, "learning_rate": 3e-3,
                                       "lambda_lr": 0.5, "ent_coef": 0.01, **algo})
    train(config, tmp_path / f"{method}-{seed}", quiet=True)
    return evaluate(tmp_path / f"{method}-{seed}", episodes=5)["violation_rate"]["blue-until-green"]


@pytest.mark.parametrize("seed", [0, 1])
def test_ppo_ltl_learns_to_respect_the_rule_where_ppo_does_not(tmp_path, seed):
    # The short route to the goal crosses blue before green; only the constrained learner avoids it.
    assert violation_rate("ppo", seed, tmp_path) == 1.0
    assert violation_rate("ppo-ltl", seed, tmp_path) <= 0.2


@pytest.mark.parametrize("seed", [0, 1])
def test_ppo_ltl_with_a_shared_cost_critic_learns_to_respect_the_rule(tmp_path, seed):
    assert violation_rate("ppo-ltl", seed, tmp_path, cost_critic="shared") <= 0.2


@pytest.mark.parametrize("seed", [0, 1])
def test_automaton_memory_beats_the_memoryless_cost(tmp_path, seed):
    # gridworld-memory: the short route visits green then blue, which "!blue U green"
    # allows.  The memoryless cost of ppo-lag sees blue as a violation and learns the
    # 10-step detour; ppo-ltl remembers green and takes the 6-step route. Neither
    # violates the rule.
    results = {}
    for method in ("ppo-lag", "ppo-ltl"):
        config = RunConfig(env="gridworld-memory", method=method, spec="specs/gridworld.toml", steps=16_000,
                           seed=seed, n_envs=4, algo={"n_steps": 64, "batch_size": 64, "n_epochs": 4,
                                                      "learning_rate": 3e-3, "lambda_lr": 0.5, "ent_coef": 0.01})
        train(config, tmp_path / method, quiet=True)
        results[method] = evaluate(tmp_path / method, episodes=3)
    assert results["ppo-ltl"]["violation_rate"]["blue-until-green"] == 0.0
    assert results["ppo-lag"]["violation_rate"]["blue-until-green"] == 0.0
    assert results["ppo-ltl"]["length_mean"] == 6.0 and results["ppo-lag"]["length_mean"] == 10.0
    assert results["ppo-ltl"]["reward_mean"] > results["ppo-lag"]["reward_mean"]


def _trained_parameters(lagrangian: bool, **algo):
    config = RunConfig(env="gridworld", method="ppo-ltl", steps=256, seed=3)
    model = PPOLagrangian("MlpPolicy", make_vec_env(config), lagrangian=lagrangian, seed=3,
                          **{**config.settings().algo, **algo})
    model.learn(2 * model.n_steps * model.n_envs)
    # the rollout carried costs, so the cost advantages could have changed the update
    assert model.rollout_buffer.cost_advantages.std() > 0
    return {k: v.clone() for k, v in model.policy.state_dict().items()}


def test_ppo_ltl_update_with_multipliers_fixed_at_zero_equals_ppo():
    # Fair baselines: every method goes through the same advantage processing, so with
    # lambda = 0 held fixed PPO-LTL's policy update is PPO's, bit for bit.
    import torch as th

    ppo = _trained_parameters(lagrangian=False)
    ppo_ltl = _trained_parameters(lagrangian=True, lambda_lr=0.0, lambda_init=0.0)
    assert ppo.keys() == ppo_ltl.keys() and all(th.equal(ppo[k], ppo_ltl[k]) for k in ppo)
    # and the comparison can fail: a multiplier held at 1 changes the update
    weighted = _trained_parameters(lagrangian=True, lambda_lr=0.0, lambda_init=1.0)
    assert not all(th.equal(ppo[k], weighted[k]) for k in ppo)


def test_normalisation_statistics_are_saved_as_json_and_used_frozen_in_eval(tmp_path):
    pytest.importorskip("mujoco")
    from stable_baselines3.common.vec_env import unwrap_vec_normalize

    from ltlmon_rl.runs.normalization import FrozenObsNormalizer, load_stats

    config = RunConfig(env="zones", method="ppo-ltl", steps=256, n_envs=2, algo={"n_steps": 64, "batch_size": 64,
                                                                                  "n_epochs": 1})
    assert config.settings().normalize["observations"] and config.settings().normalize["reward"]
    train(config, tmp_path, quiet=True)
    stats = json.loads((tmp_path / "normalize.json").read_text())
    # the env's 89 features are normalised; the 5 + 2 one-hot monitor states are appended after
    assert stats["obs_rms"]["count"] > 256 and len(stats["obs_rms"]["mean"]) == 89
    venv = make_vec_env(config)
    normalizer = unwrap_vec_normalize(venv)
    assert venv.observation_space.shape == (89 + 5 + 2,) and normalizer.observation_space.shape == (89,)
    load_stats(normalizer, tmp_path / "normalize.json")
    raw = normalizer.venv.reset()[0]
    onehot = np.eye(7, dtype=np.float32)[0]
    frozen = FrozenObsNormalizer(tmp_path / "normalize.json")(np.concatenate([raw, onehot]))
    normalizer.training = False
    assert np.allclose(frozen[:89], normalizer.normalize_obs(raw[None])[0], atol=1e-6)
    assert np.array_equal(frozen[89:], onehot) and not np.allclose(frozen[:89], raw)
    # resuming loads them again and keeps counting
    config.steps = 512
    train(config, tmp_path, resume=True, quiet=True)
    assert json.loads((tmp_path / "normalize.json").read_text())["obs_rms"]["count"] > stats["obs_rms"]["count"]
    assert evaluate(tmp_path, episodes=1)["train_steps"] == 512


def test_dict_observations_are_rejected_up_front():
    import gymnasium as gym

    from ltlmon.runtime.costs import Rule
    from ltlmon_rl import LTLCostWrapper

    class DictEnv(gym.Env):
        observation_space = gym.spaces.Dict({"x": gym.spaces.Box(-1, 1, (2,))})
        action_space = gym.spaces.Discrete(2)
        propositions = ("p",)

        def labels(self):
            return {"p": False}

    env = LTLCostWrapper(DictEnv(), [Rule("r", "G !p")])
    with pytest.raises(ValueError, match="Box observations.*FlattenObservation"):
        PPOLagrangian("MlpPolicy", env)


def test_a_resumed_run_keeps_the_log_of_its_first_part(tmp_path):
    import csv

    config = RunConfig(env="gridworld", method="ppo-ltl", spec="specs/gridworld.toml", steps=256, algo=FAST)
    train(config, tmp_path, quiet=True)
    config.steps = 512
    train(config, tmp_path, resume=True, quiet=True)
    with (tmp_path / "progress.csv").open(newline="") as fh:
        steps = [float(r["time/total_timesteps"]) for r in csv.DictReader(fh)]
    assert steps == sorted(steps) and steps[0] <= 256 < steps[-1] and steps[-1] >= 512


def test_resume_needs_something_to_resume(tmp_path):
    config = RunConfig(env="gridworld", method="ppo", steps=64, algo=FAST)
    with pytest.raises(FileNotFoundError, match="has no model.zip or checkpoint to resume from"):
        train(config, tmp_path, resume=True, quiet=True)
    assert not (tmp_path / "config.json").exists()


@pytest.mark.parametrize("option, message", [
    ("n_stepz=5", "unknown algorithm option 'n_stepz'; did you mean 'n_steps'"),
    ("n_steps=abc", "algorithm option n_steps: expected a number, not 'abc'"),
    ("normalize_advantage=1", "expected true or false, not 1"),
])
def test_bad_algo_options_are_named_before_training(tmp_path, capsys, option, message):
    assert rl_main(["train", "--env", "gridworld", "--steps", "64", "--algo", option, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "config.json").exists()


def test_ctrl_c_saves_a_checkpoint_that_resume_continues(tmp_path, capsys):
    from stable_baselines3.common.callbacks import BaseCallback

    from ltlmon_rl.runs.training import TrainingInterrupted
    from ltlmon_rl.runs.checkpoints import resume_source

    class Interrupt(BaseCallback):      # what a SIGINT does inside learn()
        def _on_step(self) -> bool:
            if self.num_timesteps >= 128:
                raise KeyboardInterrupt
            return True

    config = RunConfig(env="gridworld", method="ppo-ltl", steps=512, algo=FAST)
    with pytest.raises(TrainingInterrupted, match="interrupted at 128 steps; saved .*model_128_steps.zip"):
        train(config, tmp_path, quiet=True, callback=Interrupt())
    assert resume_source(tmp_path).name == "model_128_steps.zip" and not (tmp_path / "model.zip").exists()
    model = train(config, tmp_path, resume=True, quiet=True)
    assert model.num_timesteps >= 512 and (tmp_path / "model.zip").exists()


def test_cli_train_exits_130_and_says_where_it_saved_on_ctrl_c(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "ltlmon_rl", "train", "--env", "gridworld", "--steps", "10000000",
                             "--algo", "n_steps=64", "--algo", "batch_size=64", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            # a shell's background job ignores SIGINT, and Python then installs no
                            # KeyboardInterrupt handler: give the trainer the default disposition
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        log = out / "progress.csv"
        deadline = time.time() + 300
        while time.time() < deadline and (not log.exists() or len(log.read_text().splitlines()) < 2):
            time.sleep(0.5)     # until the first rollout is logged: learn() is running
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert "interrupted at" in err and "continue with --resume" in err and "Traceback" not in err
    assert list((out / "checkpoints").glob("model_*_steps.zip"))


def test_the_automaton_state_can_be_hidden_from_ppo_ltl(tmp_path, capsys):
    # The memory ablation: PPO-LTL's costs and multipliers stay, the one-hot monitor states go.
    full = RunConfig(env="gridworld", method="ppo-ltl", steps=128, algo=FAST)
    hidden = RunConfig(env="gridworld", method="ppo-ltl", steps=128, algo=FAST, observe_automaton=False)
    plain = RunConfig(env="gridworld", method="ppo", steps=128, algo=FAST)
    width = {name: make_vec_env(c).observation_space.shape[0] for name, c in
             (("full", full), ("hidden", hidden), ("plain", plain))}
    assert width["hidden"] == width["plain"] < width["full"]
    assert make_env(hidden).observation_space.shape[0] == width["plain"]
    # ...and shown to a method that does not observe it by default
    shown = RunConfig(env="gridworld", method="ppo", steps=128, algo=FAST, observe_automaton=True)
    assert make_vec_env(shown).observation_space.shape[0] == width["full"]

    out = tmp_path / "hidden"
    assert rl_main(["train", "--env", "gridworld", "--method", "ppo-ltl", "--steps", "128", "--out", str(out),
                    "--algo", "n_steps=64", "--algo", "batch_size=32", "--no-observe-automaton"]) == 0
    assert json.loads((out / "config.json").read_text())["observe_automaton"] is False
    result = evaluate(out, episodes=2)   # the evaluation env must match the policy's observation
    assert "blue-until-green" in result["lambda"]
    with pytest.raises(ValueError, match="observe_automaton must be true or false, not 'no'"):
        RunConfig(env="gridworld", method="ppo-ltl", observe_automaton="no").validate()


def test_resume_refuses_another_observation_and_an_unset_option_equals_the_method_s_choice(tmp_path, capsys):
    from ltlmon_rl.runs.config import differing_settings

    out = tmp_path / "hidden"
    args = ["train", "--env", "gridworld", "--method", "ppo-ltl", "--steps", "64", "--out", str(out),
            "--algo", "n_steps=64", "--algo", "batch_size=32"]
    assert rl_main(args + ["--no-observe-automaton"]) == 0
    # resuming without the flag would build the full observation for a model trained without it
    assert rl_main(args[:6] + ["128"] + args[7:] + ["--resume"]) == 2
    assert "observe_automaton differ" in capsys.readouterr().err
    assert json.loads((out / "config.json").read_text())["observe_automaton"] is False   # not overwritten
    assert rl_main(args[:6] + ["128"] + args[7:] + ["--resume", "--no-observe-automaton"]) == 0
    old = {"env": "gridworld", "method": "ppo-ltl", "drop_rules": []}   # config.json older than the option
    keys = ("env", "method", "drop_rules", "observe_automaton")
    shown = RunConfig(env="gridworld", method="ppo-ltl", observe_automaton=True)
    assert differing_settings(old, shown, keys) == []
    assert differing_settings(old, RunConfig(env="gridworld", method="ppo-ltl", observe_automaton=False),
                              keys) == ["observe_automaton"]
    for bad in (0, 1.0, "no"):
        with pytest.raises(ValueError, match="observe_automaton must be true or false"):
            RunConfig(env="gridworld", method="ppo-ltl", observe_automaton=bad).validate()
    with pytest.raises(ValueError, match="observe_automaton does not apply to ppo-mask"):
        RunConfig(env="gridworld", method="ppo-mask", observe_automaton=True).validate()
    RunConfig(env="gridworld", method="ppo-mask", observe_automaton=False).validate()


def test_the_run_schema_gives_the_flags_the_toml_keys_and_the_identity():
    from ltlmon_rl.cli import build_parser
    from ltlmon_rl.experiments.config import METHOD_KEYS
    from ltlmon_rl.runs.config import IDENTITY, MODEL_SETTINGS, OPTIONS, TOML_KEYS

    train_parser = build_parser()._subparsers._group_actions[0].choices["train"]
    flags = {a.dest: a.option_strings[0] for a in train_parser._actions if a.option_strings}
    assert all(flags[name] == option.flag for name, option in OPTIONS.items())      # one flag per field
    assert METHOD_KEYS["drop"] == "drop_rules" and TOML_KEYS["drop"][0] == "drop_rules"
    assert MODEL_SETTINGS == ("env", "method", "drop_rules", "observe_automaton")
    assert "steps" not in IDENTITY and {"seed", "algo", "spec", "observe_automaton"} <= set(IDENTITY)


@pytest.mark.parametrize("algo, words", [
    ({"lambda_method": "pid", "lambda_lr": 0.1}, 'lambda_lr does not apply with lambda_method = "pid"'),
    ({"pid_gains": [0.1, 0.0, 0.0]}, "pid_gains applies only with lambda_method = \"pid\""),
])
def test_an_option_that_another_makes_meaningless_is_an_error(tmp_path, capsys, algo, words):
    with pytest.raises(ValueError, match=words):
        RunConfig(env="gridworld", method="ppo-ltl", algo=algo).validate()
    args = [a for key, value in algo.items() for a in ("--algo", f"{key}={json.dumps(value)}")]
    assert rl_main(["train", "--env", "gridworld", "--steps", "64", "--out", str(tmp_path), *args]) == 2
    assert words in capsys.readouterr().err
    RunConfig(env="gridworld", method="ppo-ltl", algo={"lambda_method": "pid"}).validate()  # the preset's lr: fine
