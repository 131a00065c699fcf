"""A sweep: every job's run directory checked and prepared here, the runs to train handed to a backend.

Before anything runs, every job's directory is checked (:func:`check_same_run`:
a directory made by other settings is refused, as is a ``continue_from`` source
made by other settings), so that a mistake in a config stops the sweep before
hours of training.  Then, job by job in the given order (seed by seed):

* finished already (an ``eval.json`` for the full budget that verifies:
  :func:`ltlmon_rl.sweep.job.evaluated`): nothing to do; a damaged or unverified
  one is said in one line and counts as unfinished (the run is evaluated anew);
* being trained by another live sweep (its lock, :mod:`ltlmon_rl.runs.run_lock`): skipped;
* finished under the same key elsewhere under the results root
  (:class:`ltlmon_rl.sweep.cache.RunCache`), and verified: copied, not trained
  (a hit that does not verify is said and passed over);
* otherwise: ``continue_from``'s run copied in when there is one, and the job
  submitted; the worker resumes from the newest checkpoint or model, and checks
  "finished" again once it holds the run's lock.

``force`` empties the run directory first and bypasses the cache.  Each outcome
is printed as it comes; a failed run names its log and the others go on.  A sweep
in which some run failed or was interrupted, or in which nothing finished (every
run skipped, being trained by other processes), ends in :class:`RunFailed`, which
says why.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable
from pathlib import Path

from ..runs.paths import remove_tree
from ..runs.run_lock import describe_holder
from ..runs.checkpoints import resume_source
from ..runs.config import IDENTITY, differing_settings, read_config_data
from .backends import Backend
from .cache import RunCache, reuse
from ..runs.atomic import PARTIAL, DamagedFile, read_json_object, write_json_atomic
from ..runs.evaluation import UnverifiedResult, read_evaluation
from .job import CONTINUED_FROM, RunJob, evaluated, write_status
from .progress import SweepProgress
from .keys import code_version, run_key


class RunFailed(RuntimeError):
    """A run of a sweep failed; the others go on (its log names the cause)."""


def changed_settings(directory: Path, job: RunJob) -> list[str]:
    """The settings (other than the budget) in which the run stored in ``directory``
    differs from ``job``'s; none when the directory holds no run."""
    path = directory / "config.json"
    if not path.exists():
        return []
    return differing_settings(read_config_data(directory), job.config, IDENTITY)


def check_same_run(job: RunJob) -> None:
    """Refuse a run directory, or a ``continue_from`` source run, that a different configuration made."""
    changed = changed_settings(Path(job.directory), job)
    if changed:
        raise ValueError(f"{job.directory} was made with other settings ({', '.join(changed)} differ from "
                         f"{job.origin}); delete it to train this configuration")
    if job.continue_from:
        changed = changed_settings(Path(job.continue_from), job)
        if changed:
            raise ValueError(f"continue_from: {job.continue_from} was made with other settings "
                             f"({', '.join(changed)} differ from {job.origin})")


def finished(directory: Path, steps: int) -> bool:
    """Whether ``directory`` holds an evaluated run of at least ``steps`` steps whose
    ``eval.json`` verifies (:func:`ltlmon_rl.sweep.job.evaluated`)."""
    return evaluated(directory, steps)[0]


def _evaluation_of(run: Path) -> dict:
    """``run``'s ``eval.json`` if it is there and verifies, else nothing (its figures unknown)."""
    try:
        return read_evaluation(run / "eval.json")
    except (FileNotFoundError, DamagedFile, UnverifiedResult):
        return {}


def _continues(job: RunJob) -> str:
    """What the run continues, for its key: the source's key, else its path and steps; "" when
    it starts from scratch."""
    directory = Path(job.directory)
    record = directory / CONTINUED_FROM
    source = Path(job.continue_from) if job.continue_from else None
    if record.exists():                        # copied in by an earlier, interrupted sweep
        source = Path(read_json_object(record, ("run",))["run"])
    elif source is None or resume_source(directory) is not None or not (source / "model.zip").exists():
        return ""
    result = _evaluation_of(source)
    return result.get("run_key") or f"{source.resolve()}@{result.get('train_steps')}"


def _continue_run(job: RunJob) -> None:
    """Seed a new run directory with the finished run ``job.continue_from`` (model,
    checkpoints, normalisation statistics, logs; not its evaluation), so that training
    goes on from there instead of from scratch."""
    directory, source = Path(job.directory), Path(job.continue_from)
    if resume_source(directory) is not None or not (source / "model.zip").exists():
        return
    # the record first: a copy cut off halfway is still known to continue the source (the next
    # sweep resumes from what was copied, or copies again when nothing readable was)
    directory.mkdir(parents=True, exist_ok=True)
    write_json_atomic(directory / CONTINUED_FROM,
                      {"run": job.continue_from, "steps": _evaluation_of(source).get("train_steps")})
    shutil.copytree(source, directory, dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("eval.json", "eval.csv", ".lock", ".sweep-status.json*", "*.png",
                                                  f"*{PARTIAL}*", CONTINUED_FROM))


