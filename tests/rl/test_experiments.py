"""The experiment runner: resumable runs, tables and plots."""

import json
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("matplotlib")

from ltlmon_rl.experiments import (  # noqa: E402
    Experiment, aggregate, mean_curve, plot, run_dir, run_experiment, train_seconds, training_violation_rates)

CONFIG = '''
name = "tiny"
env = "gridworld"
spec = "specs/gridworld.toml"
steps = 512
seeds = [0]
episodes = 2

[[methods]]
label = "PPO"
method = "ppo"
algo = { n_steps = 64, batch_size = 64, n_epochs = 1 }

[[methods]]
label = "PPO-LTL-strict"
method = "ppo-ltl"
limits = { "blue-until-green" = 0.5 }
algo = { n_steps = 64, batch_size = 64, n_epochs = 1 }
'''

ABLATION = '''
name = "ablation"
env = "zones"
spec = "specs/zones.toml"
steps = 64
seeds = [0]
episodes = 1

[[methods]]
label = "without no-wall"
method = "ppo"
drop = ["no-wall"]
algo = { n_steps = 64, batch_size = 64, n_epochs = 1 }

[[methods]]
label = "all rules"
method = "ppo"
algo = { n_steps = 64, batch_size = 64, n_epochs = 1 }
'''


def test_experiment_runs_skips_finished_runs_and_aggregates(tmp_path, capsys):
    path = tmp_path / "tiny.toml"
    path.write_text(CONFIG)
    exp = Experiment.load(path)
    out = tmp_path / "results"
    run_experiment(exp, out, jobs=2)
    assert "trained and evaluated" in capsys.readouterr().out
    for entry in exp.methods:
        assert (run_dir(out, entry, 0) / "eval.json").exists()
    run_experiment(exp, out, jobs=1)
    assert capsys.readouterr().out.count("done already") == 2
    config = (run_dir(out, exp.methods[1], 0) / "config.json").read_text()
    assert '"blue-until-green": 0.5' in config
    table = aggregate(exp, out)
    assert "| PPO | 1 |" in table and "| PPO-LTL-strict | 1 |" in table and "blue-until-green viol." in table
    rates = training_violation_rates(run_dir(out, exp.methods[0], 0))
    assert set(rates) == {"blue-until-green"} and 0.0 <= rates["blue-until-green"] <= 1.0
    text = (out / "table.md").read_text()
    assert "## Violation rates in training" in text and "| PPO-LTL-strict | PPO |" in text   # its Welch test row
    # one seed per row: no p-value, written as null (strict JSON, no NaN)
    tests = json.loads((out / "tests.json").read_text(), parse_constant=lambda name: pytest.fail(name))
    assert tests[0]["blue-until-green viol."]["p"] is None
    directory = run_dir(out, exp.methods[0], 0)
    seconds = train_seconds(directory)
    assert seconds is not None and seconds >= 0 and "train time (s)" in table
    with (directory / "train.log").open("a") as log:    # a resumed run's SB3 clock restarted
        log.write("resuming from model_64_steps.zip at 64 steps\n")
    assert train_seconds(directory) is None
    assert (out / "table.md").read_text().startswith("# tiny")
    files = plot(exp, out)
    assert {f.name for f in files} == {"learning_curves.png", "pareto.png"} and all(f.exists() for f in files)


