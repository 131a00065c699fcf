"""An off-policy run's replay buffer saved beside its model, so that a resumed or continued SAC
run trains on the experience it had, as one uninterrupted run would.

SB3 saves a replay buffer by pickling it, which :mod:`ltlmon_rl.runs.model_io` never loads;
here its arrays (the filled rows only) go into a NumPy ``.npz`` beside the model
(``model.zip`` -> ``model.replay.npz``), read back with ``allow_pickle=False``.  The file is
written after the model it belongs to and records the model's step count: a kill between
the two writes leaves a replay of another step count, which :func:`restore_replay` refuses
(the run then resumes with an empty buffer and says so).  Only the newest save keeps its
replay (a full Zones buffer, 300k transitions of 94 floats, is about 240 MB): a checkpoint's
removes the older checkpoints', the final model's removes them all.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .atomic import atomic_path

#: the arrays of :class:`~ltlmon_rl.algos.sac_lagrangian.CostReplayBuffer` that hold transitions
FIELDS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts", "costs", "letters",
          "ended")
SUFFIX = ".replay.npz"


def replay_path(model_path: str | Path) -> Path:
    """Where the replay of the model saved at ``model_path`` lies: ``model.zip`` ->
    ``model.replay.npz``, ``model_300000_steps.zip`` -> ``model_300000_steps.replay.npz``."""
    model_path = Path(model_path)
    return model_path.with_name(model_path.stem + SUFFIX)


def has_replay(model: Any) -> bool:
    """Whether ``model`` has a replay buffer this module saves (SAC's, with costs and letters)."""
    buffer = getattr(model, "replay_buffer", None)
    return buffer is not None and all(hasattr(buffer, name) for name in FIELDS)


def save_replay(model: Any, model_path: str | Path) -> Path:
    """Write ``model``'s replay buffer beside ``model_path`` (module docstring); then remove the
    replays it supersedes (the other checkpoints'; for the final model, every checkpoint's)."""
    buffer, path = model.replay_buffer, replay_path(model_path)
    rows = buffer.buffer_size if buffer.full else buffer.pos
    arrays = {name: getattr(buffer, name)[:rows] for name in FIELDS}
    with atomic_path(path, suffix=".npz") as partial:     # (np.savez adds .npz to another name)
        np.savez(partial, steps=np.int64(model.num_timesteps), pos=np.int64(buffer.pos),
                 full=np.bool_(buffer.full), buffer_size=np.int64(buffer.buffer_size),
                 n_envs=np.int64(buffer.n_envs), **arrays)
    # the older replays are superseded: a checkpoint's by the next, all of them by the final
    # model's (model.zip beside checkpoints/)
    folder = path.parent if path.name.startswith("model_") else path.parent / "checkpoints"
    for older in folder.glob("model_*_steps" + SUFFIX):
        if older != path:
            older.unlink(missing_ok=True)
    return path


def _replays_of_run(model_path: Path) -> list[Path]:
    """The replays of the run that saved ``model_path``: its own first, then the run's others
    (a checkpoint and the final model can be of the same step count, and only one keeps it)."""
    run = model_path.parent.parent if model_path.parent.name == "checkpoints" else model_path.parent
    others = [run / ("model" + SUFFIX), *sorted((run / "checkpoints").glob("model_*_steps" + SUFFIX))]
    own = replay_path(model_path)
    return [own] + [path for path in others if path != own and path.exists()]


def restore_replay(model: Any, model_path: str | Path) -> str:
    """Fill ``model``'s (empty) replay buffer from its run's replay of the model's step count
    (module docstring); what happened, in words, for the run's log: how many transitions, or
    why none (no file, another step count, another buffer's shape)."""
    reasons = []
    for path in _replays_of_run(Path(model_path)):
        outcome = _restore_from(model, path)
        if not outcome.startswith("an empty"):
            return outcome
        reasons.append(outcome)
    return reasons[0]


def _restore_from(model: Any, path: Path) -> str:
    """:func:`restore_replay` from the one file ``path``."""
    if not path.exists():
        return f"an empty replay buffer ({path.name} not found: saved before replays were kept)"
    buffer = model.replay_buffer
    try:
        with np.load(path, allow_pickle=False) as saved:
            steps = int(saved["steps"])
            if steps != model.num_timesteps:
                return (f"an empty replay buffer ({path.name} is of step {steps}, the model of step "
                        f"{model.num_timesteps}: a save cut off between the two)")
            if int(saved["buffer_size"]) != buffer.buffer_size or int(saved["n_envs"]) != buffer.n_envs:
                return (f"an empty replay buffer ({path.name} holds {int(saved['buffer_size'])} x "
                        f"{int(saved['n_envs'])} rows, this run's buffer {buffer.buffer_size} x {buffer.n_envs})")
            arrays = {name: saved[name] for name in FIELDS}
            pos, full = int(saved["pos"]), bool(saved["full"])
    except (OSError, ValueError, KeyError) as error:
        return f"an empty replay buffer ({path.name} cannot be read: {str(error).splitlines()[0]})"
    rows = buffer.buffer_size if full else pos
    for name, array in arrays.items():
        target = getattr(buffer, name)
        if array.shape != (rows, *target.shape[1:]) or array.dtype != target.dtype:
            return (f"an empty replay buffer ({path.name}: its {name} is {array.dtype}{list(array.shape)}, "
                    f"this run's {target.dtype}{[rows, *target.shape[1:]]})")
    for name, array in arrays.items():
        getattr(buffer, name)[:rows] = array
    buffer.pos, buffer.full = pos, full
    return f"its replay buffer ({rows * buffer.n_envs} transitions)"
