"""``ltlmon-rl compare``: Welch tests between rows of different result folders."""

import json

import pytest

from ltlmon_rl.cli import main
from ltlmon_rl.experiments.compare import compare_rows, load_row


def _store_row(folder, label, rewards, violations, env="highway-speed", first_episode=10_000, episodes=3):
    """A finished row: one eval.json per seed, as ``evaluate`` writes them (the fields compare reads)."""
    for seed, (reward, violation) in enumerate(zip(rewards, violations)):
        run = folder / "runs" / f"{label}-s{seed}"
        run.mkdir(parents=True)
        per_episode = [{"seed": first_episode + i} for i in range(episodes)]
        (run / "eval.json").write_text(json.dumps({
            "env": env, "method": "ppo", "seed": seed, "train_steps": 100, "episodes": episodes,
            "reward_mean": reward, "collision_rate": violation,
            "violation_rate": {"crash": violation, "quiet": 0.0}, "per_episode": per_episode}))


def test_a_row_is_tested_against_rows_of_another_folder(tmp_path, capsys):
    _store_row(tmp_path / "a", "PPO + state", [19.0, 20.0, 21.0], [0.1, 0.2, 0.15])
    _store_row(tmp_path / "b", "PPO", [20.0, 21.0, 22.0], [0.6, 0.5, 0.7])
    _store_row(tmp_path / "b", "PPO-LTL", [30.0], [0.0])      # one seed; its label is no prefix of another
    row = load_row(tmp_path / "a" / "PPO + state")
    assert [e["seed"] for e in row.evals] == [0, 1, 2]
    assert len(load_row(tmp_path / "b" / "PPO").evals) == 3
    [test] = compare_rows(row, [load_row(tmp_path / "b" / "PPO")])
    # 19, 20, 21 vs 20, 21, 22: t = -1/sqrt(2/3) = -1.225 on 4 degrees of freedom, p = 0.288
    assert test["reward_mean"]["p"] == pytest.approx(0.2879, abs=1e-3)
    crash = test["crash viol."]
    assert crash["mean"] == pytest.approx(0.15) and crash["ratio"] == pytest.approx(0.25)
    assert test["collision_rate"]["baseline_mean"] == pytest.approx(0.6)

    out = tmp_path / "tests.json"
    assert main(["compare", str(tmp_path / "a" / "PPO + state"), str(tmp_path / "b" / "PPO"),
                 str(tmp_path / "b" / "PPO-LTL"), "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "| reward | 20.000 [17.516, 22.484] | 21.000 [18.516, 23.484] | 0.95 | 0.288 |" in printed
    assert "Never broken by either row: quiet." in printed and "| quiet viol." not in printed
    saved = json.loads(out.read_text(), parse_constant=lambda name: pytest.fail(f"{name} in strict JSON"))
    assert [t["baseline"] for t in saved] == [f"{tmp_path / 'b'}/PPO", f"{tmp_path / 'b'}/PPO-LTL"]
    assert saved[1]["reward_mean"]["p"] is None and saved[1]["reward_mean"]["baseline_mean"] == 30.0


def test_rows_that_measure_different_things_are_refused(tmp_path, capsys):
    _store_row(tmp_path / "a", "PPO", [1.0, 2.0], [0.1, 0.2])
    _store_row(tmp_path / "zones", "PPO", [1.0, 2.0], [0.1, 0.2], env="zones")
    _store_row(tmp_path / "other-episodes", "PPO", [1.0, 2.0], [0.1, 0.2], first_episode=0)
    for other, reason in [("zones", "evaluated on zones"), ("other-episodes", "episode seeds 0..2")]:
        assert main(["compare", str(tmp_path / "a" / "PPO"), str(tmp_path / other / "PPO")]) == 2
        error = capsys.readouterr().err
        assert reason in error and "not comparable" in error and error.count("\n") == 1
    assert main(["compare", str(tmp_path / "a" / "PP"), str(tmp_path / "a" / "PPO")]) == 2
    assert "no finished run of 'PP'" in capsys.readouterr().err
    assert main(["compare", str(tmp_path / "a" / "PPO"), str(tmp_path / "PPO")]) == 2
    assert "is not a results folder" in capsys.readouterr().err
