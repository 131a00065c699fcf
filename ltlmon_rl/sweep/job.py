"""One run of a sweep, as a worker runs it: train, evaluate, write ``eval.json``.

A :class:`RunJob` is plain data (it travels as JSON to a local worker process and
pickled to a Ray worker).  :func:`run_job` calls :func:`ltlmon_rl.runs.training.train`
and :func:`ltlmon_rl.runs.evaluation.evaluate` directly, with the process's output
(file descriptors 1 and 2, so SB3's and C libraries' messages too) appended to the
run's ``train.log``, and keeps the run's state in a small status file
(:data:`STATUS`) that the driver's progress line reads.  It never raises for a
failed run: the failure is the returned state, and the traceback is in the log.

"Finished" (:func:`evaluated`: an ``eval.json`` that verifies, for the full budget) is
checked again once the worker holds the run's lock: a run that another sweep
finished in the meantime is reported done, not trained or evaluated again.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import sys
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from ..runs.atomic import DamagedFile, atomic_path, read_json_object
from ..runs.evaluation import SUMMARY_KEYS, UnverifiedResult, evaluate, format_table, read_evaluation, save_evaluation
from ..runs.run_lock import RunLocked, run_lock
from ..runs.checkpoints import resume_source
from ..runs.config import RunConfig
from ..runs.training import TrainingInterrupted, train
from .keys import code_version, run_key

#: the run's state, written by the worker (and "queued" by the driver): see :func:`write_status`
STATUS = ".sweep-status.json"
#: where a run continued from another experiment's run records that run (see ``continue_from``)
CONTINUED_FROM = "continued_from.json"
LOG = "train.log"
#: the marker file in a run directory that asks the task running it to stop
#: (written by :func:`ltlmon_rl.sweep.backends.request_cancel`)
CANCEL = ".sweep-cancel"
#: the worker's exit code when another live process holds the run's lock (EX_TEMPFAIL)
LOCKED_EXIT = 75


@dataclass
class RunJob:
    """Everything a worker needs for one run; ``directory`` and ``cwd`` are absolute paths."""

    name: str                 # the run directory's name, e.g. "PPO-s0"
    origin: str               # what asked for it, for messages: "zones-main's 'PPO'"
    config: RunConfig
    directory: str
    episodes: int             # evaluation episodes
    checkpoint_every: int = 0
    continue_from: str = ""   # a finished run (directory) of another experiment that this one extends
    threads: int = 1          # torch threads (a Ray task's num_cpus)
    cwd: str = field(default_factory=os.getcwd)   # where the config's relative spec path resolves
    key: str = ""             # the run cache key (:func:`ltlmon_rl.sweep.cache.run_key`)
    code: str = ""            # the code version the key was computed under
    continues: str = ""       # the identity of the run it continues, as in the key

    @property
    def log(self) -> Path:
        return Path(self.directory) / LOG

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def from_json(cls, text: str) -> "RunJob":
        data = json.loads(text)
        return cls(**{**data, "config": RunConfig(**data["config"])})


def read_status(directory: str | Path) -> dict[str, Any]:
    """The run's status file as written by :func:`write_status` (empty when there is none)."""
    try:
        status = json.loads((Path(directory) / STATUS).read_text())
    except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):   # none yet, or caught mid-replace
        return {}                                                           # on a network FS, or damaged
    return status if isinstance(status, dict) else {}


def write_status(directory: str | Path, **status: Any) -> dict[str, Any]:
    """Replace the run's status (``state``: queued, training, evaluating, done, failed,
    skipped, interrupted; ``steps``/``total`` while training) atomically."""
    status = {"time": time.time(), "host": socket.gethostname(), "pid": os.getpid(), **status}
    with atomic_path(Path(directory) / STATUS, fsync=False) as partial:    # rewritten every second: no fsync
        partial.write_text(json.dumps(status) + "\n")
    return status


def evaluated(directory: str | Path, steps: int) -> tuple[bool, str | None]:
    """Whether ``directory`` holds an evaluated run of at least ``steps`` steps: an ``eval.json``
    with every summary key that verifies (:func:`ltlmon_rl.runs.evaluation.read_evaluation`); and
    when it has one that does not count, why not (one line naming the file and key)."""
    path = Path(directory) / "eval.json"
    if not path.exists():
        return False, None
    try:
        result = read_evaluation(path, SUMMARY_KEYS)
    except FileNotFoundError:
        return False, None
    except (DamagedFile, UnverifiedResult) as error:
        return False, str(error)
    return result["train_steps"] >= steps, None


def finished(directory: str | Path, steps: int) -> bool:
    """Whether ``directory`` holds an evaluated run of at least ``steps`` steps (:func:`evaluated`)."""
    return evaluated(directory, steps)[0]


def cancel_requested(job: RunJob) -> bool:
    """Whether the driver asked ``job`` to stop (its :data:`CANCEL` marker exists)."""
    return _marked(Path(job.directory))


def _marked(directory: Path) -> bool:
    return (directory / CANCEL).exists()


