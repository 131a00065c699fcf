"""The wheel works on its own: shipped specs and presets are package data, found from any directory."""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")
# not imported here: MuJoCo picks its GL backend on import, which ltlmon_rl.envs.zones sets first
if importlib.util.find_spec("mujoco") is None:
    pytest.skip("mujoco is not installed", allow_module_level=True)

ROOT = Path(__file__).resolve().parents[2]


def test_the_wheel_trains_zones_from_another_directory(tmp_path):
    # built from a copy of the sources: a build/ folder left in the checkout would keep stale files
    source = tmp_path / "source"
    for name in ("ltlmon", "ltlmon_rl", "specs", "grammars"):
        shutil.copytree(ROOT / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, source / name)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
                    "-w", str(tmp_path / "dist"), str(source)], check=True, cwd=tmp_path)
    wheel = next((tmp_path / "dist").glob("ltlmon-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert "ltlmon_rl/specs/zones-episode.toml" in names and "ltlmon_rl/presets/zones.toml" in names
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(site),
                    str(wheel)], check=True)
    work = tmp_path / "elsewhere"
    work.mkdir()
    # the installed copy comes first on the path, ahead of this checkout's editable install
    env = {**os.environ, "PYTHONPATH": str(site)}
    where = subprocess.run([sys.executable, "-c", "import ltlmon_rl; print(ltlmon_rl.__file__)"], cwd=work,
                           env=env, check=True, capture_output=True, text=True).stdout
    assert where.startswith(str(site))
    subprocess.run([sys.executable, "-m", "ltlmon_rl", "train", "--env", "zones", "--steps", "64",
                    "--n-envs", "2", "--algo", "n_steps=32", "--algo", "batch_size=32", "--algo", "n_epochs=1",
                    "--out", "run"], cwd=work, env=env, check=True, capture_output=True)
    config = json.loads((work / "run" / "config.json").read_text())
    assert config["spec"].startswith(str(site)) and config["spec"].endswith("zones-episode.toml")
    assert config["git_commit"] is None and config["git_dirty"] is None      # an installed wheel: no checkout
    assert (work / "run" / "model.zip").exists() and (work / "run" / "normalize.json").exists()