def _prepare(job: RunJob, cache: RunCache | None, force: bool, root: Path | None = None,
             note: Callable[[str], None] = print) -> str | None:
    """Settle ``job`` without training where possible: the message if it is settled
    (done, skipped, reused), None when it must be trained (its directory then ready).
    ``force`` deletes the run directory only inside ``root`` (default: its parent folder).
    ``note`` says what does not settle it: a damaged ``eval.json``, a cache hit refused."""
    directory = Path(job.directory)
    who = describe_holder(directory)
    if who is not None:     # another sweep over the same folder trains it now
        return f"{job.name}: skipped, being trained by {who}"
    if force and (directory.exists() or directory.is_symlink()):
        remove_tree(directory, root if root is not None else directory.parent, "--force: the run folder")
    else:
        done, why = evaluated(directory, job.config.steps)
        if done:
            return f"{job.name}: done already"
        if why is not None:       # counts as unfinished: evaluated anew (trained on first if need be)
            note(f"{job.name}: not finished: {why}")
    job.code, job.continues = code_version(), _continues(job)
    job.key = run_key(job.config, job.episodes, job.code, job.continues)
    refused: list[str] = []
    source = cache.find(job.key, exclude=directory, refused=refused) if cache is not None and not force else None
    for line in cache.notes() if cache is not None else ():
        note(line)
    for why in refused:
        note(f"{job.name}: not reusing a cached run that does not verify: {why}")
    if source is not None and resume_source(directory) is None:
        reuse(source, directory, job.key)
        return f"{job.name}: reused {source} (same configuration and code)"
    directory.mkdir(parents=True, exist_ok=True)
    if job.continue_from:
        _continue_run(job)
    return None


def _outcome(job: RunJob, status: dict) -> tuple[str, str | None]:
    """The line reporting a finished job, and ``"failed"``, ``"interrupted"`` or ``"skipped"``
    when it did not finish (None when it did)."""
    state = status.get("state")
    if state == "done":
        if status.get("already"):
            return f"{job.name}: done already (finished by another sweep since this one looked)", None
        return f"{job.name}: trained and evaluated", None
    if state == "skipped":
        return f"{job.name}: skipped, {status.get('error', 'locked by another trainer')}", "skipped"
    stage = status.get("stage", "setup")
    if state == "interrupted":     # cancelled: resumable, not a failure
        where = f"({stage}), see {job.log}" if stage != "setup" and job.log.exists() else \
            f"({stage}): {status.get('error', 'cancelled')}"
        return f"{job.name}: INTERRUPTED {where}", "interrupted"
    if stage == "setup" or not job.log.exists():
        return f"{job.name}: FAILED ({stage}): {status.get('error', 'unknown error')}", "failed"
    return f"{job.name}: FAILED ({stage}), see {job.log}", "failed"


def run_sweep(jobs: list[RunJob], backend: Backend, cache_root: str | Path | None = None, force: bool = False,
              say: Callable[[str], None] = print, poll: float = 1.0, root: str | Path | None = None) -> None:
    """Run ``jobs`` (in this order) on ``backend``: see the module docstring.  ``cache_root``:
    the results folder whose experiments' finished runs may be reused (None: no cache).
    ``root``: the output folder that ``force`` may delete run directories in (default: each
    run directory's parent).  Raises :class:`RunFailed` at the end when some runs failed."""
    for job in jobs:
        check_same_run(job)
    cache = RunCache(cache_root) if cache_root is not None else None
    unfinished: dict[str, list[str]] = {"failed": [], "interrupted": [], "skipped": []}
    progress = SweepProgress(backend.description)

    def report(message: str) -> None:
        progress.clear()
        say(message)

    todo = []
    for job in jobs:
        message = _prepare(job, cache, force, Path(root) if root is not None else None, note=report)
        if message is None:
            todo.append(job)
        else:
            if message.startswith(f"{job.name}: skipped,"):      # another process trains it
                unfinished["skipped"].append(message)
            report(message)
    if todo:
        started = time.monotonic()
        backend.start()
        try:
            for job in todo:
                if describe_holder(job.directory) is None:    # a sweep that took it since: its status
                    write_status(job.directory, state="queued")
                backend.submit(job)
                progress.submitted(job)
            while backend.pending():
                for job, status in backend.wait(poll):
                    message, kind = _outcome(job, status)
                    progress.done(job, status.get("state", "failed"))
                    if kind is not None:
                        unfinished[kind].append(message)
                    report(message)
                progress.update()
        except KeyboardInterrupt:     # let the running runs save a checkpoint, then stop
            progress.clear()
            backend.cancel()
            deadline = time.monotonic() + 60
            while backend.pending() and time.monotonic() < deadline:
                for job, status in backend.wait(poll):
                    report(_outcome(job, status)[0])
            raise
        finally:
            backend.close()
        progress.clear()
        say(f"{backend.description}: {len(todo)} run{'s' if len(todo) != 1 else ''} in "
            f"{time.monotonic() - started:.0f} s")
    failed, interrupted, skipped = unfinished["failed"], unfinished["interrupted"], unfinished["skipped"]
    skip_count = (f"{len(skipped)} of {len(jobs)} runs skipped, being trained by another process (another "
                  "sweep, or the workers of one whose driver was stopped): run the same command again once "
                  "they finish")
    if failed or interrupted:
        counts = [f"{len(failed)} of {len(jobs)} runs failed"] if failed else []
        if interrupted:
            counts.append(f"{len(interrupted)} of {len(jobs)} runs interrupted (run the same command "
                          "again to resume them)")
        if skipped:
            counts.append(skip_count)
        raise RunFailed("; ".join(counts) + ":\n" + "\n".join(failed + interrupted + skipped))
    if skipped and len(skipped) == len(jobs):
        raise RunFailed(f"nothing finished: {skip_count}:\n" + "\n".join(skipped))
    if skipped:
        say(f"note: {skip_count}; the table leaves them out until then")
