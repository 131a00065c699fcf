"""Fault injection (issue 39): kills between the writes, truncated and hand-edited files, two
sweeps over one folder; each case with its exit code and message.

A kill is simulated by :class:`Killed` (a ``BaseException``, so no ``except Exception``
catches it) raised right after the n-th file is renamed into place
(:func:`ltlmon_rl.runs.atomic._commit`, the one step at which a written file appears), for
every n; what a kill would leave besides (a temporary ``.partial-`` file, a cut-off log
line) is planted by hand.  Everything runs on the grid world with budgets of a few
rollouts.
"""

import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("matplotlib")

from ltlmon_rl.runs import atomic  # noqa: E402
from ltlmon_rl.cli import main as rl_main  # noqa: E402
from ltlmon_rl.runs.evaluation import (  # noqa: E402
    DIGEST, SUMMARY_KEYS, UnverifiedResult, check_evaluation, read_evaluation)
from ltlmon_rl.experiments import Experiment, RunFailed, aggregate, jobs_of, run_experiment  # noqa: E402
from ltlmon_rl.runs.model_io import STATE_MEMBER, check_saved  # noqa: E402
from ltlmon_rl.runs.normalization import MEMBER as STATS_MEMBER  # noqa: E402
from ltlmon_rl.sweep.backends import run_in_process  # noqa: E402
from ltlmon_rl.sweep.job import run_job  # noqa: E402
from ltlmon_rl.sweep.runner import _outcome  # noqa: E402
from ltlmon_rl.runs.config import RunConfig  # noqa: E402
from ltlmon_rl.runs.checkpoints import resume_source  # noqa: E402
from ltlmon_rl.runs.training import train  # noqa: E402

FAST = {"n_steps": 32, "batch_size": 64, "n_epochs": 1}
#: ``ltlmon-rl train`` options of the checkpointed run: rollouts of 2 x 32 steps, a checkpoint each
TRAIN = ["train", "--env", "gridworld", "--method", "ppo-ltl", "--n-envs", "2", "--algo", "n_steps=32",
         "--algo", "batch_size=64", "--algo", "n_epochs=1", "--checkpoint-every", "64"]

CONFIG = '''
name = "faults"
env = "gridworld"
spec = "specs/gridworld.toml"
steps = 128
seeds = [0]
episodes = 2

[[methods]]
label = "PPO"
method = "ppo"
algo = { n_steps = 32, batch_size = 64, n_epochs = 1 }
'''       # the preset's 4 envs: one rollout of 128 steps


class Killed(BaseException):
    """What a kill -9 does to the writer: it stops, whatever it was doing."""


def _config(**changes) -> RunConfig:
    return RunConfig("gridworld", "ppo-ltl", steps=256, n_envs=2, algo=dict(FAST), **changes)


def _copy(source: Path, tmp_path: Path, name: str = "run") -> Path:
    target = tmp_path / name
    shutil.copytree(source, target)
    return target


def _strip(zip_path: Path, member: str) -> None:
    """Rewrite ``zip_path`` without ``member`` (what a save cut off before it, or an older save, holds)."""
    with zipfile.ZipFile(zip_path) as archive:
        items = {name: archive.read(name) for name in archive.namelist() if name != member}
    with zipfile.ZipFile(zip_path, "w") as archive:
        for name, data in items.items():
            archive.writestr(name, data)


def _steps_of(name: str) -> int:
    digits = "".join(c if c.isdigit() else " " for c in name).split()
    return int(digits[0]) if digits else 0


@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    """A 256-step PPO-LTL run with a checkpoint every 64 steps (and model.zip)."""
    out = tmp_path_factory.mktemp("checkpointed") / "run"
    train(_config(), out, quiet=True, checkpoint_every=64)
    return out


@pytest.fixture(scope="module")
def normalised(tmp_path_factory):
    """A 128-step PPO run on normalised observations."""
    out = tmp_path_factory.mktemp("normalised") / "run"
    train(RunConfig("gridworld", "ppo", steps=128, n_envs=2, algo=dict(FAST), normalize={"observations": True}),
          out, quiet=True)
    return out


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """A results root holding the finished experiment ``a`` (one run, evaluated by a sweep), and its config."""
    root = tmp_path_factory.mktemp("swept")
    config = root / "faults.toml"
    config.write_text(CONFIG)
    run_experiment(Experiment.load(config), root / "results" / "a", jobs=1)
    return root


