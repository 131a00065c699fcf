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
    assert all(not r["violated"]["blue-until-green"] for r in result["memoryless"])


def _probe_module():
    spec = importlib.util.spec_from_file_location("shield_probe", ROOT / "experiments" / "shield_probe.py")
    probe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(probe)
    return probe


@pytest.mark.parametrize("make", ["shield", "mask"])
def test_a_memoryless_shield_vetoes_blue_after_green_and_leaves_the_real_monitors_alone(make):
    """On the MEMORY grid (S . g . b . G) the shield lets the agent into blue once green is
    visited; after forget_memory it judges the step by its labels alone and vetoes it, while
    the real monitor still says that green was visited."""
    from ltlmon_rl import LTLCostWrapper
    from ltlmon_rl.envs.gridworld import MEMORY, GridWorldEnv
    from ltlmon_rl.wrappers.shield import MaskWrapper, ShieldWrapper

    probe = _probe_module()
    spec = ROOT / "specs" / "gridworld.toml"
    for memoryless in (False, True):
        env = LTLCostWrapper(GridWorldEnv(MEMORY), spec)
        shield = ShieldWrapper(env, seed=0) if make == "shield" else MaskWrapper(env)
        shield.reset(seed=0)
        if memoryless:
            probe.forget_memory(shield)
        for _ in range(3):                       # S -> . -> g -> .
            _, _, _, _, info = shield.step(RIGHT)
            assert not info["shield_intervened"]
        _, _, _, _, info = shield.step(RIGHT)    # into blue, green visited
        assert info["shield_intervened"] == memoryless
        assert info["cost"] == 0.0 and not env.memoryless
        if memoryless:       # the real monitor still knows that green was visited: blue is free
            _, _, _, _, info = env.step(RIGHT)
            assert info["labels"]["blue"] and info["cost"] == 0.0
