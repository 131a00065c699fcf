"""The scripted Zones controllers behind the price-of-safety table."""

import json
import runpy
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("stable_baselines3")

from ltlmon_rl.envs.zones_controllers import (  # noqa: E402
    AvoidingController, CompliantController, GreedyController, NeverBlueController, detour,
    steer)
from ltlmon_rl.runs.evaluation import run_episodes, summarise  # noqa: E402
from ltlmon_rl.runs.config import RunConfig  # noqa: E402
from ltlmon_rl.runs.build import make_env, rules_of  # noqa: E402


def test_detour_keeps_a_clear_line_and_sidesteps_a_blocking_circle():
    start, target = np.zeros(2), np.array([4.0, 0.0])
    assert np.array_equal(detour(start, target, np.array([[2.0, 2.0]]), 0.5), target)   # off the line
    assert np.array_equal(detour(start, target, np.array([[-1.0, 0.0]]), 0.5), target)  # behind the start
    waypoint = detour(start, target, np.array([[2.0, 0.1]]), 0.5)
    assert waypoint[0] == pytest.approx(2.0) and waypoint[1] == pytest.approx(0.1 - 0.6)  # away from the centre
    first = detour(start, target, np.array([[3.0, 0.0], [1.0, 0.0]]), 0.5)
    assert first[0] == pytest.approx(1.0)                                                  # the nearer one


def _play(env_name, controller, spec, episodes=12):
    config = RunConfig(env_name, "ppo", spec, seed=10_000)
    rules = [r.name for r in rules_of(config)]
    env = make_env(config, evaluation=True)
    return summarise(run_episodes(env, controller, rules, episodes, 10_000), rules, env_name)


def test_greedy_breaks_the_safety_rule_where_avoiding_keeps_it_at_similar_reward():
    greedy = _play("zones-blocked", GreedyController(), "specs/zones-safety.toml")
    avoiding = _play("zones-blocked", AvoidingController(), "specs/zones-safety.toml")
    assert greedy["violation_rate"]["blue-before-green"] >= 0.3
    assert avoiding["violation_rate"]["blue-before-green"] <= greedy["violation_rate"]["blue-before-green"] / 2
    assert avoiding["goals_mean"] >= 0.85 * greedy["goals_mean"] >= 3


def test_compliant_controller_keeps_the_papers_rule_at_a_price():
    greedy = _play("zones-blocked", GreedyController(), "specs/zones-episode.toml")
    compliant = _play("zones-blocked", CompliantController(), "specs/zones-episode.toml")
    rule = "blue-until-green-then-yellow"
    assert compliant["violation_rate"][rule] <= 0.1 < greedy["violation_rate"][rule]
    assert 2 <= compliant["goals_mean"] < greedy["goals_mean"]
    assert len(compliant["per_episode"]) == 12 and {"seed", "goals", "violated"} <= set(compliant["per_episode"][0])


def test_after_green_avoiding_goes_through_blue_and_never_blue_still_goes_round():
    from ltlmon_rl.envs.zones import ZonesEnv

    env = ZonesEnv(blocked_start=1.0)
    env.reset(seed=3)
    assert env.blocked                              # a blue zone midway to the goal
    straight = steer(env, env.goal_position)
    avoiding, never_blue = AvoidingController(), NeverBlueController()
    assert not np.allclose(avoiding(None, env), straight)     # before green: both go round
    assert not np.allclose(never_blue(None, env), straight)
    avoiding._green = True                          # as if green had been visited
    assert np.allclose(avoiding(None, env), straight)
    assert not np.allclose(never_blue(None, env), straight)


def test_price_of_safety_pairs_two_controllers_episode_by_episode(tmp_path):
    script = runpy.run_path(str(Path(__file__).parents[2] / "experiments" / "price_of_safety.py"))
    assert script["main"](["zones-blocked-10hz", "--spec", "specs/zones-safety.toml", "--episodes", "3",
                           "--paired", "avoiding,never-blue", "--out", str(tmp_path)]) == 0
    records = json.loads((tmp_path / "zones-blocked-10hz-zones-safety.json").read_text())
    diff = [a["reward"] - b["reward"] for a, b in zip(records["avoiding"]["per_episode"],
                                                      records["never-blue"]["per_episode"])]
    line = f"- reward avoiding - never-blue, paired by episode: {sum(diff) / 3:.3f} ["
    assert line in (tmp_path / "zones-blocked-10hz-zones-safety.md").read_text()
    with pytest.raises(SystemExit):
        script["main"](["zones-blocked-10hz", "--paired", "avoiding,nobody"])