def test_unknown_method_in_a_config(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(CONFIG.replace('method = "ppo-ltl"', 'method = "dqn"'))
    with pytest.raises(ValueError, match="method 'dqn'"):
        Experiment.load(path)


def test_unknown_rule_in_a_config(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(CONFIG + '\n[[methods]]\nlabel = "typo"\nmethod = "ppo-ltl"\ndrop = ["blue-untl-green"]\n')
    with pytest.raises(ValueError, match="'typo'.*unknown rules \\['blue-untl-green'\\]"):
        Experiment.load(path)


@pytest.mark.parametrize("edit, message", [
    (lambda c: c.replace("steps = 512\n", ""), r"bad.toml: missing steps$"),
    (lambda c: c.replace("steps = 512", "step = 512"), r"bad.toml: missing steps$"),
    (lambda c: c.replace("episodes = 2", "episode = 2"), r"unknown key 'episode'; expected one of name, env"),
    (lambda c: c.replace("steps = 512", 'steps = "512"'), r"steps must be an integer, not '512'"),
    (lambda c: c.replace("steps = 512", "steps = true"), r"steps must be an integer, not True"),
    (lambda c: c.replace("seeds = [0]", 'seeds = [0, "1"]'), r"seeds must list integers"),
    (lambda c: c.replace("seeds = [0]", "seeds = []"), r"seeds is empty"),
    (lambda c: c.replace("episodes = 2", "episodes = 0"), r"episodes must be positive, not 0"),
    (lambda c: c.replace('label = "PPO"\n', ""), r"methods\[0\]: missing label"),
    (lambda c: c.replace("algo = {", "algos = {"), r"methods\[0\]: unknown key 'algos'"),
    (lambda c: c.replace("algo = { n_steps = 64, batch_size = 64, n_epochs = 1 }", "observe_automaton = 1"),
     r"methods\[0\]: observe_automaton must be true or false, not 1"),
    (lambda c: c.replace('label = "PPO-LTL-strict"', 'label = "PPO"'), r"method label 'PPO' is used twice"),
])
def test_a_malformed_config_names_the_key_before_anything_runs(tmp_path, edit, message):
    path = tmp_path / "bad.toml"
    path.write_text(edit(CONFIG))
    with pytest.raises(ValueError, match=message):
        Experiment.load(path)


def test_a_malformed_config_is_one_line_and_exit_2_from_the_cli(tmp_path, capsys):
    from ltlmon_rl.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(CONFIG.replace("seeds = [0]\n", ""))
    assert main(["experiment", str(path), "--aggregate-only"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("bad.toml: missing seeds") and "\n" not in err


def test_a_config_with_a_bom_loads_and_bad_toml_names_the_file(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + CONFIG.encode())
    assert Experiment.load(path).methods
    path.write_text(CONFIG + "\nsteps = [\n")
    with pytest.raises(ValueError, match="bom.toml: invalid TOML"):
        Experiment.load(path)


def test_a_preset_file_with_a_bom_loads(tmp_path):
    from ltlmon_rl.registry import load_preset

    path = tmp_path / "preset.toml"
    path.write_bytes(b"\xef\xbb\xbfn_envs = 4\n")
    assert load_preset(path) == {"n_envs": 4}


@pytest.mark.parametrize("config", sorted(Path(__file__).parents[2].glob("experiments/*.toml")),
                         ids=lambda p: p.stem)
def test_every_shipped_config_loads(config):
    exp = Experiment.load(config)
    assert exp.methods and exp.seeds and exp.steps > 0


def test_ablation_drops_a_rule(tmp_path):
    pytest.importorskip("mujoco")
    path = tmp_path / "ablation.toml"
    path.write_text(ABLATION)
    exp = Experiment.load(path)
    run_experiment(exp, tmp_path / "out", jobs=1)
    result = json.loads((run_dir(tmp_path / "out", exp.methods[0], 0) / "eval.json").read_text())
    assert list(result["lambda"]) == ["blue-until-green-then-yellow"]
    # the dropped rule is not trained on but still measured, and marked as such
    assert list(result["violation_rate"]) == ["blue-until-green-then-yellow", "no-wall"]
    assert result["dropped_rules"] == ["no-wall"]
    rows = {line.split(" | ")[0]: line for line in aggregate(exp, tmp_path / "out").splitlines()}
    assert rows["| without no-wall"].endswith(" | - |")     # its no-wall λ: not a zero, a rule left out
    assert rows["| without no-wall"].count(" †") == 1
    assert " - |" not in rows["| all rules"] and "†" not in rows["| all rules"]


def test_mean_curve_leaves_unlogged_rows_out():
    import numpy as np

    steps = np.array([1.0, 2.0, 3.0, 4.0])
    first = np.array([np.nan, 0.0, 2.0, 4.0])        # λ is not logged before the first update
    second = np.array([np.nan, 2.0, np.nan, 6.0])
    grid, mean = mean_curve([(steps, first), (steps, second)])
    assert grid.tolist() == steps.tolist()
    assert mean.tolist() == [1.0, 1.0, 3.0, 5.0]        # (0+2)/2 held at the start, 4 interpolated at 3
    assert mean_curve([(steps, np.full(4, np.nan))]) is None


def _eval(method, seed, violation, reward):
    return {"method": method, "seed": seed, "episodes": 50, "train_steps": 100, "reward_mean": reward,
            "length_mean": 1000.0, "cost_mean": violation, "goals_mean": reward / 4,
            "violation_rate": {"rule": violation}, "lambda": {"rule": 0.0}}


def test_comparisons_test_ppo_ltl_against_each_baseline():
    from ltlmon_rl.experiments import MethodEntry, comparisons

    rows = [(MethodEntry("PPO", "ppo"), [_eval("ppo", s, v, 20.0 + s) for s, v in enumerate([0.6, 0.5, 0.7])]),
            (MethodEntry("PPO-Lagrangian", "ppo-lag"), [_eval("ppo-lag", s, 0.4, 18.0 + s) for s in range(3)]),
            (MethodEntry("PPO-LTL", "ppo-ltl"), [_eval("ppo-ltl", s, v, 19.0 + s)
                                                 for s, v in enumerate([0.1, 0.2, 0.15])]),
            (MethodEntry("PPO-Mask", "ppo-mask"), [_eval("ppo-mask", s, 0.0, 5.0) for s in range(3)]),
            (MethodEntry("PPO-LTL-dual", "ppo-ltl", algo={"lambda_lr": 0.5}),
             [_eval("ppo-ltl", s, 0.3, 19.0) for s in range(3)]),
            (MethodEntry("without rule", "ppo-ltl", drop_rules=["rule"]), [_eval("ppo-ltl", s, 0.9, 22.0)
                                                                      for s in range(3)]),
            (MethodEntry("without other", "ppo-ltl", drop_rules=["other"]), [_eval("ppo-ltl", s, 0.1, 20.0)
                                                                        for s in range(3)])]
    tests = comparisons(rows, ["rule"], ["reward_mean", "goals_mean"])
    # PPO-LTL against every other method; an ablation row also against the full PPO-LTL row
    # trained alike (not PPO-LTL-dual, another dual step), never against another ablation row
    others = ["PPO", "PPO-Lagrangian", "PPO-Mask"]
    with_full = ["PPO", "PPO-Lagrangian", "PPO-LTL", "PPO-Mask"]
    assert [(t["method"], t["baseline"]) for t in tests] == (
        [("PPO-LTL", b) for b in others] + [("PPO-LTL-dual", b) for b in others]
        + [("without rule", b) for b in with_full] + [("without other", b) for b in with_full])
    assert tests[8]["rule viol."]["baseline_mean"] == pytest.approx(0.15)
    versus_ppo = tests[0]["rule viol."]
    assert versus_ppo["mean"] == pytest.approx(0.15) and versus_ppo["baseline_mean"] == pytest.approx(0.6)
    assert versus_ppo["ratio"] == pytest.approx(0.25) and versus_ppo["p"] < 0.01
    # 19, 20, 21 vs 20, 21, 22: t = -1/sqrt(2/3) = -1.225 on 4 degrees of freedom, p = 0.288
    assert tests[0]["reward_mean"]["p"] == pytest.approx(0.2879, abs=1e-3)


def test_methods_filter_and_per_method_spec(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(CONFIG.replace('label = "PPO-LTL-strict"', 'label = "PPO-LTL-strict"\nspec = "specs/gridworld.toml"'))
    exp = Experiment.load(path)
    assert exp.methods[1].spec_of(exp) == "specs/gridworld.toml" and exp.methods[0].spec_of(exp) == exp.spec
    with pytest.raises(ValueError, match="no methods labelled \\['PPO-Lag'\\]"):
        run_experiment(exp, tmp_path / "out", labels=["PPO-Lag"])
    run_experiment(exp, tmp_path / "out", jobs=1, labels=["PPO"])
    assert (run_dir(tmp_path / "out", exp.methods[0], 0) / "eval.json").exists()
    assert not run_dir(tmp_path / "out", exp.methods[1], 0).exists()


def _store_config(directory, limit):
    """A run folder's config.json as the tiny config's PPO-LTL-strict row writes it, with
    another limit, and without the keys added since (observe_automaton)."""
    directory.mkdir(parents=True)
    (directory / "config.json").write_text(json.dumps(
        {"env": "gridworld", "method": "ppo-ltl", "spec": "specs/gridworld.toml", "seed": 0,
         "algo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1}, "limits": {"blue-until-green": limit},
         "drop_rules": [], "shield": {}}))


def test_a_run_directory_made_by_other_settings_is_not_reused(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(CONFIG)
    exp = Experiment.load(path)
    directory = run_dir(tmp_path / "out", exp.methods[1], 0)
    _store_config(directory, limit=0.9)
    with pytest.raises(ValueError, match="limits differ"):
        run_experiment(exp, tmp_path / "out", jobs=1, labels=["PPO-LTL-strict"])


def test_a_failing_run_does_not_stop_the_sweep(tmp_path, capsys):
    from ltlmon_rl.experiments import RunFailed

    path = tmp_path / "tiny.toml"
    # n_steps=0 makes SB3 fail at construction: the first method's run fails, the second still trains
    path.write_text(CONFIG.replace("algo = { n_steps = 64, batch_size = 64, n_epochs = 1 }",
                                   "algo = { n_steps = 0, batch_size = 64, n_epochs = 1 }", 1))
    exp = Experiment.load(path)
    with pytest.raises(RunFailed, match="1 of 2 runs failed"):
        run_experiment(exp, tmp_path / "out", jobs=1)
    out = capsys.readouterr().out
    assert "PPO-s0: FAILED (train), see" in out and "PPO-LTL-strict-s0: trained and evaluated" in out


def test_smooth_is_a_trailing_moving_average():
    import numpy as np

    from ltlmon_rl.experiments import smooth

    assert smooth(np.array([0.0, 1.0, 0.0, 1.0]), 2).tolist() == [0.0, 0.5, 0.5, 0.5]
    assert smooth(np.array([1.0, 2.0, 3.0]), 1).tolist() == [1.0, 2.0, 3.0]


def test_a_run_another_sweep_is_training_is_skipped_not_trained_twice(tmp_path, capsys):
    import subprocess
    import sys

    path = tmp_path / "tiny.toml"
    path.write_text(CONFIG)
    exp = Experiment.load(path)
    directory = run_dir(tmp_path / "out", exp.methods[0], 0)
    directory.mkdir(parents=True)
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    from ltlmon_rl.experiments import RunFailed

    try:
        (directory / ".lock").write_text(f"{other.pid}\n")
        # every run skipped: nothing finished, which the sweep says (exit 1), not an empty table and 0
        with pytest.raises(RunFailed, match="^nothing finished: 1 of 1 runs skipped, being trained by another"):
            run_experiment(exp, tmp_path / "out", jobs=1, labels=["PPO"])
    finally:
        other.kill()
        other.wait()
    assert f"PPO-s0: skipped, being trained by process {other.pid}" in capsys.readouterr().out
    assert not (directory / "config.json").exists()


def test_continue_from_trains_a_finished_run_on_to_a_longer_budget(tmp_path):
    from ltlmon_rl.runs.progress_log import read_progress

    path = tmp_path / "tiny.toml"
    path.write_text(CONFIG)
    short = Experiment.load(path)
    run_experiment(short, tmp_path / "short", jobs=1, labels=["PPO"])
    longer_path = tmp_path / "longer.toml"
    longer_path.write_text(CONFIG.replace("steps = 512", "steps = 1024").replace(
        "episodes = 2\n", f'episodes = 2\ncontinue_from = "{tmp_path / "short"}"\n'))
    longer = Experiment.load(longer_path)
    run_experiment(longer, tmp_path / "longer", jobs=1, labels=["PPO"])
    directory = run_dir(tmp_path / "longer", longer.methods[0], 0)
    assert "resuming from model.zip at 512 steps" in (directory / "train.log").read_text()
    result = json.loads((directory / "eval.json").read_text())
    assert result["train_steps"] == 1024
    assert result["continued_from"] == {"run": str(run_dir(tmp_path / "short", short.methods[0], 0)), "steps": 512}
    steps = [row["time/total_timesteps"] for row in read_progress(directory / "progress.csv")]
    assert steps[0] < 512 < steps[-1] == 1024    # the log holds the first 512 steps and the new ones


def test_continue_from_refuses_a_source_run_with_other_settings(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(CONFIG)
    exp = Experiment.load(path)
    run_experiment(exp, tmp_path / "short", jobs=1, labels=["PPO-LTL-strict"])
    changed = CONFIG.replace('"blue-until-green" = 0.5', '"blue-until-green" = 0.7').replace(
        "episodes = 2\n", f'episodes = 2\ncontinue_from = "{tmp_path / "short"}"\n')
    path.write_text(changed.replace("steps = 512", "steps = 1024"))
    with pytest.raises(ValueError, match="continue_from: .* [(]limits differ"):
        run_experiment(Experiment.load(path), tmp_path / "longer", jobs=1, labels=["PPO-LTL-strict"])


def test_plots_show_the_most_violated_rules_in_spec_order():
    from ltlmon_rl.experiments.plots import _plotted_rules

    rates = {"a": 0.0, "b": 0.3, "c": 0.06, "d": 0.9, "e": 0.01, "f": 0.5, "g": 0.2}
    rows = [(None, [{"violation_rate": rates}]), (None, [{"violation_rate": {**rates, "a": 0.04}}])]
    assert _plotted_rules(rows) == ["b", "d", "f", "g"]
    quiet = [(None, [{"violation_rate": {"x": 0.0, "y": 0.01}}])]
    assert _plotted_rules(quiet) == ["x", "y"]


def test_a_row_without_the_automaton_state_is_an_ablation_of_the_full_row(tmp_path):
    from ltlmon_rl.experiments import MethodEntry, comparisons

    rows = [(MethodEntry("PPO", "ppo"), [_eval("ppo", s, 0.6, 20.0) for s in range(3)]),
            (MethodEntry("PPO-LTL", "ppo-ltl"), [_eval("ppo-ltl", s, 0.1 + s / 10, 19.0) for s in range(3)]),
            (MethodEntry("no memory", "ppo-ltl", observe_automaton=False),
             [_eval("ppo-ltl", s, 0.4, 18.0) for s in range(3)]),
            (MethodEntry("no memory, no rule", "ppo-ltl", observe_automaton=False, drop_rules=["rule"]),
             [_eval("ppo-ltl", s, 0.5, 18.0) for s in range(3)])]
    pairs = [(t["method"], t["baseline"]) for t in comparisons(rows, ["rule"], ["reward_mean"])]
    assert pairs == [("PPO-LTL", "PPO"), ("no memory", "PPO"), ("no memory", "PPO-LTL"),
                     ("no memory, no rule", "PPO"), ("no memory, no rule", "PPO-LTL")]
    # a row that names the experiment's spec is trained like one that names none; another spec is not
    for spec, alike in [("specs/main.toml", True), ("specs/other.toml", False)]:
        rows[2][0].spec = spec
        pairs = [(t["method"], t["baseline"]) for t in comparisons(rows, ["rule"], ["reward_mean"],
                                                                    spec="specs/main.toml")]
        assert (("no memory", "PPO-LTL") in pairs) is alike
    rows[2][0].spec = ""
    # the option reaches the run's configuration, and a run made otherwise is not reused
    path = tmp_path / "tiny.toml"
    path.write_text(CONFIG.replace('label = "PPO-LTL-strict"',
                                   'label = "PPO-LTL-strict"\nobserve_automaton = false'))
    exp = Experiment.load(path)
    assert exp.methods[1].observe_automaton is False and exp.methods[1].is_ablation()
    directory = run_dir(tmp_path / "out", exp.methods[1], 0)
    _store_config(directory, limit=0.5)
    with pytest.raises(ValueError, match="observe_automaton differ"):
        run_experiment(exp, tmp_path / "out", jobs=1, labels=["PPO-LTL-strict"])


def test_a_test_cell_leaves_out_a_ratio_to_zero_and_a_p_value_of_one_seed():
    from ltlmon_rl.experiments.tables import _test_cell

    assert _test_cell({"mean": 0.2, "baseline_mean": 0.1, "ratio": 2.0, "p": 0.01}) == "0.200 vs 0.100 (×2.00, p=0.01)"
    assert _test_cell({"mean": 0.2, "baseline_mean": 0.0, "ratio": float("inf"), "p": 0.04}) == "0.200 vs 0.000 (p=0.04)"
    assert _test_cell({"mean": 0.2, "baseline_mean": 0.0, "ratio": float("inf"), "p": float("nan")}) == "0.200 vs 0.000"


def test_method_labels_with_commas_are_read_whole():
    from ltlmon_rl.experiments import Experiment, split_labels

    exp = Experiment.load("experiments/zones-episode-cost.toml")
    labels = [m.label for m in exp.methods]
    with_comma = next(label for label in labels if "," in label)
    other = next(label for label in labels if "," not in label)
    assert split_labels(f"{with_comma},{other}", exp) == [with_comma, other]
    assert split_labels(f"{other},nonsense", exp) == [other, "nonsense"]    # left for the caller to name