def _stop_for_the_marker() -> None:
    """Stop training as a SIGINT would, and ignore the SIGINT that the supervising
    :func:`~ltlmon_rl.sweep.backends.run_in_process` sends for the same marker, so that
    it cannot cut the checkpoint being saved."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    raise KeyboardInterrupt("cancel requested by the sweep's driver")


class StatusCallback(BaseCallback):
    """An SB3 callback that records the step count in the status file after each rollout
    (at most once a ``every`` seconds) and stops training, as Ctrl-C does, once the run's
    :data:`CANCEL` marker exists (a stat call per rollout)."""

    def __init__(self, directory: Path, total: int, every: float = 1.0):
        super().__init__()
        self.directory, self.total, self.every = directory, total, every
        self.start, self.last = None, 0.0

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        if _marked(self.directory):
            _stop_for_the_marker()
        if self.start is None:
            self.start = self.num_timesteps - self.model.n_steps * self.model.n_envs
        if time.monotonic() - self.last >= self.every:
            self.last = time.monotonic()
            write_status(self.directory, state="training", steps=self.num_timesteps, start_steps=self.start,
                         total=self.total)


@contextmanager
def _output_to(path: Path) -> Iterator[None]:
    """Append this process's stdout and stderr (the file descriptors) to ``path``."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with path.open("a") as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        try:
            yield
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


@contextmanager
def _working_directory(path: str) -> Iterator[None]:
    before = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(before)


def run_job(job: RunJob) -> dict[str, Any]:
    """Train and evaluate ``job`` in this process (a backend gives each job a process of
    its own: :func:`ltlmon_rl.sweep.backends.run_in_process`); returns its final status
    (``state`` done, failed, skipped or interrupted; ``stage`` and ``error`` for a failure)."""
    directory = Path(job.directory)
    with _working_directory(job.cwd):
        try:
            # locked before anything is written: a sweep that lost the race for the run to
            # another one must not touch the holder's status file or log
            with run_lock(directory):
                return _run_locked(job, directory)
        except RunLocked as locked:
            return {"state": "skipped", "error": str(locked)}


def _run_locked(job: RunJob, directory: Path) -> dict[str, Any]:
    stage = "setup"
    with _output_to(job.log):
        try:
            key, code = job.key, job.code
            if code and code_version() != code:
                # sources edited since the sweep started, or another install on a cluster node: the
                # run is what this code trains, so it is recorded (and cached) under this code's key
                print(f"warning: this worker's sources ({code_version()}) are not the driver's ({code}); "
                      "the run is recorded under this worker's", flush=True)
                code = code_version()
                key = run_key(job.config, job.episodes, code, job.continues)
            if cancel_requested(job):      # its SIGINT may have come before main() installed the handler
                _stop_for_the_marker()
            if finished(directory, job.config.steps):     # another sweep finished it since the driver looked
                print(f"{directory}: finished already (by another sweep since this one looked); "
                      "not trained or evaluated again", flush=True)
                return write_status(directory, state="done", already=True)
            stage = "train"
            resume = resume_source(directory) is not None       # an interrupted or shorter run: continue it
            config = job.config
            print(f"training {config.method} on {config.env} for {config.steps} steps (seed {config.seed}) -> "
                  f"{directory} on {socket.gethostname()}, {job.threads} thread(s)", flush=True)
            write_status(directory, state="training", steps=0, total=job.config.steps)
            train(job.config, directory, resume=resume, checkpoint_every=job.checkpoint_every, threads=job.threads,
                  callback=StatusCallback(directory, job.config.steps))
            stage = "eval"
            write_status(directory, state="evaluating", steps=job.config.steps, total=job.config.steps)
            result = evaluate(directory, episodes=job.episodes)
            result["run_key"], result["code_version"] = key, code
            if (directory / CONTINUED_FROM).exists():    # provenance beside the figures it qualifies
                result["continued_from"] = read_json_object(directory / CONTINUED_FROM, ("run",))
            save_evaluation(directory, result)
            print(format_table(result), flush=True)
        except (TrainingInterrupted, KeyboardInterrupt) as stop:
            print(f"interrupted: {stop}", flush=True)
            return write_status(directory, state="interrupted", stage=stage, error=str(stop))
        except Exception as error:   # noqa: BLE001 - any failure of one run is reported, the sweep goes on
            traceback.print_exc()
            return write_status(directory, state="failed", stage=stage, error=f"{type(error).__name__}: {error}")
    return write_status(directory, state="done")


def main() -> int:
    """``python -m ltlmon_rl.sweep``: run the job given as JSON on stdin (the process that
    :func:`ltlmon_rl.sweep.backends.run_in_process` starts for each run, on either backend);
    exit 0 when it finished, :data:`LOCKED_EXIT` when another process trains the run,
    130 when interrupted, else 1."""
    # SIGINT (Ctrl-C, a cancelled Ray task) must be KeyboardInterrupt, so that train() saves a
    # checkpoint; a Ray worker blocks SIGINT, and a process inherits blocked and ignored signals
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    signal.signal(signal.SIGINT, signal.default_int_handler)
    status = run_job(RunJob.from_json(sys.stdin.read()))
    if status["state"] == "skipped":     # the status file and log are the holder's: the exit code says it
        return LOCKED_EXIT
    return {"done": 0, "interrupted": 130}.get(status["state"], 1)