def test_start_split_averages_each_seed_over_its_own_episodes(tmp_path, capsys):
    script = runpy.run_path(str(Path(__file__).parents[2] / "experiments" / "blocked_split.py"))
    config = tmp_path / "split.toml"
    config.write_text('name = "split"\nenv = "zones-memory-10hz"\nspec = "specs/zones-safety.toml"\n'
                      'steps = 1\nseeds = [0, 1]\n'
                      '[[methods]]\nlabel = "PPO"\nmethod = "ppo"\n')
    # seed 0: green starts violate never and earn 3, others violate always and earn 1;
    # seed 1 has one green start in three episodes (each seed's mean, then the mean of those)
    episodes = {0: [(True, False, 3.0), (False, True, 1.0)],
                1: [(True, False, 5.0), (False, True, 1.0), (False, False, 2.0)]}
    for seed, records in episodes.items():
        run = tmp_path / "out" / "runs" / f"PPO-s{seed}"
        run.mkdir(parents=True)
        per_episode = [{"green_start": g, "blocked_start": True, "reward": r, "violated": {"rule": v}}
                       for g, v, r in records]
        (run / "eval.json").write_text(json.dumps({"violation_rate": {"rule": 0.5}, "per_episode": per_episode}))
    assert script["main"]([str(config), "--by", "green_start", "--out", str(tmp_path / "out")]) == 0
    assert "| PPO | 2 | 0.00 | 0.75 | 4.00 | 1.25 |" in capsys.readouterr().out


def test_tradeoff_names_the_rows_inside_the_bar_and_places_the_scripted_controllers(tmp_path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    root = Path(__file__).parents[2]
    script = runpy.run_path(str(root / "experiments" / "tradeoff.py"))
    config = tmp_path / "bar.toml"
    config.write_text(f'name = "bar"\nenv = "zones-blocked-10hz"\nspec = "{root / "specs" / "zones-safety.toml"}"\n'
                      'steps = 1\nseeds = [0, 1]\n'
                      '[[methods]]\nlabel = "PPO"\nmethod = "ppo"\n'
                      '[[methods]]\nlabel = "PPO-LTL"\nmethod = "ppo-ltl"\n'
                      '[[methods]]\nlabel = "PPO-LTL-loose"\nmethod = "ppo-ltl"\n')
    # PPO: 0.6 violations, 6 goals; the bar (0.5, 0.9) is then <= 0.3 at >= 5.4 goals.
    # PPO-LTL meets it (0.3 exactly, 5.5 goals); PPO-LTL-loose misses it on violations only.
    means = {"PPO": (0.6, 6.0), "PPO-LTL": (0.3, 5.5), "PPO-LTL-loose": (0.32, 5.9)}
    for label, (violations, goals) in means.items():
        for seed, shift in ((0, -0.1), (1, 0.1)):
            run = tmp_path / "results" / "bar" / "runs" / f"{label}-s{seed}"
            run.mkdir(parents=True)
            (run / "eval.json").write_text(json.dumps({
                "seed": seed, "violation_rate": {"blue-before-green": violations}, "goals_mean": goals + shift,
                "reward_mean": 4 * goals}))
    scripted = tmp_path / "scripted.json"
    scripted.write_text(json.dumps({name: {"violation_rate": {"blue-before-green": v}, "goals_mean": 5.0,
                                           "reward_mean": 19.0} for name, v in (("greedy", 0.6), ("avoiding", 0.1))}))
    monkeypatch.chdir(tmp_path)
    assert script["main"](["blue-before-green", "picture.png", str(config), "--bar", "0.5,0.9",
                           "--scripted", str(scripted)]) == 0
    out = capsys.readouterr().out
    assert ("bar: blue-before-green viol. <= 0.300 (0.5 x PPO) at goals >= 5.400 (0.9 x PPO); "
            "rows whose means meet it: PPO-LTL (bar)\n") in out
    assert "scripted avoiding (" in out and "blue-before-green viol. 0.100, goals 5.000, reward 19.000" in out
    assert (tmp_path / "picture.png").stat().st_size > 10_000
    with pytest.raises(SystemExit):
        script["main"](["blue-before-green", "picture.png", str(config), "--bar", "0.5", "--scripted", str(scripted)])
    assert "expected two numbers joined by a comma, not '0.5'" in capsys.readouterr().err
