"""Where a run's code came from: the git commit in config.json and eval.json, and a source
checkout that runs ``python -m ltlmon_rl`` without an install."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

import stable_baselines3  # noqa: E402

from ltlmon_rl.runs import provenance  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def test_the_commit_is_that_of_the_checkout_and_none_outside_one(tmp_path, monkeypatch):
    commit, dirty = provenance.git_state()
    if (ROOT / ".git").exists():
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True).stdout
        assert commit == head.strip() and isinstance(dirty, bool)
    monkeypatch.setattr(provenance, "_PACKAGE_ROOT", tmp_path)     # an install: no .git above the package
    provenance.git_state.cache_clear()
    try:
        assert provenance.git_state() == (None, None)
        assert provenance.provenance()["git_commit"] is None
    finally:
        monkeypatch.undo()
        provenance.git_state.cache_clear()


def test_a_source_checkout_trains_and_evaluates_without_an_install(tmp_path):
    # -S: no site-packages .pth files, so no editable install of ltlmon; the libraries are
    # found on PYTHONPATH, ltlmon and ltlmon_rl in the checkout (its specs/ folder included)
    libraries = Path(stable_baselines3.__file__).resolve().parents[1]
    env = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{libraries}"}
    out = tmp_path / "run"
    for args in (["train", "--env", "gridworld", "--steps", "64", "--algo", "n_steps=64", "--out", str(out)],
                 ["eval", str(out), "--episodes", "1"]):
        done = subprocess.run([sys.executable, "-S", "-m", "ltlmon_rl", *args], cwd=tmp_path, env=env,
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
    config, result = (json.loads((out / name).read_text()) for name in ("config.json", "eval.json"))
    assert Path(config["spec"]).parent == ROOT / "specs"
    for record in (config, result):
        assert record["code_version"].startswith("0.1.0+")
        assert record["git_commit"] == provenance.git_state()[0]
