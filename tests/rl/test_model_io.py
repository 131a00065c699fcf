"""Loading models without unpickling: weights as tensors, the rest from JSON."""

import base64
import json
import pickle
import zipfile

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from ltlmon_rl.cli import main as rl_main  # noqa: E402
from ltlmon_rl.runs.evaluation import evaluate  # noqa: E402
from ltlmon_rl.runs.model_io import STATE_MEMBER, UnsafeModelError, load_model  # noqa: E402
from ltlmon_rl.runs.config import RunConfig  # noqa: E402
from ltlmon_rl.runs.build import make_vec_env  # noqa: E402
from ltlmon_rl.runs.training import train  # noqa: E402

FAST = {"n_steps": 64, "batch_size": 64, "n_epochs": 2}


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    config = RunConfig(env="gridworld", method="ppo-ltl", spec="specs/gridworld.toml", steps=512,
                       algo={**FAST, "lambda_lr": 0.5}, n_envs=2)
    model = train(config, out, quiet=True)
    return config, out, model


@pytest.mark.parametrize("cost_critic", ["shared", "separate"])
def test_safe_load_restores_weights_step_count_and_multipliers(tmp_path, cost_critic):
    config = RunConfig(env="gridworld", method="ppo-ltl", spec="specs/gridworld.toml", steps=256,
                       algo={**FAST, "lambda_lr": 0.5, "cost_critic": cost_critic}, n_envs=2)
    model = train(config, tmp_path, quiet=True)
    with zipfile.ZipFile(tmp_path / "model.zip") as archive:
        state = json.loads(archive.read(STATE_MEMBER))
    assert state["num_timesteps"] == model.num_timesteps and state["rules"] == list(model.rule_names)
    env = make_vec_env(config)
    loaded = load_model(tmp_path / "model.zip", env, config)
    assert loaded.num_timesteps == model.num_timesteps
    assert loaded.multipliers.tolist() == model.multipliers.tolist() and loaded.multipliers[0] > 0
    obs = env.reset()
    assert np.array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    assert np.allclose(loaded._cost_values(obs), model._cost_values(obs))
    for a, b in zip(loaded.policy.optimizer.state_dict()["state"].values(),
                    model.policy.optimizer.state_dict()["state"].values()):
        assert np.allclose(a["exp_avg"].numpy(), b["exp_avg"].numpy())   # Adam's moments: resume continues


def test_eval_of_a_crafted_model_zip_runs_nothing_from_it(trained, tmp_path):
    config, out, _ = trained
    crafted = tmp_path / "run"
    crafted.mkdir()
    for name in ("config.json", "settings.json"):
        (crafted / name).write_text((out / name).read_text())
    marker = tmp_path / "pwned"

    class Payload:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    with zipfile.ZipFile(out / "model.zip") as source, zipfile.ZipFile(crafted / "model.zip", "w") as target:
        for item in source.namelist():
            content = source.read(item)
            if item == "data":
                data = json.loads(content)
                data["policy_class"] = {":serialized:": base64.b64encode(pickle.dumps(Payload())).decode()}
                content = json.dumps(data).encode()
            target.writestr(item, content)
    result = evaluate(crafted, episodes=1)
    assert result["episodes"] == 1 and not marker.exists()


def test_a_model_zip_without_the_json_state_needs_the_unsafe_flag(trained, tmp_path, capsys):
    _, out, _ = trained
    old = tmp_path / "old"
    old.mkdir()
    for name in ("config.json", "settings.json"):
        (old / name).write_text((out / name).read_text())
    with zipfile.ZipFile(out / "model.zip") as source, zipfile.ZipFile(old / "model.zip", "w") as target:
        for item in source.namelist():
            if item != STATE_MEMBER:
                target.writestr(item, source.read(item))
    with pytest.raises(UnsafeModelError, match="--unsafe-load"):
        evaluate(old, episodes=1)
    assert rl_main(["eval", str(old), "--episodes", "1"]) == 2
    assert "can only be loaded by unpickling" in capsys.readouterr().err
    with pytest.warns(UserWarning, match="unpickles"):
        assert evaluate(old, episodes=1, unsafe_load=True)["episodes"] == 1


def test_a_model_pickled_under_the_former_module_names_is_refused_even_unsafe(tmp_path, monkeypatch, capsys):
    import sys

    import ltlmon.runtime.costs as costs

    # a model saved before safe loading and before ltlmon's layers: its rules pickled as ltlmon.costs.Rule
    monkeypatch.setitem(sys.modules, "ltlmon.costs", costs)
    monkeypatch.setattr(costs.Rule, "__module__", "ltlmon.costs")
    config = RunConfig(env="gridworld", method="ppo-ltl", spec="specs/gridworld.toml", steps=64, algo=FAST)
    train(config, tmp_path / "run", quiet=True)
    monkeypatch.undo()
    old = tmp_path / "old"
    old.mkdir()
    for name in ("config.json", "settings.json"):
        (old / name).write_text((tmp_path / "run" / name).read_text())
    with zipfile.ZipFile(tmp_path / "run" / "model.zip") as source, zipfile.ZipFile(old / "model.zip", "w") as target:
        for item in source.namelist():
            if item != STATE_MEMBER:
                target.writestr(item, source.read(item))
    with pytest.raises(UnsafeModelError, match="can only be loaded by unpickling"):
        evaluate(old, episodes=1)
    with pytest.warns(UserWarning, match="unpickles"), pytest.raises(UnsafeModelError, match="ltlmon.costs"):
        evaluate(old, episodes=1, unsafe_load=True)
    assert rl_main(["eval", str(old), "--episodes", "1", "--unsafe-load"]) == 2
    assert "ltlmon.costs, a module name of an older ltlmon-rl" in capsys.readouterr().err
