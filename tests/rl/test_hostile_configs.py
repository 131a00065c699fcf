"""Hostile configs and arguments (issue 39): names that would leave the output folder,
seeds, counts and run files that used to be accepted and then failed every run (or
wrote NaN figures).  Each case: exit code 2, one line on stderr naming the key or
file and the problem, no traceback, and nothing written (or deleted) outside the
output folder: the whole temporary tree is compared before and after."""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from ltlmon_rl.cli import main  # noqa: E402
from ltlmon_rl.runs.paths import check_inside, check_plain_name, name_problem, remove_tree  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "specs" / "gridworld.toml"
FAST = "algo = { n_steps = 64, batch_size = 64, n_epochs = 1 }"


def config(name: str = "tiny", label: str = "PPO", seeds: str = "[0]", extra: str = "") -> str:
    return (f'name = {json.dumps(name)}\nenv = "gridworld"\nspec = {json.dumps(str(SPEC))}\nsteps = 64\n'
            f'seeds = {seeds}\nepisodes = 1\n{extra}\n[[methods]]\nlabel = {json.dumps(label)}\n'
            f'method = "ppo"\n{FAST}\n')


def tree(root: Path) -> dict[str, str]:
    """Every path under ``root`` with a digest of its contents (links: their target)."""
    state = {}
    for path in sorted(root.rglob("*")):
        key = str(path.relative_to(root))
        if path.is_symlink():
            state[key] = "-> " + str(path.readlink())
        elif path.is_file():
            state[key] = hashlib.sha256(path.read_bytes()).hexdigest()
        else:
            state[key] = "dir"
    return state


def refused(argv: list[str], capsys, words: str, root: Path) -> None:
    """``ltlmon-rl argv`` exits 2 with one line holding ``words``, and ``root`` is unchanged."""
    before = tree(root)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("ltlmon-rl: error: ") and err.count("\n") == 1 and words in err, err
    assert tree(root) == before


@pytest.fixture
def victim(tmp_path: Path) -> Path:
    """A folder outside any output folder that a hostile label points at."""
    keep = tmp_path / "victim" / "victim-s0" / "keep.txt"
    keep.parent.mkdir(parents=True)
    keep.write_text("precious\n")
    return tmp_path / "victim"


# -- experiment configs ---------------------------------------------------------------
@pytest.mark.parametrize("edit, words", [
    ({"label": "ABS"}, "methods[0]: label 'ABS' must be a plain name (it becomes the folder "
                       "runs/<label>-s<seed>): it holds a path separator '/'"),
    ({"label": "../../victim/victim"}, "label '../../victim/victim' must be a plain name"),
    ({"label": ".."}, "label '..' must be a plain name (it becomes the folder runs/<label>-s<seed>): it holds '..'"),
    ({"label": "a\\b"}, "it holds a path separator '\\\\'"),
    ({"label": ""}, "label '' must be a plain name (it becomes the folder runs/<label>-s<seed>): it is empty"),
    ({"label": "two\nlines"}, "label 'two\\nlines' must be a plain name (it becomes the folder "
                              "runs/<label>-s<seed>): it holds a control character '\\n'"),
    ({"label": "a | b"}, "it holds '|' (it would break the Markdown tables)"),
    ({"label": "x" * 201}, "it is longer than 200 bytes"),
    ({"name": "../../x"}, "name '../../x' must be a plain name (it becomes the folder results/<name>): it holds a "
                          "path separator '/'"),
    ({"name": ".."}, "name '..' must be a plain name"),
    ({"name": "/tmp/x"}, "name '/tmp/x' must be a plain name"),
    ({"name": "C:x"}, "name 'C:x' must be a plain name (it becomes the folder results/<name>): it is a path"),
    ({"seeds": "[-1]"}, "seeds must be 0 or more, not -1"),
    ({"seeds": "[0, 1, 0]"}, "seeds lists 0 twice (each seed is one run folder)"),
    ({"extra": "n_envs = 0"}, "n_envs must be positive, not 0"),
])
def test_a_hostile_experiment_config_is_refused_at_load(tmp_path, capsys, monkeypatch, victim, edit, words):
    label = edit.get("label", "PPO")
    if label == "ABS":      # an absolute label: trained into <victim>/victim-s0, and --force deleted it
        label = str(victim / "victim")
        words = words.replace("'ABS'", repr(label))
    path = tmp_path / "bad.toml"
    path.write_text(config(edit.get("name", "tiny"), label, edit.get("seeds", "[0]"), edit.get("extra", "")))
    work = tmp_path / "a" / "b"     # results/../../x would be tmp_path/x
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    refused(["experiment", str(path), "--force", "--jobs", "1"], capsys, words, tmp_path)
    assert (victim / "victim-s0" / "keep.txt").read_text() == "precious\n"