@pytest.fixture
def results(swept, tmp_path):
    """A copy of :func:`swept`'s root: (results folder, config path, the run of ``a``)."""
    root = _copy(swept, tmp_path, "root")
    return root / "results", root / "faults.toml", root / "results" / "a" / "runs" / "PPO-s0"


# -- checkpoints and --resume ---------------------------------------------------------------------


def test_a_truncated_old_checkpoint_is_skipped_and_resume_takes_the_newest(checkpointed, tmp_path, capsys):
    run = _copy(checkpointed, tmp_path)
    (run / "model.zip").unlink()
    with (run / "checkpoints" / "model_64_steps.zip").open("r+b") as fh:
        fh.truncate(100)
    assert rl_main([*TRAIN, "--steps", "320", "--resume", "--out", str(run)]) == 0
    out, err = capsys.readouterr()
    assert err.splitlines() == ["--resume: skipping checkpoints/model_64_steps.zip: not a readable zip file, "
                                "truncated or damaged (BadZipFile: File is not a zip file)"]
    assert "resuming from model_256_steps.zip at 256 steps" in out


def test_a_save_cut_off_before_its_ltlmon_json_falls_back_to_the_previous_one(checkpointed, tmp_path, capsys):
    # what the old writer left after a kill between SB3's zip and the ltlmon.json appended to it
    run = _copy(checkpointed, tmp_path)
    (run / "model.zip").unlink()
    _strip(run / "checkpoints" / "model_256_steps.zip", STATE_MEMBER)
    assert rl_main([*TRAIN, "--steps", "320", "--resume", "--out", str(run)]) == 0
    out, err = capsys.readouterr()
    assert err.splitlines() == ["--resume: skipping checkpoints/model_256_steps.zip: no ltlmon.json (a save cut "
                                "off before it was complete, or one from before safe loading, which only "
                                "--unsafe-load reads)"]
    assert "resuming from model_192_steps.zip at 192 steps" in out


