"""Saving a run's model (with its normalisation statistics, as one unit), its checkpoints, and
finding the newest complete save to resume from."""

from __future__ import annotations

from pathlib import Path

from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import unwrap_vec_normalize

from .atomic import atomic_path
from .model_io import IncompleteSave, check_saved, saved_steps, stats_beside, write_stats_member
from .normalization import save_stats, stats_of
from .replay_io import has_replay, save_replay

def save_run(model, path: Path) -> Path:
    """Save ``model`` to ``path`` and, when its env normalises, the statistics: as one unit
    (:mod:`ltlmon_rl.runs.atomic`).  The zip, its ``ltlmon.json`` and the statistics (a member,
    :data:`ltlmon_rl.runs.normalization.MEMBER`) are written under a temporary name that is
    renamed into place last, so that a kill at any moment leaves the previous save or the
    complete new one; the statistics' file beside the zip (``normalize.json``, what older
    readers look for) is replaced just before.  An off-policy model's replay buffer follows
    (:mod:`ltlmon_rl.runs.replay_io`)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    normalizer = unwrap_vec_normalize(model.get_env())
    with atomic_path(path, suffix=".zip") as partial:      # SB3 would add .zip to another suffix
        model.save(partial)
        if normalizer is not None:
            write_stats_member(partial, stats_of(normalizer))
            save_stats(normalizer, stats_beside(path))
    if has_replay(model):     # after the model: a kill between the two leaves a replay of other steps
        save_replay(model, path)
    return path


def checkpoint_path(directory: Path, steps: int) -> Path:
    """Where the checkpoint of ``steps`` lies in ``directory`` (what :func:`resume_source` looks for)."""
    return directory / f"model_{steps}_steps.zip"


class CheckpointCallback(BaseCallback):
    """Saves ``model_<N>_steps.zip`` (:func:`save_run`: with its normalisation statistics) every ``every`` steps."""

    def __init__(self, every: int, directory: Path):
        super().__init__()
        self.every, self.directory = every, directory
        self.next = None

    def _on_step(self) -> bool:
        if self.next is None:
            self.next = (self.num_timesteps // self.every + 1) * self.every
        if self.num_timesteps >= self.next:
            save_run(self.model, checkpoint_path(self.directory, self.num_timesteps))
            self.next += self.every
        return True


def resume_source(out: Path, unsafe: bool = False, needs_stats: bool = False,
                  skipped: list[str] | None = None) -> Path | None:
    """The saved model of ``out`` with the most steps that is readable and complete
    (:func:`ltlmon_rl.runs.model_io.check_saved`: its ``ltlmon.json`` there unless ``unsafe``, its
    normalisation statistics with ``needs_stats``): ``model.zip`` or a checkpoint (a run
    extended beyond a finished budget that crashed has a newer checkpoint).  Each save
    passed over is added to ``skipped`` as ``"<file>: <why>"``; None when none will do."""
    out = Path(out)
    candidates = sorted((out / "checkpoints").glob("model_*_steps.zip")) if (out / "checkpoints").is_dir() else []
    if (out / "model.zip").exists():
        candidates.append(out / "model.zip")
    readable = []
    for path in candidates:
        try:
            readable.append((saved_steps(path), path))
        except IncompleteSave as reason:
            if skipped is not None:
                skipped.append(_relative_reason(out, path, reason))
    # the most steps first; at equal steps a checkpoint before model.zip, as before
    readable.sort(key=lambda item: (-item[0], item[1].name == "model.zip"))
    for _, path in readable:
        try:
            check_saved(path, needs_state=not unsafe, needs_stats=needs_stats)
        except IncompleteSave as reason:
            if skipped is not None:
                skipped.append(_relative_reason(out, path, reason))
            continue
        return path
    return None


def _relative_reason(out: Path, path: Path, reason: Exception) -> str:
    """``checkpoints/model_128_steps.zip: <why>`` from an error that names the full path."""
    text = str(reason)
    name = str(path.relative_to(out)) if path.is_relative_to(out) else str(path)
    return name + text[len(str(path)):] if text.startswith(str(path)) else f"{name}: {text}"
