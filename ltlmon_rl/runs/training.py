"""Training a run: the methods of the paper (:data:`ltlmon_rl.registry.METHODS`) on one entry point,
:func:`train`, into a run directory.

A run directory holds ``config.json``, ``model.zip``, ``normalize.json``
(VecNormalize's statistics, applied frozen by :func:`ltlmon_rl.runs.evaluation.evaluate`),
``progress.csv`` (SB3's logger: rewards, per-rule episode costs and violation
rates, multipliers, losses), TensorBoard logs with ``tensorboard=True``,
and ``checkpoints/``.  The run's settings are :mod:`ltlmon_rl.runs.config`, its
envs and model :mod:`ltlmon_rl.runs.build`, its saves :mod:`ltlmon_rl.runs.checkpoints`.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import asdict
from pathlib import Path

import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import unwrap_vec_normalize

from .atomic import remove_partials, write_json_atomic
from .build import build_model, make_vec_env
from .checkpoints import CheckpointCallback, checkpoint_path, resume_source, save_run
from .replay_io import has_replay, restore_replay
from .config import MODEL_SETTINGS, RunConfig, differing_settings, read_config_data
from .model_io import load_model, saved_stats, stats_beside
from .normalization import load_stats
from .progress_log import logged_rows, replay
from .provenance import provenance
from .run_lock import run_lock


class ProgressCallback(BaseCallback):
    """A quiet progress line every 10% of the run (no tqdm dependency)."""

    def __init__(self, total: int, start: int):
        super().__init__()
        self.total, self.start_steps, self.start = total, start, time.time()
        self.next = start + (total - start) / 10

    def _on_step(self) -> bool:
        self.report(self.num_timesteps)
        return True

    def report(self, steps: int) -> None:
        if steps >= self.next:
            rate = (steps - self.start_steps) / max(time.time() - self.start, 1e-9)
            print(f"  {steps}/{self.total} steps ({100 * steps / self.total:.0f}%), {rate:.0f} steps/s", flush=True)
            self.next += (self.total - self.start_steps) / 10


def train(config: RunConfig, out: str | Path, resume: bool = False, checkpoint_every: int = 0,
          threads: int = 1, quiet: bool = False, tensorboard: bool = False, callback=None,
          unsafe_load: bool = False):
    """Train ``config`` into the run directory ``out``; returns the model.

    ``tensorboard``: also write TensorBoard logs (off by default: importing it costs
    about 1.3 s of CPU, 7% of a 60k-step Zones run).  ``callback``: an extra SB3
    callback (e.g. a timer).  ``resume`` loads the newest save without unpickling
    (:func:`ltlmon_rl.runs.model_io.load_model`) unless ``unsafe_load``.  The run directory
    is locked while training (:mod:`ltlmon_rl.runs.run_lock`): a second trainer of the same
    directory is refused."""
    config.validate()
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: not a directory")
    out.mkdir(parents=True, exist_ok=True)
    with run_lock(out):
        return _train(config, out, resume, checkpoint_every, threads, quiet, tensorboard, callback, unsafe_load)


def _train(config: RunConfig, out: Path, resume: bool, checkpoint_every: int, threads: int, quiet: bool,
           tensorboard: bool, callback, unsafe_load: bool):
    settings = config.settings()
    torch.set_num_threads(threads)  # 2 threads made SB3 PPO ~5x slower on 2 cores
    for folder in (out, out / "checkpoints"):      # what a killed save left (we hold the lock: no writer)
        remove_partials(folder, ("model", "normalize", "config.json", "settings.json"))
    source, skipped = None, []
    if resume:
        needs_stats = bool(settings.normalize["observations"] or settings.normalize["reward"])
        source = resume_source(out, unsafe=unsafe_load, needs_stats=needs_stats, skipped=skipped)
        for reason in skipped:      # the newest readable, complete save wins; the others say why not
            print(f"--resume: skipping {reason}", file=sys.stderr, flush=True)
        if source is None:
            raise FileNotFoundError(f"--resume: {out} has no " + ("readable, complete " if skipped else "")
                                    + "model.zip or checkpoint to resume from")
    if resume and (out / "config.json").exists():
        changed = differing_settings(read_config_data(out), config, MODEL_SETTINGS)
        if changed:
            raise ValueError(f"--resume: {out} was trained with other settings ({', '.join(changed)} "
                             "differ); give the same ones, or train into another directory")
    write_json_atomic(out / "config.json", asdict(config) | provenance())   # and the code it ran
    write_json_atomic(out / "settings.json", asdict(settings))
    env = make_vec_env(config, settings)
    model_path = out / "model.zip"
    done = 0
    if resume and source is not None:
        model = load_model(source, env, config, settings=settings, unsafe=unsafe_load)
        done = model.num_timesteps
        normalizer = unwrap_vec_normalize(env)
        if normalizer is not None:
            stats = saved_stats(source)
            if stats is None:
                raise FileNotFoundError(f"{stats_beside(source)}: the normalisation statistics of {source.name} are "
                                        "missing; cannot resume a normalised run without them")
            load_stats(normalizer, *stats)
        replayed = restore_replay(model, source) if has_replay(model) else None
        if not quiet:
            print(f"resuming from {source.name} at {done} steps" + (f", with {replayed}" if replayed else ""))
    else:
        model = build_model(config, env)
    formats = ["csv", "tensorboard"] if tensorboard else ["csv"]
    earlier = logged_rows(out / "progress.csv", done) if done else []
    model.set_logger(configure(str(out), formats))
    replay(model.logger, earlier)
    rollout = model.n_steps * model.n_envs
    total = done + max(0, math.ceil((config.steps - done) / rollout)) * rollout
    if not quiet and total != config.steps and total > done:
        print(f"  the budget rounds up to whole rollouts of {rollout} steps: {total} steps")
    callbacks = [callback] if callback is not None else []
    if checkpoint_every:
        callbacks.append(CheckpointCallback(checkpoint_every, out / "checkpoints"))
    if not quiet:
        callbacks.append(ProgressCallback(total, done))
    if config.steps > done:
        try:
            model.learn(config.steps - done, callback=CallbackList(callbacks), reset_num_timesteps=not done)
        except KeyboardInterrupt:
            # keep what was learned: a checkpoint that --resume continues from (the partial
            # rollout's steps are counted but were not trained on)
            saved = save_run(model, checkpoint_path(out / "checkpoints", model.num_timesteps))
            env.close()
            raise TrainingInterrupted(saved, model.num_timesteps) from None
    save_run(model, model_path)
    env.close()
    return model


class TrainingInterrupted(Exception):
    """Training was interrupted (Ctrl-C); ``path`` is the checkpoint saved at ``steps``."""

    def __init__(self, path: Path, steps: int):
        super().__init__(f"interrupted at {steps} steps; saved {path}; continue with --resume")
        self.path, self.steps = path, steps

