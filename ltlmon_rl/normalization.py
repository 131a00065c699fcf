"""VecNormalize statistics as JSON beside the model (no pickle), and frozen normalisation for evaluation.

stable-baselines3 saves a ``VecNormalize`` by pickling the whole wrapper; a
run directory is something people share, so its statistics are written as
plain numbers instead (``normalize.json``) and loaded into a fresh wrapper.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:   # annotations only: the run-directory layout (FILE) is imported without SB3 and torch
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import VecNormalize

FILE = "normalize.json"


def _rms(rms: RunningMeanStd) -> dict[str, Any]:
    return {"mean": np.asarray(rms.mean).tolist(), "var": np.asarray(rms.var).tolist(), "count": float(rms.count)}


def _load_rms(rms: RunningMeanStd, data: dict[str, Any]) -> None:
    rms.mean = np.asarray(data["mean"], dtype=np.float64).reshape(np.shape(rms.mean))
    rms.var = np.asarray(data["var"], dtype=np.float64).reshape(np.shape(rms.var))
    rms.count = float(data["count"])


def save_stats(venv: VecNormalize, path: str | Path) -> None:
    """Write ``venv``'s running statistics and settings to ``path`` (JSON)."""
    data = {"norm_obs": bool(venv.norm_obs), "norm_reward": bool(venv.norm_reward),
            "clip_obs": float(venv.clip_obs), "clip_reward": float(venv.clip_reward),
            "gamma": float(venv.gamma), "epsilon": float(venv.epsilon),
            "obs_rms": _rms(venv.obs_rms), "ret_rms": _rms(venv.ret_rms)}
    Path(path).write_text(json.dumps(data) + "\n")


def load_stats(venv: VecNormalize, path: str | Path) -> None:
    """Load statistics written by :func:`save_stats` into ``venv`` (shapes must match)."""
    data = json.loads(Path(path).read_text())
    if np.shape(data["obs_rms"]["mean"]) != np.shape(venv.obs_rms.mean):
        raise ValueError(f"{path}: normalisation statistics of shape {np.shape(data['obs_rms']['mean'])} "
                         f"do not fit observations of shape {np.shape(venv.obs_rms.mean)}")
    _load_rms(venv.obs_rms, data["obs_rms"])
    _load_rms(venv.ret_rms, data["ret_rms"])


class FrozenObsNormalizer:
    """Normalises single observations with saved statistics, as the trained policy saw them:
    the first ``len(mean)`` entries (the environment's own observation); entries beyond
    them (the monitors' one-hot states, appended after VecNormalize) pass unchanged."""

    def __init__(self, path: str | Path):
        data = json.loads(Path(path).read_text())
        self.enabled = data["norm_obs"]
        self.mean = np.asarray(data["obs_rms"]["mean"], dtype=np.float64)
        self.std = np.sqrt(np.asarray(data["obs_rms"]["var"], dtype=np.float64) + data["epsilon"])
        self.clip = data["clip_obs"]

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        if not self.enabled:
            return obs
        n = len(self.mean)
        obs = np.asarray(obs, dtype=np.float32).copy()
        # the same formula as VecNormalize.normalize_obs
        obs[:n] = np.clip((obs[:n] - self.mean) / self.std, -self.clip, self.clip)
        return obs
