"""VecNormalize statistics as JSON beside the model (no pickle), and frozen normalisation for evaluation.

stable-baselines3 saves a ``VecNormalize`` by pickling the whole wrapper; a
run directory is something people share, so its statistics are written as
plain numbers instead (``normalize.json``) and loaded into a fresh wrapper.

The same statistics are also a member of the model's zip (:data:`MEMBER`), so that a
model and the statistics it was trained with are saved, and read back, as one file:
the loaders take the member where there is one and the file beside the model only
for models saved before (:func:`ltlmon_rl.runs.model_io.saved_stats`).  Statistics with a
missing or malformed key are a one-line error naming the file and the key.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .atomic import DamagedFile, read_json, require, write_json_atomic

if TYPE_CHECKING:   # annotations only: the run-directory layout (FILE) is imported without SB3 and torch
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import VecNormalize

FILE = "normalize.json"
#: the member of a model's zip that holds the statistics it was trained with
MEMBER = "normalize.json"
#: the keys :func:`save_stats` writes, each read back
KEYS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon", "obs_rms", "ret_rms")


def _rms(rms: RunningMeanStd) -> dict[str, Any]:
    return {"mean": np.asarray(rms.mean).tolist(), "var": np.asarray(rms.var).tolist(), "count": float(rms.count)}


def _load_rms(rms: RunningMeanStd, data: dict[str, Any]) -> None:
    rms.mean = np.asarray(data["mean"], dtype=np.float64).reshape(np.shape(rms.mean))
    rms.var = np.asarray(data["var"], dtype=np.float64).reshape(np.shape(rms.var))
    rms.count = float(data["count"])


def stats_of(venv: VecNormalize) -> dict[str, Any]:
    """``venv``'s running statistics and settings, as :func:`save_stats` writes them."""
    return {"norm_obs": bool(venv.norm_obs), "norm_reward": bool(venv.norm_reward),
            "clip_obs": float(venv.clip_obs), "clip_reward": float(venv.clip_reward),
            "gamma": float(venv.gamma), "epsilon": float(venv.epsilon),
            "obs_rms": _rms(venv.obs_rms), "ret_rms": _rms(venv.ret_rms)}


def save_stats(venv: VecNormalize, path: str | Path) -> None:
    """Write ``venv``'s running statistics and settings to ``path`` (JSON, replaced at once)."""
    write_json_atomic(path, stats_of(venv), indent=None)


def check_stats(data: Any, where: str | Path) -> dict[str, Any]:
    """``data`` (statistics read from ``where``) if it has every key :func:`save_stats` writes,
    with numbers where numbers belong; else a :class:`ltlmon_rl.runs.atomic.DamagedFile` naming the key."""
    if not isinstance(data, dict):
        raise DamagedFile(f"{where}: expected a JSON object of normalisation statistics, not {type(data).__name__}")
    require(data, KEYS, where)
    for key in ("obs_rms", "ret_rms"):
        if not isinstance(data[key], dict):
            raise DamagedFile(f"{where}: {key} must be an object with mean, var and count")
        require(data[key], ("mean", "var", "count"), f"{where}: {key}")
        try:
            mean, var = np.asarray(data[key]["mean"], dtype=np.float64), np.asarray(data[key]["var"], dtype=np.float64)
            float(data[key]["count"])
        except (TypeError, ValueError):
            raise DamagedFile(f"{where}: {key} holds something other than numbers") from None
        if mean.shape != var.shape:
            raise DamagedFile(f"{where}: {key}: mean and var differ in shape ({mean.shape} and {var.shape})")
    for key in ("clip_obs", "clip_reward", "gamma", "epsilon"):
        if isinstance(data[key], bool) or not isinstance(data[key], (int, float)):
            raise DamagedFile(f"{where}: {key} must be a number, not {data[key]!r}")
    return data


def read_stats(source: str | Path | dict[str, Any], where: str | Path | None = None) -> dict[str, Any]:
    """Checked statistics (:func:`check_stats`) from the file ``source``, or ``source`` itself
    when it is a dict already read from ``where`` (a model zip's member)."""
    if isinstance(source, dict):
        return check_stats(source, where or "normalisation statistics")
    return check_stats(read_json(source, "the normalisation statistics"), where or source)


def load_stats(venv: VecNormalize, source: str | Path | dict[str, Any], where: str | Path | None = None) -> None:
    """Load statistics written by :func:`save_stats` (a file, or its contents read from
    ``where``) into ``venv`` (shapes must match)."""
    where = where or source
    data = read_stats(source, where)
    if np.shape(data["obs_rms"]["mean"]) != np.shape(venv.obs_rms.mean):
        raise ValueError(f"{where}: normalisation statistics of shape {np.shape(data['obs_rms']['mean'])} "
                         f"do not fit observations of shape {np.shape(venv.obs_rms.mean)}")
    _load_rms(venv.obs_rms, data["obs_rms"])
    _load_rms(venv.ret_rms, data["ret_rms"])


class FrozenObsNormalizer:
    """Normalises single observations with saved statistics, as the trained policy saw them:
    the first ``len(mean)`` entries (the environment's own observation); entries beyond
    them (the monitors' one-hot states, appended after VecNormalize) pass unchanged."""

    def __init__(self, source: str | Path | dict[str, Any], where: str | Path | None = None):
        data = read_stats(source, where)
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
