"""experiments/shield_probe.py: a shielded policy evaluated behind its shield and without it."""

import importlib.util
import json
from dataclasses import asdict
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from ltlmon_rl.runs.config import RunConfig  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
RIGHT = 1


class AlwaysRight:
    """A policy that heads for blue on the grid world's short route, whatever it sees."""

    rule_names = ("blue-until-green",)

    def predict(self, obs, deterministic=True):
        return RIGHT, None


@pytest.mark.parametrize("method", ["ppo-ltl-shield", "ppo-shield"])
def test_without_the_shield_the_policys_own_actions_are_executed(tmp_path, monkeypatch, method):
    spec = importlib.util.spec_from_file_location("shield_probe", ROOT / "experiments" / "shield_probe.py")
    probe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(probe)
    monkeypatch.setattr("ltlmon_rl.runs.evaluation.load_model", lambda *args, **kwargs: AlwaysRight())
    run = tmp_path / "run"
    run.mkdir()
    config = RunConfig("gridworld", method, str(ROOT / "specs" / "gridworld.toml"), steps=64)
    (run / "config.json").write_text(json.dumps(asdict(config)))
    result = probe.probe_run(run, episodes=3)
    shielded, unshielded = result["shielded"], result["unshielded"]
    assert all(not r["violated"]["blue-until-green"] and r["shield_interventions"] > 0 for r in shielded)
    assert all(r["violated"]["blue-until-green"] and r["shield_interventions"] == 0 for r in unshielded)
