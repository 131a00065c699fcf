"""Where a sweep's runs execute: on this machine, or as Ray tasks on a Ray cluster.

Every run, on either backend, is :func:`run_in_process`: a fresh
``python -m ltlmon_rl.sweep`` process that reads the job as JSON on stdin and
calls :func:`ltlmon_rl.sweep.job.run_job` (so ``train`` and ``evaluate`` with the
job's config object), its BLAS/OpenMP threads and torch threads set to the run's
CPUs.  A crash, a leak or a thread setting of one run cannot touch another or
the process that supervises it, and the run's output goes to its ``train.log``.

* :class:`LocalBackend`: ``jobs`` runs at a time, each supervised by a thread.
* :class:`RayBackend`: one Ray task per run with ``num_cpus=cpus_per_run``: the
  task runs :func:`run_in_process` on whichever node Ray places it, so Ray's
  worker processes stay warm and are reused while each run still gets its own
  interpreter.  On the cluster at ``address`` (``"auto"`` or ``HOST:PORT``) or on
  a Ray started in this process with ``jobs × cpus_per_run`` CPUs.  Ray is
  imported only here, and only when this backend is chosen.

Cancelling (Ctrl-C at the driver) works the same way on both: the backend writes
a marker file (:data:`CANCEL`) into each run directory, and every
:func:`run_in_process` that sees its marker passes one SIGINT on to its worker
(which saves a checkpoint) or, not started yet, returns at once.  The worker also
looks for its marker itself, before it trains and after every rollout: a SIGINT
that reaches it before it has installed its handler (while it still imports, and
SIGINT is ignored where the sweep runs under ``nohup``) would be lost otherwise.  Ray's own
``ray.cancel`` is not used for this: it raises KeyboardInterrupt in the task's
thread, which a task waiting on its process does not always receive (seen here;
ray-project/ray#32954), and which can land anywhere, even between starting the
worker process and keeping its handle.  The results' filesystem is shared by
every node anyway (the run directories), so the marker reaches every task.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import signal
import socket
import subprocess
import sys
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from pathlib import Path
from typing import Any, Protocol

from ..runs.run_lock import describe_holder
from .job import CANCEL, LOCKED_EXIT, RunJob, cancel_requested, read_status
from .ray_session import RaySession, settle

INSTALL_HINT = "--backend ray needs Ray, an optional extra: pip install 'ltlmon[cluster]'"


class RayMissing(ValueError):
    """``--backend ray`` without Ray installed (a one-line error with the install command)."""


class Backend(Protocol):
    """What the runner needs of a backend."""

    #: how the progress line names it, e.g. "local (2 jobs)"
    description: str
    #: CPUs (and torch threads) per run
    cpus_per_run: int

    def warm_up(self) -> None:
        """Begin what :meth:`start` needs in the background (may do nothing)."""
        ...

    def start(self) -> None: ...

    def submit(self, job: RunJob) -> None: ...

    def wait(self, timeout: float) -> list[tuple[RunJob, dict[str, Any]]]:
        """The jobs that finished within ``timeout`` seconds, each with its final status."""
        ...

    def pending(self) -> int: ...

    def cancel(self) -> None:
        """Interrupt the running jobs (they save a checkpoint) and drop the queued ones."""
        ...

    def close(self) -> None: ...


#: the status of a job dropped from the queue before it started
CANCELLED = {"state": "interrupted", "stage": "setup", "error": "cancelled before it started"}


def request_cancel(job: RunJob) -> None:
    """Ask whichever task runs (or will run) ``job`` to stop: write its :data:`CANCEL` marker."""
    with contextlib.suppress(OSError):      # a directory gone: there is nothing left to stop
        (Path(job.directory) / CANCEL).write_text("cancel requested by the sweep's driver\n")


def clear_cancel(job: RunJob) -> None:
    """Remove a marker left by an earlier, cancelled sweep (before ``job`` is submitted again)."""
    (Path(job.directory) / CANCEL).unlink(missing_ok=True)


def _check_cpus(jobs: int, cpus_per_run: int) -> None:
    if jobs < 1 or cpus_per_run < 1:
        raise ValueError("--jobs and --cpus-per-run must be at least 1")


def run_in_process(job: RunJob, poll: float = 0.5) -> dict[str, Any]:
    """Run ``job`` in a fresh ``python -m ltlmon_rl.sweep`` process on this machine and
    return its final status.  A cancel (:func:`request_cancel`, checked every ``poll``
    seconds) or an interrupt of this thread (Ctrl-C, Ray's own cancel) is passed on to the
    process as one SIGINT, on which it saves a checkpoint."""
    if not Path(job.directory).is_dir() or not Path(job.cwd).is_dir():
        # the driver made the directory: a node that cannot see it does not share the results' filesystem
        return {"state": "failed", "stage": "setup", "host": socket.gethostname(),
                "error": f"{job.directory} is not visible on {socket.gethostname()}: on a cluster the results "
                         "and the working directory must be on a filesystem every node mounts at the same path"}
    if cancel_requested(job):
        return CANCELLED
    threads = str(job.threads)     # BLAS and OpenMP threads; torch's are set by train(threads=)
    env = {**os.environ, "OMP_NUM_THREADS": threads, "MKL_NUM_THREADS": threads, "OPENBLAS_NUM_THREADS": threads}
    with job.log.open("a") as log:   # what the worker prints before it redirects itself lands here too
        try:
            # its own session: a Ctrl-C at the terminal reaches the driver only, which passes
            # exactly one interrupt on (a second one could cut the checkpoint being saved)
            process = subprocess.Popen([sys.executable, "-m", "ltlmon_rl.sweep"], stdin=subprocess.PIPE,
                                       stdout=log, stderr=subprocess.STDOUT, cwd=job.cwd, env=env, text=True,
                                       start_new_session=True)
        except OSError as error:
            return {"state": "failed", "stage": "setup", "error": f"cannot start a worker process: {error}"}
        interrupted = False            # one SIGINT at most: a second one could cut the checkpoint
        while process.poll() is None:
            try:
                if not process.stdin.closed:
                    with contextlib.suppress(BrokenPipeError):   # a worker that died at once: its exit code says so
                        try:
                            process.stdin.write(job.to_json())
                        finally:
                            process.stdin.close()
                if not interrupted and cancel_requested(job):
                    interrupted = True
                    process.send_signal(signal.SIGINT)     # train() saves a checkpoint and exits 130
                # short waits, not one blocking call, so that the marker is seen
                with contextlib.suppress(subprocess.TimeoutExpired):
                    process.wait(timeout=poll)
            except KeyboardInterrupt:                      # Ctrl-C in-process, or Ray's own cancel
                if not interrupted:
                    interrupted = True
                    process.send_signal(signal.SIGINT)
        if not process.stdin.closed:      # a worker that exited before it was given the job
            with contextlib.suppress(BrokenPipeError):
                process.stdin.close()
    clear_cancel(job)
    if process.returncode == LOCKED_EXIT:     # another sweep trains it: its status file is not ours to read
        holder = describe_holder(job.directory) or "another sweep"
        return {"state": "skipped", "error": f"being trained by {holder}"}
    status = read_status(job.directory)
    if process.returncode == 0 and (status.get("state") != "done" or (status.get("pid"), status.get("host"))
                                    != (process.pid, socket.gethostname())):
        # ours finished the run (exit 0 says so), and another sweep's worker, which took the run's
        # lock as soon as ours released it, has written its own state since: not ours to report
        return {"state": "done"}
    if interrupted and status.get("state") in (None, "queued"):   # stopped before it began
        return CANCELLED
    if status.get("state") in (None, "queued", "training", "evaluating"):   # it died without saying why
        return {"state": "failed", "stage": _stage(status),
                "error": f"the worker process exited with code {process.returncode}"}
    return status


class LocalBackend:
    """``jobs`` runs at a time on this machine, each in its own process (:func:`run_in_process`)."""

    def __init__(self, jobs: int = 2, cpus_per_run: int = 1):
        _check_cpus(jobs, cpus_per_run)
        self.jobs, self.cpus_per_run = jobs, cpus_per_run
        self.description = f"local ({jobs} job{'s' if jobs > 1 else ''})"
        self._pool: ThreadPoolExecutor | None = None
        self._futures: dict[Future, RunJob] = {}

    def warm_up(self) -> None:
        pass

    def start(self) -> None:
        self._pool = ThreadPoolExecutor(max_workers=self.jobs)

    def submit(self, job: RunJob) -> None:
        assert self._pool is not None, "start() first"
        clear_cancel(job)
        self._futures[self._pool.submit(run_in_process, job)] = job

    def wait(self, timeout: float) -> list[tuple[RunJob, dict[str, Any]]]:
        finished, _ = wait(self._futures, timeout=timeout, return_when=FIRST_COMPLETED)
        return [(self._futures.pop(f), CANCELLED if f.cancelled() else f.result()) for f in finished]

    def pending(self) -> int:
        return len(self._futures)

    def cancel(self) -> None:
        for future, job in self._futures.items():
            future.cancel()          # a queued one: dropped
            request_cancel(job)      # a running one: its supervisor passes one SIGINT on

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)


def _stage(status: dict[str, Any]) -> str:
    return {"training": "train", "evaluating": "eval"}.get(status.get("state", ""), "setup")


def import_ray():
    """The ``ray`` module, or :class:`RayMissing` with the install command."""
    try:
        return importlib.import_module("ray")
    except ImportError:
        raise RayMissing(INSTALL_HINT) from None


def local_ray_options(cpus: int) -> dict[str, Any]:
    """``ray.init`` options of the private single-machine Ray that :class:`RayBackend` starts
    without an address: ``cpus`` CPUs, no dashboard, a small object store (results are a
    few hundred bytes), the workers' output left in their logs (each run has its train.log),
    Ray's own messages from errors up (its warning that a driver started off the main
    thread has no SIGTERM handler is expected: see :mod:`.ray_session`)."""
    return {"num_cpus": cpus, "include_dashboard": False, "object_store_memory": 100 * 1024 * 1024,
            "log_to_driver": False, "logging_level": "ERROR"}


class RayBackend:
    """One Ray task per run (see the module docstring)."""

    def __init__(self, address: str | None = None, jobs: int = 2, cpus_per_run: int = 1):
        _check_cpus(jobs, cpus_per_run)
        self.ray = import_ray()
        self.address, self.jobs, self.cpus_per_run = address, jobs, cpus_per_run
        where = f"at {address}" if address else f"in-process, {jobs * cpus_per_run} CPUs"
        self.description = f"ray ({where})"
        self._session: RaySession | None = None
        self._refs: dict[Any, RunJob] = {}
        self._remote = None

    def warm_up(self) -> None:
        """Start Ray (or connect to ``address``) in the background, unless it is already up:
        its start-up then overlaps the driver's own preparation (:mod:`.ray_session`)."""
        if self._session is not None:
            return
        settle()             # a shutdown still under way would otherwise look like a running Ray
        if self.ray.is_initialized():
            return
        if self.address:
            options: dict[str, Any] = {"address": self.address, "log_to_driver": False,
                                       "logging_level": "ERROR"}
        else:
            options = local_ray_options(self.jobs * self.cpus_per_run)
        self._session = RaySession(self.ray, options)

    def start(self) -> None:
        self.warm_up()
        if self._session is not None:
            try:
                self._session.wait_ready()
            except (ConnectionError, RuntimeError, ValueError) as error:
                self._session = None
                raise ValueError(f"cannot start or reach Ray{f' at {self.address}' if self.address else ''}: "
                                 f"{str(error).splitlines()[0] if str(error) else type(error).__name__}") from None
        # max_retries=0: a failed run is reported, and rerunning the sweep resumes it
        self._remote = self.ray.remote(num_cpus=self.cpus_per_run, max_retries=0)(run_in_process)

    def submit(self, job: RunJob) -> None:
        assert self._remote is not None, "start() first"
        clear_cancel(job)
        self._refs[self._remote.remote(job)] = job

    def wait(self, timeout: float) -> list[tuple[RunJob, dict[str, Any]]]:
        if not self._refs:
            return []
        ready, _ = self.ray.wait(list(self._refs), num_returns=len(self._refs), timeout=timeout)
        if not ready:
            return []
        finished = []
        for ref in ready:
            job = self._refs.pop(ref)
            try:
                status = self.ray.get(ref)
            except Exception as error:   # noqa: BLE001 - a crashed worker, a lost node, a cancelled task
                status = read_status(job.directory)
                if status.get("state") not in ("done", "interrupted", "failed", "skipped"):  # the run said nothing
                    status = {"state": "failed", "stage": _stage(status),
                              "error": f"{type(error).__name__}: {str(error).splitlines()[0] if str(error) else ''}"}
            finished.append((job, status))
        return finished

    def pending(self) -> int:
        return len(self._refs)

    def cancel(self) -> None:
        # the marker, not ray.cancel (see the module docstring): a queued task that starts
        # later sees it and returns at once, so the queue empties in moments too
        for job in self._refs.values():
            request_cancel(job)

    def close(self) -> None:
        """Stop the Ray this backend started, in the background (it overlaps the driver's
        tables and plots; the process waits for it at exit, a new session before it starts)."""
        if self._session is not None:
            self._session.stop()
            self._session = None


BACKENDS = ("local", "ray")


def make_backend(name: str, jobs: int = 2, address: str | None = None, cpus_per_run: int = 1) -> Backend:
    """The backend called ``name`` (:data:`BACKENDS`); ``address`` only for ``"ray"``."""
    if name == "local":
        if address:
            raise ValueError("--address is for --backend ray")
        return LocalBackend(jobs, cpus_per_run)
    if name == "ray":
        return RayBackend(address, jobs, cpus_per_run)
    raise ValueError(f"unknown backend {name!r}; expected one of {', '.join(BACKENDS)}")
