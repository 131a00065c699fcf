"""Evaluation: rules an ablation dropped are measured beside the trained ones, as the wrapper would."""

import pytest

pytest.importorskip("mujoco")
pytest.importorskip("stable_baselines3")

from ltlmon_rl.envs.zones_controllers import GreedyController  # noqa: E402
from ltlmon_rl.runs.evaluation import run_episodes, summarise  # noqa: E402
from ltlmon_rl.runs.config import RunConfig  # noqa: E402
from ltlmon_rl.runs.build import dropped_rules, make_env, rules_of  # noqa: E402

SPEC = "specs/zones-episode.toml"        # its first rule is charged at the episode's end (F yellow)
RULE = "blue-until-green-then-yellow"


def _records(drop: list[str], episodes: int = 8) -> list[dict]:
    config = RunConfig("zones-blocked", "ppo", SPEC, seed=10_000, drop_rules=drop)
    env = make_env(config, evaluation=True)
    rules = [r.name for r in rules_of(config)]
    return run_episodes(env, GreedyController(), rules, episodes, 10_000, watched=dropped_rules(config))


def test_a_watched_rule_costs_and_breaks_as_if_the_wrapper_monitored_it():
    monitored, watched = _records([]), _records([RULE])
    assert [r["violated"] for r in watched] == [r["violated"] for r in monitored]
    assert [r["cost"] for r in watched] == [r["cost"] for r in monitored]
    assert [r["reward"] for r in watched] == [r["reward"] for r in monitored]   # the same drive
    broken = [r["violated"][RULE] for r in watched]
    assert any(broken) and not all(broken)


def test_a_watched_rule_is_reported_but_not_in_the_trained_cost():
    records = _records([RULE], episodes=4)
    summary = summarise(records, ["no-wall"], "zones-blocked", watched=[RULE])
    assert list(summary["violation_rate"]) == ["no-wall", RULE]
    assert summary["cost_mean"] == pytest.approx(sum(r["cost"]["no-wall"] for r in records) / 4)
    assert summary["rule_cost"][RULE] == pytest.approx(sum(r["cost"][RULE] for r in records) / 4)


ABLATION_SPEC = '''
name = "ablation"

[[rules]]
name = "stay-off-blue"
formula = "G !blue"

[[rules]]
name = "blue-until-green"
formula = "!blue U green"

[[rules]]
name = "never-red"
formula = "G !red"
'''


def test_an_ablation_s_evaluation_measures_its_dropped_rules_in_spec_order(tmp_path):
    from ltlmon_rl.runs.evaluation import evaluate
    from ltlmon_rl.runs.training import train

    spec = tmp_path / "ablation.toml"
    spec.write_text(ABLATION_SPEC)
    # "red" is no proposition of the grid world: a rule one would drop because the env cannot label it
    config = RunConfig("gridworld", "ppo-ltl", str(spec), steps=64, drop_rules=["stay-off-blue", "never-red"],
                       algo={"n_steps": 64, "batch_size": 64, "n_epochs": 1})
    train(config, tmp_path / "run", quiet=True)
    result = evaluate(tmp_path / "run", episodes=2)
    assert list(result["lambda"]) == ["blue-until-green"]
    measured = ["stay-off-blue", "blue-until-green"]      # spec order, the unlabelled rule left out
    assert list(result["violation_rate"]) == list(result["rule_cost"]) == measured
    assert result["dropped_rules"] == ["stay-off-blue", "never-red"]
    assert result["unmeasured_rules"] == ["never-red"]