def test_the_hostile_labels_of_issue_39_from_the_command_line(tmp_path, victim):
    """The two reported cases, end to end in a subprocess: exit 2, one line, no traceback."""
    (tmp_path / "abs.toml").write_text(config(label=str(victim / "victim")))
    (tmp_path / "up.toml").write_text(config(name="../../x"))
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    before = tree(tmp_path)
    for name, words in [("abs.toml", f"label {str(victim / 'victim')!r} must be a plain name"),
                        ("up.toml", "name '../../x' must be a plain name")]:
        result = subprocess.run([sys.executable, "-m", "ltlmon_rl", "experiment", str(tmp_path / name), "--force"],
                                capture_output=True, cwd=work, timeout=300)
        err = result.stderr.decode()
        assert result.returncode == 2 and words in err and "Traceback" not in err, err
        assert len(err.strip().splitlines()) == 1, err
    assert tree(tmp_path) == before


def test_experiment_out_that_is_a_file_is_one_line(tmp_path, capsys):
    path = tmp_path / "ok.toml"
    path.write_text(config())
    (tmp_path / "file").write_text("")
    refused(["experiment", str(path), "--out", str(tmp_path / "file")], capsys, "file: not a directory", tmp_path)
    refused(["experiment", str(path), "--out", str(tmp_path / "file" / "sub")], capsys,
            "cannot create the folder: Not a directory", tmp_path)
    refused(["experiment", str(path), "--out", str(tmp_path / "out"), "--jobs", "0"], capsys,
            "--jobs must be positive, not 0", tmp_path)


def test_force_never_deletes_through_a_symbolic_link(tmp_path, capsys, victim):
    path = tmp_path / "ok.toml"
    path.write_text(config())
    runs = tmp_path / "out" / "runs"
    runs.mkdir(parents=True)
    (runs / "PPO-s0").symlink_to(victim / "victim-s0")
    refused(["experiment", str(path), "--out", str(tmp_path / "out"), "--force"], capsys,
            f"resolves to {(victim / 'victim-s0').resolve()}, outside {runs.resolve()}", tmp_path)
    assert (victim / "victim-s0" / "keep.txt").read_text() == "precious\n"


def test_a_damaged_config_json_in_a_run_folder_stops_the_sweep_before_it_starts(tmp_path, capsys):
    path = tmp_path / "ok.toml"
    path.write_text(config())
    run = tmp_path / "out" / "runs" / "PPO-s0"
    run.mkdir(parents=True)
    (run / "config.json").write_text("[1, 2]\n")
    refused(["experiment", str(path), "--out", str(tmp_path / "out")], capsys,
            f"{run / 'config.json'}: expected a JSON object (the run's settings), not list", tmp_path)


# -- the guards themselves -------------------------------------------------------------
def test_remove_tree_deletes_only_inside_its_folder(tmp_path, victim):
    out = tmp_path / "out" / "runs"
    (out / "PPO-s0").mkdir(parents=True)
    (out / "link").symlink_to(victim / "victim-s0")
    with pytest.raises(ValueError, match="outside"):
        remove_tree(victim / "victim-s0", out)
    with pytest.raises(ValueError, match="outside"):
        remove_tree(out / ".." / ".." / "victim" / "victim-s0", out)
    with pytest.raises(ValueError, match="is a symbolic link; not deleting it"):
        remove_tree(out / "link", out)
    with pytest.raises(ValueError, match="outside"):
        remove_tree(out, out)                     # the folder itself is not "inside" it
    assert (victim / "victim-s0" / "keep.txt").exists()
    remove_tree(out / "PPO-s0", out)
    assert not (out / "PPO-s0").exists() and out.is_dir()


def test_the_sweep_force_guard_refuses_a_run_folder_outside_its_root(tmp_path, victim):
    from ltlmon_rl.sweep.job import RunJob
    from ltlmon_rl.sweep.runner import _prepare
    from ltlmon_rl.runs.config import RunConfig

    job = RunJob(name="victim-s0", origin="test", config=RunConfig("gridworld", "ppo", steps=64),
                 directory=str(victim / "victim-s0"), episodes=1)
    with pytest.raises(ValueError, match="outside"):
        _prepare(job, None, True, tmp_path / "out" / "runs")
    assert (victim / "victim-s0" / "keep.txt").exists()


