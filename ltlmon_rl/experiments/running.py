"""Running an experiment: its (method, seed) runs as sweep jobs, on a backend."""

from __future__ import annotations

from pathlib import Path

from ..runs.paths import check_inside
from ..sweep.backends import Backend, LocalBackend
from ..sweep.job import RunJob
from ..sweep.runner import run_sweep
from .config import Experiment, run_dir


def jobs_of(exp: Experiment, out: str | Path, labels: list[str] | None = None, threads: int = 1) -> list[RunJob]:
    """The sweep's jobs, seed by seed (every method of a seed before the next seed), so that
    an interrupted sweep compares all methods on the seeds it finished.  ``labels``
    restricts them to those methods."""
    out = Path(out).resolve()
    unknown = sorted(set(labels or ()) - {m.label for m in exp.methods})
    if unknown:
        raise ValueError(f"no methods labelled {unknown} in {exp.name}; labels: {[m.label for m in exp.methods]}")
    methods = [m for m in exp.methods if labels is None or m.label in labels]
    jobs = []
    for seed in exp.seeds:
        for entry in methods:
            config = entry.config(exp, seed)
            directory = check_inside(run_dir(out, entry, seed), out / "runs", "the run folder")
            source = str(run_dir(Path(exp.continue_from), entry, seed)) if exp.continue_from else ""
            jobs.append(RunJob(name=directory.name, origin=f"{exp.name}'s {entry.label!r}", config=config,
                               directory=str(directory), episodes=exp.episodes,
                               checkpoint_every=exp.checkpoint_every, continue_from=source, threads=threads))
    return jobs


def run_experiment(exp: Experiment, out: str | Path, jobs: int = 2, labels: list[str] | None = None,
                   backend: Backend | None = None, force: bool = False, cache: bool = True) -> None:
    """Train and evaluate every (method, seed) of ``exp`` not finished yet into
    ``<out>/runs/<label>-s<seed>``, on ``backend`` (default: :class:`LocalBackend` with
    ``jobs`` processes), seed by seed (:func:`jobs_of`).  With ``cache``, a run finished
    under the same key in any experiment folder beside ``out`` is copied instead of
    trained (:mod:`ltlmon_rl.sweep.cache`); ``force`` retrains from scratch.  Raises
    :class:`RunFailed` at the end if some runs failed (the others still ran)."""
    backend = backend if backend is not None else LocalBackend(jobs)
    sweep = jobs_of(exp, out, labels, threads=backend.cpus_per_run)
    run_sweep(sweep, backend, cache_root=Path(out).resolve().parent if cache else None, force=force,
              root=Path(out) / "runs")