def test_resume_with_no_readable_save_is_one_line_per_save_and_exit_2(checkpointed, tmp_path, capsys):
    run = _copy(checkpointed, tmp_path)
    for save in [run / "model.zip", *(run / "checkpoints").glob("*.zip")]:
        save.write_bytes(b"")
    assert rl_main([*TRAIN, "--steps", "320", "--resume", "--out", str(run)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 6 and all(line.startswith("--resume: skipping ") for line in err[:5])
    assert err[-1] == (f"ltlmon-rl: error: --resume: {run} has no readable, complete model.zip or checkpoint "
                       "to resume from")


def test_a_kill_after_any_write_leaves_complete_saves_and_loses_at_most_one_checkpoint(tmp_path, monkeypatch):
    config = _config(normalize={"observations": True})     # with the statistics: two files per save
    real = atomic._commit
    writes: list[str] = []

    def counting(partial, final):
        real(partial, final)
        writes.append(Path(final).name)

    monkeypatch.setattr(atomic, "_commit", counting)
    train(config, tmp_path / "whole", quiet=True, checkpoint_every=64)
    # config, settings, then per save its statistics and the zip (the commit point)
    assert writes == ["config.json", "settings.json"] + [
        name for steps in (64, 128, 192, 256) for name in (f"normalize_{steps}_steps.json",
                                                            f"model_{steps}_steps.zip")] + [
        "normalize.json", "model.zip"]
    for n, name in enumerate(writes, start=1):
        out = tmp_path / f"killed-after-{n}"
        count = [0]

        def killing(partial, final):
            real(partial, final)
            count[0] += 1
            if count[0] == n:
                raise Killed(final)

        monkeypatch.setattr(atomic, "_commit", killing)
        with pytest.raises(Killed):
            train(config, out, quiet=True, checkpoint_every=64)
        monkeypatch.setattr(atomic, "_commit", real)
        assert not list(out.rglob(f"*{atomic.PARTIAL}*")), name
        saves = [*(out / "checkpoints").glob("model_*_steps.zip"), *(out / "model.zip").parent.glob("model.zip")]
        steps = [check_saved(save, needs_stats=True) for save in saves]    # each one readable and complete
        # at most the steps since the last checkpoint are lost: the save being written was the next one
        assert _steps_of(name if name not in ("model.zip", "normalize.json") else "256") - max(steps, default=0) <= 64
        source = resume_source(out, needs_stats=True)
        assert (source is None) == (n < 4), name
        model = train(config, out, resume=source is not None, quiet=True, checkpoint_every=64)
        assert model.num_timesteps >= 256 and check_saved(out / "model.zip", needs_stats=True) >= 256


def test_a_kill_between_the_zip_and_its_ltlmon_json_leaves_no_checkpoint(tmp_path, monkeypatch, capsys):
    import ltlmon_rl.algos.ppo_lagrangian as ppo_lagrangian     # PPOLagrangian.save writes its own state

    real, calls = ppo_lagrangian.write_state, [0]

    def cut_off(model, path):
        calls[0] += 1
        if calls[0] == 3:       # SB3 has written the third checkpoint's zip (under its temporary name)
            raise Killed(path)
        real(model, path)

    monkeypatch.setattr(ppo_lagrangian, "write_state", cut_off)
    out = tmp_path / "run"
    with pytest.raises(Killed):
        train(_config(), out, quiet=True, checkpoint_every=64)
    monkeypatch.undo()
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == ["model_128_steps.zip", "model_64_steps.zip"]
    assert rl_main([*TRAIN, "--steps", "256", "--resume", "--out", str(out)]) == 0
    out_text, err = capsys.readouterr()
    assert "resuming from model_128_steps.zip at 128 steps" in out_text and "skipping" not in err


def test_what_a_kill_leaves_beside_the_saves_is_ignored_and_cleared(checkpointed, tmp_path, capsys):
    run = _copy(checkpointed, tmp_path)
    partials = [run / "checkpoints" / f".model_320_steps.zip{atomic.PARTIAL}4242.zip",
                run / f".model.zip{atomic.PARTIAL}4242.zip", run / f".config.json{atomic.PARTIAL}4242"]
    for partial in partials:
        partial.write_bytes(b"PK\x03\x04 cut off")
    with (run / "progress.csv").open("a") as log:       # the logger's last line, cut off mid-number
        log.write("0.5,1e")
    assert rl_main([*TRAIN, "--steps", "320", "--resume", "--out", str(run)]) == 0
    out, err = capsys.readouterr()
    assert "resuming from model_256_steps.zip at 256 steps" in out and "skipping" not in err
    assert not any(partial.exists() for partial in partials)


# -- normalisation statistics and foreign models --------------------------------------------------


def test_a_normalised_run_evaluates_with_the_statistics_its_model_holds(normalised, tmp_path):
    run = _copy(normalised, tmp_path)
    assert rl_main(["eval", str(run), "--episodes", "2"]) == 0
    before = json.loads((run / "eval.json").read_text())["per_episode"]
    (run / "normalize.json").unlink()         # the zip holds them too: the same evaluation
    assert rl_main(["eval", str(run), "--episodes", "2"]) == 0
    assert json.loads((run / "eval.json").read_text())["per_episode"] == before


@pytest.mark.parametrize("damage, message", [
    ("gone", "normalize.json: missing; {run} was trained on normalised observations and cannot be evaluated "
             "without the statistics it was trained with"),
    ("no obs_rms", "normalize.json: no 'obs_rms'"),
    ("truncated", "normalize.json: not valid JSON, truncated or damaged"),
])
def test_eval_refuses_a_normalised_run_without_its_statistics(normalised, tmp_path, capsys, damage, message):
    run = _copy(normalised, tmp_path)
    _strip(run / "model.zip", STATS_MEMBER)     # a model saved before it held its statistics
    stats = run / "normalize.json"
    if damage == "gone":
        stats.unlink()
    elif damage == "no obs_rms":
        stats.write_text(json.dumps({k: v for k, v in json.loads(stats.read_text()).items() if k != "obs_rms"}))
    else:
        stats.write_text(stats.read_text()[:40])
    assert rl_main(["eval", str(run), "--episodes", "2"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ltlmon-rl: error: ") and message.format(run=run) in err and err.count("\n") == 1
    assert not (run / "eval.json").exists()


def test_resume_skips_a_normalised_save_without_its_statistics(normalised, tmp_path, capsys):
    run = _copy(normalised, tmp_path)
    _strip(run / "model.zip", STATS_MEMBER)
    (run / "normalize.json").unlink()
    assert rl_main(["train", "--env", "gridworld", "--method", "ppo", "--n-envs", "2", "--algo", "n_steps=32",
                    "--algo", "batch_size=64", "--algo", "n_epochs=1", "--normalize", "observations=true",
                    "--steps", "192", "--resume", "--out", str(run)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0] == ("--resume: skipping model.zip: no normalisation statistics (neither its normalize.json "
                      "member nor normalize.json beside it)")


def test_a_model_zip_of_another_method_is_one_line(checkpointed, normalised, tmp_path, capsys):
    run = _copy(normalised, tmp_path)
    shutil.copy(checkpointed / "model.zip", run / "model.zip")      # PPO-LTL's: it observes the automaton
    assert rl_main(["eval", str(run), "--episodes", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert (f"{run / 'model.zip'}: its network does not fit this run's (ppo on gridworld, without the "
            "automaton state): saved by another method or run? (size mismatch") in err


# -- eval.json: digest, recomputation, the cache ---------------------------------------------------


def test_eval_json_verifies_by_its_digest_and_its_recomputed_summary(results):
    _, _, run = results
    path = run / "eval.json"
    result = json.loads(path.read_text())
    assert len(result[DIGEST]) == 64 and check_evaluation(result, path) == "verified"
    assert read_evaluation(path, SUMMARY_KEYS, require_digest=True)["run_key"] == result["run_key"]
    rule = next(iter(result["violation_rate"]))
    edits = [({**result, "reward_mean": 99.5}, r"reward_mean is 99.5 but its per_episode records give "),
             ({**result, "violation_rate": {rule: 0.123}}, rf"violation_rate\[{rule}\] is 0.123 but its per_episode"),
             ({**result, "episodes": 7}, "episodes is 7 but its per_episode records give 2"),
             ({**result, "per_episode": result["per_episode"][:1]}, "do not match their digest")]
    for edited, message in edits:
        with pytest.raises(UnverifiedResult, match=f"^{path}: .*{message}"):
            check_evaluation(edited, path)
    # written before digests: verified by recomputation where its records allow, else read as it is
    legacy = {k: v for k, v in result.items() if k != DIGEST}
    assert check_evaluation(legacy, path) == "recomputed"
    with pytest.raises(UnverifiedResult, match="reward_mean is 99.5"):
        check_evaluation({**legacy, "reward_mean": 99.5}, path)
    assert check_evaluation({k: v for k, v in legacy.items() if k != "per_episode"}, path) == "unchecked"
    with pytest.raises(UnverifiedResult, match=f"no {DIGEST}"):       # the cache reuses none of those
        check_evaluation(legacy, path, require_digest=True)


@pytest.mark.parametrize("tamper, message", [
    (lambda r: {**r, "reward_mean": 99.5}, "reward_mean is 99.5 but its per_episode records give "),
    (lambda r: {k: v for k, v in r.items() if k != DIGEST}, f"no {DIGEST}"),
])
def test_the_cache_refuses_a_hit_that_does_not_verify_and_trains_the_run(results, capsys, tamper, message):
    folder, config, run = results
    (run / "eval.json").write_text(json.dumps(tamper(json.loads((run / "eval.json").read_text()))))
    exp = Experiment.load(config)
    run_experiment(exp, folder / "b", jobs=1)
    out = capsys.readouterr().out
    assert (f"PPO-s0: not reusing a cached run that does not verify: {run.resolve() / 'eval.json'}: {message}"
            in out)
    assert "PPO-s0: trained and evaluated" in out and "reused" not in out
    copy = read_evaluation(folder / "b" / "runs" / "PPO-s0" / "eval.json", SUMMARY_KEYS, require_digest=True)
    assert "cached_from" not in copy and copy["reward_mean"] != 99.5
    assert "99.50" not in aggregate(exp, folder / "b")


def test_a_damaged_eval_json_beside_blocks_no_sweep(results, capsys):
    folder, config, run = results
    for name, text in (("x", "[]"), ("y", '{"run_key": "ab')):
        (folder / "junk" / "runs" / name).mkdir(parents=True)
        (folder / "junk" / "runs" / name / "eval.json").write_text(text)
    run_experiment(Experiment.load(config), folder / "b", jobs=1)
    out = capsys.readouterr().out
    junk = (folder / "junk" / "runs").resolve()
    assert f"run cache: leaving out {junk / 'x' / 'eval.json'}: expected a JSON object, not list" in out
    assert f"run cache: leaving out {junk / 'y' / 'eval.json'}: not valid JSON, truncated or damaged" in out
    assert f"PPO-s0: reused {run.resolve()} (same configuration and code)" in out
    copy = read_evaluation(folder / "b" / "runs" / "PPO-s0" / "eval.json", SUMMARY_KEYS, require_digest=True)
    assert copy["cached_from"]["run"] == str(run.resolve())


def test_a_copy_from_the_cache_cut_off_before_its_eval_json_is_unfinished(results, monkeypatch, capsys):
    folder, config, _ = results
    monkeypatch.setattr("ltlmon_rl.sweep.cache.save_evaluation", lambda *args: (_ for _ in ()).throw(Killed()))
    exp = Experiment.load(config)
    with pytest.raises(Killed):
        run_experiment(exp, folder / "b", jobs=1)
    copy = folder / "b" / "runs" / "PPO-s0"
    assert (copy / "model.zip").exists() and not (copy / "eval.json").exists()     # everything but the marker
    monkeypatch.undo()
    capsys.readouterr()
    run_experiment(exp, folder / "b", jobs=1)
    assert "PPO-s0: trained and evaluated" in capsys.readouterr().out
    assert read_evaluation(copy / "eval.json", SUMMARY_KEYS, require_digest=True)["train_steps"] >= 128


def test_a_plain_eval_of_a_sweep_run_leaves_the_sweep_s_eval_json_alone(results, capsys):
    _, _, run = results
    before = (run / "eval.json").read_bytes()
    assert rl_main(["eval", str(run), "--episodes", "1"]) == 0
    assert (run / "eval.json").read_bytes() == before
    assert f"wrote {run / 'eval-manual.json'} (the sweep's eval.json is kept" in capsys.readouterr().out
    assert read_evaluation(run / "eval-manual.json", require_digest=True)["episodes"] == 1


# -- sweeps ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("damage, message", [
    (lambda text: text[:60], "not valid JSON, truncated or damaged"),
    (lambda text: "[]", "expected a JSON object, not a list"),
    (lambda text: json.dumps({k: v for k, v in json.loads(text).items() if k != "reward_mean"}),
     "no 'reward_mean'"),
])
def test_a_damaged_eval_json_counts_as_unfinished_and_is_evaluated_anew(results, capsys, damage, message):
    folder, config, run = results
    path = run / "eval.json"
    path.write_text(damage(path.read_text()))
    run_experiment(Experiment.load(config), folder / "a", jobs=1, cache=False)
    out = capsys.readouterr().out
    assert f"PPO-s0: not finished: {path.resolve()}: {message}" in out and "PPO-s0: trained and evaluated" in out
    assert read_evaluation(path, SUMMARY_KEYS, require_digest=True)["train_steps"] >= 128
    assert "resuming from model.zip at 128 steps" in (run / "train.log").read_text()    # not trained again


def test_aggregate_only_and_compare_name_an_eval_json_without_reward_mean(results, capsys):
    folder, config, run = results
    path = run / "eval.json"
    path.write_text(json.dumps({k: v for k, v in json.loads(path.read_text()).items() if k != "reward_mean"}))
    assert rl_main(["experiment", str(config), "--out", str(folder / "a"), "--aggregate-only"]) == 0
    out, err = capsys.readouterr()
    assert err == f"ltlmon-rl: warning: {path}: no 'reward_mean'; left out of the table\n"
    assert f"- {path}: no 'reward_mean'" in out and "| PPO |" not in out
    assert "Left out" in (folder / "a" / "table.md").read_text()
    assert rl_main(["compare", str(folder / "a" / "PPO"), str(folder / "a" / "PPO")]) == 2
    assert capsys.readouterr().err == f"ltlmon-rl: error: {path}: no 'reward_mean'\n"


def test_a_run_another_sweep_finished_after_this_one_looked_is_not_evaluated_again(results):
    # two sweeps over one folder: this one prepared the job while the other still trained it
    folder, config, run = results
    job = jobs_of(Experiment.load(config), folder / "a")[0]
    before = (run / "eval.json").read_bytes()
    status = run_in_process(job)
    assert status["state"] == "done" and status["already"] is True
    assert (run / "eval.json").read_bytes() == before
    assert _outcome(job, status)[0] == "PPO-s0: done already (finished by another sweep since this one looked)"
    assert "finished already (by another sweep since this one looked)" in (run / "train.log").read_text()


def _hold(directory: Path):
    """A live process whose pid is written into ``directory``'s lock (an orphaned worker of a killed driver)."""
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    directory.mkdir(parents=True, exist_ok=True)
    (directory / ".lock").write_text(f"{holder.pid}\n")
    return holder


def test_a_sweep_in_which_every_run_is_skipped_exits_1_and_says_why(results, capsys):
    folder, config, _ = results
    holder = _hold(folder / "c" / "runs" / "PPO-s0")
    try:
        assert rl_main(["experiment", str(config), "--out", str(folder / "c")]) == 1
    finally:
        holder.kill()
        holder.wait()
    out, err = capsys.readouterr()
    assert f"PPO-s0: skipped, being trained by process {holder.pid}" in out
    assert err.startswith("ltlmon-rl: nothing finished: 1 of 1 runs skipped, being trained by another process "
                          "(another sweep, or the workers of one whose driver was stopped): run the same "
                          "command again once they finish:\n")


def test_a_sweep_in_which_some_runs_are_skipped_says_so(results, capsys):
    folder, config, _ = results
    config.write_text(CONFIG.replace("seeds = [0]", "seeds = [0, 1]"))
    holder = _hold(folder / "a" / "runs" / "PPO-s1")
    try:
        run_experiment(Experiment.load(config), folder / "a", jobs=1)
    finally:
        holder.kill()
        holder.wait()
    out = capsys.readouterr().out
    assert "PPO-s0: done already" in out and f"PPO-s1: skipped, being trained by process {holder.pid}" in out
    assert "note: 1 of 2 runs skipped, being trained by another process" in out


def test_a_kill_after_any_write_of_a_sweep_run_is_finished_by_the_next_sweep(results, monkeypatch, capsys):
    folder, config, _ = results
    real = atomic._commit
    [job] = jobs_of(Experiment.load(config), folder / "d")
    job.key = "the-key"
    Path(job.directory).mkdir(parents=True)
    writes: list[str] = []
    monkeypatch.setattr(atomic, "_commit", lambda partial, final: (real(partial, final),
                                                                    writes.append(Path(final).name)))
    assert run_job(job)["state"] == "done"
    assert [w for w in writes if w != ".sweep-status.json"] == [
        "config.json", "settings.json", "model.zip", "eval.csv", "eval.json"]
    for n in range(1, len(writes) + 1):      # each run killed after its n-th write, then swept again
        [job] = jobs_of(Experiment.load(config), folder / f"killed-{n}")
        job.key = "the-key"
        Path(job.directory).mkdir(parents=True)
        count = [0]

        def killing(partial, final):
            real(partial, final)
            count[0] += 1
            if count[0] == n:
                raise Killed(final)

        monkeypatch.setattr(atomic, "_commit", killing)
        with pytest.raises(Killed):
            run_job(job)
        monkeypatch.setattr(atomic, "_commit", real)
        assert run_job(job)["state"] == "done", writes[n - 1]
        result = read_evaluation(Path(job.directory) / "eval.json", SUMMARY_KEYS)
        assert result["train_steps"] >= 128 and result["run_key"] == job.key
