"""experiments/memory_probe.py: a policy evaluated as trained and with one rule's monitor state hidden."""

import importlib.util
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from ltlmon_rl.runs.config import RunConfig  # noqa: E402
from ltlmon_rl.runs.build import make_env  # noqa: E402
from ltlmon_rl.wrappers.wrapper import LTLCostWrapper, layers  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def _probe_module():
    spec = importlib.util.spec_from_file_location("memory_probe", ROOT / "experiments" / "memory_probe.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class RandomModel:
    """Seeded random actions, whatever it is shown; keeps every observation."""

    def __init__(self):
        self.rng, self.seen = np.random.default_rng(0), []

    def predict(self, obs, deterministic=True):
        self.seen.append(np.array(obs))
        return int(self.rng.integers(4)), None


def test_the_hidden_run_shows_the_initial_state_and_changes_nothing_else(tmp_path, monkeypatch):
    probe = _probe_module()
    models = []

    def load(path, env, config, settings=None, unsafe=False):
        models.append(RandomModel())
        return models[-1]

    monkeypatch.setattr("ltlmon_rl.runs.evaluation.load_model", load)      # as load_trained calls it
    run = tmp_path / "run"
    run.mkdir()
    config = RunConfig("gridworld", "ppo-ltl", str(ROOT / "specs" / "gridworld.toml"), steps=64)
    assert config.observes_automaton()
    (run / "config.json").write_text(json.dumps(asdict(config)))
    result = probe.probe_run(run, ["blue-until-green"], "blue", episodes=6)
    trained, hidden = models
    # the same seeded actions on the same episodes: the same trajectories, costs and counts
    assert [r["reward"] for r in result["trained"]] == [r["reward"] for r in result["hidden"]]
    assert [r["count_steps"] for r in result["trained"]] == [r["count_steps"] for r in result["hidden"]]
    assert [r["violated"] for r in result["trained"]] == [r["violated"] for r in result["hidden"]]
    assert sum(r["count_steps"] for r in result["trained"]) > 0        # blue was stepped on
    # the grid world's one rule owns the whole one-hot, appended last
    env = make_env(config, evaluation=True)
    wrapper = next(layer for layer in layers(env) if isinstance(layer, LTLCostWrapper))
    size = wrapper.monitor_sizes[0]
    assert size >= 2 and wrapper.rule_names == ("blue-until-green",)
    initial = np.eye(size, dtype=np.float32)[0]
    assert all(np.array_equal(obs[-size:], initial) for obs in hidden.seen)
    assert any(not np.array_equal(obs[-size:], initial) for obs in trained.seen)   # the real state moved
    assert all(np.array_equal(a[:-size], b[:-size]) for a, b in zip(trained.seen, hidden.seen))


def test_an_unknown_rule_is_named(tmp_path, monkeypatch):
    probe = _probe_module()
    monkeypatch.setattr("ltlmon_rl.runs.evaluation.load_model", lambda *args, **kwargs: RandomModel())
    run = tmp_path / "run"
    run.mkdir()
    config = RunConfig("gridworld", "ppo-ltl", str(ROOT / "specs" / "gridworld.toml"), steps=64)
    (run / "config.json").write_text(json.dumps(asdict(config)))
    with pytest.raises(SystemExit, match="has no rule 'no-such-rule'; its rules: \\['blue-until-green'"):
        probe.probe_run(run, ["blue-until-green", "no-such-rule"], "blue", episodes=1)