@pytest.mark.parametrize("name", ["PPO", "PPO-LTL (all rules)", "d=0.05 lr=0.01", "PPO + automaton state",
                                  "PPO-LTL-A (episode cost, shared critic)", "a.b", "é"])
def test_plain_names_pass(name):
    assert name_problem(name) is None and check_plain_name(name, "label") == name


def test_check_inside(tmp_path):
    assert check_inside(tmp_path / "a" / "b", tmp_path) == (tmp_path / "a" / "b").resolve()
    with pytest.raises(ValueError, match="outside"):
        check_inside(tmp_path / "a" / ".." / "..", tmp_path)


# -- train, eval, compare ------------------------------------------------------------
@pytest.mark.parametrize("args, words", [
    (["--seed", "-1"], "--seed must be 0 or more, not -1"),
    (["--n-envs", "0"], "--n-envs must be positive, not 0"),
    (["--steps", "0"], "--steps must be positive, not 0"),
    (["--threads", "0"], "--threads must be positive, not 0"),
    (["--checkpoint-every", "-5"], "--checkpoint-every must be 0 or more, not -5"),
])
def test_bad_train_arguments_are_refused_before_anything_is_written(tmp_path, capsys, args, words):
    refused(["train", "--env", "gridworld", "--steps", "64", "--out", str(tmp_path / "run"), *args], capsys,
            words, tmp_path)
    assert not (tmp_path / "run").exists()


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> Path:
    """A tiny trained grid-world run (64 steps), evaluated once."""
    run = tmp_path_factory.mktemp("trained") / "run"
    assert main(["train", "--env", "gridworld", "--method", "ppo", "--steps", "64", "--out", str(run),
                 "--algo", "n_steps=64", "--algo", "batch_size=64", "--algo", "n_epochs=1"]) == 0
    assert main(["eval", str(run), "--episodes", "1"]) == 0
    return run


def test_eval_with_no_episodes_keeps_eval_json(trained, capsys):
    capsys.readouterr()
    refused(["eval", str(trained), "--episodes", "0"], capsys, "--episodes must be positive, not 0", trained.parent)
    assert json.loads((trained / "eval.json").read_text())["episodes"] == 1


@pytest.mark.parametrize("text, words", [
    ("[1, 2]\n", "config.json: expected a JSON object (the run's settings), not list"),
    ('{"env": "gridworld"}\n', "config.json: missing key 'method'"),
    ('{"method": "ppo"}\n', "config.json: missing key 'env'"),
    ('{"env": "gridworld", "method": "ppo", "seed": "x"}\n', "config.json: seed must be an integer, not 'x'"),
    ('{"env": "gridworld", "method": "ppo", "steps": true}\n', "config.json: steps must be an integer, not True"),
    ('{"env": "gridworld", "method": "ppo", "colour": 1}\n', "config.json: unknown key 'colour'"),
    ('{"env": "moon", "method": "ppo"}\n', "config.json: env 'moon' is not one of"),
    ('{"env": "gridworld", "method": "ppo"', "config.json: invalid JSON: Expecting ',' delimiter"),
])
def test_a_damaged_config_json_is_one_line_naming_the_file_and_key(trained, tmp_path, capsys, text, words):
    run = tmp_path / "run"
    shutil.copytree(trained, run)
    (run / "config.json").write_text(text)
    capsys.readouterr()
    refused(["eval", str(run)], capsys, f"{run / words.split(':')[0]}:{words.split(':', 1)[1]}", tmp_path)
    refused(["train", "--env", "gridworld", "--method", "ppo", "--steps", "64", "--out", str(run), "--resume"],
            capsys, f"{run / 'config.json'}:", tmp_path)


def test_eval_of_a_folder_without_a_run_is_one_line(tmp_path, capsys):
    refused(["eval", str(tmp_path / "none")], capsys, f"{tmp_path / 'none' / 'config.json'}: no such file",
            tmp_path)


def test_compare_json_into_a_directory_is_one_line(tmp_path, capsys):
    (tmp_path / "dir").mkdir()
    refused(["compare", "results/a/A", "results/b/B", "--json", str(tmp_path / "dir")], capsys,
            f"--json {tmp_path / 'dir'}: is a directory; give a file name", tmp_path)
