"""The live line of a sweep: runs done, running and queued, steps/s, time left.

It reads the runs' status files (:func:`ltlmon_rl.sweep.job.read_status`, which
the workers update after each rollout), so it works the same for every backend
and, on a cluster, over the shared filesystem.  On a terminal the line is
redrawn in place (on stderr, so that stdout keeps one line per finished run);
elsewhere (a log file, CI) it is printed as a new line once a minute.
"""

from __future__ import annotations

import sys
import time
from collections import deque
from typing import TextIO

from .job import RunJob, read_status


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds >= 3600:
        return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


class SweepProgress:
    """Tracks the submitted runs of one backend and draws its line (``backend`` names it)."""

    def __init__(self, backend: str, stream: TextIO | None = None, every: float | None = None):
        self.backend = backend
        self.stream = stream or sys.stderr
        self.live = self.stream.isatty()
        self.every = every if every is not None else (1.0 if self.live else 60.0)
        self.jobs: dict[str, RunJob] = {}
        self.finished: dict[str, str] = {}        # directory -> final state
        self.steps: dict[str, int] = {}           # directory -> steps trained in this sweep
        self.start_steps: dict[str, int] = {}     # directory -> steps it had when this sweep started it
        self.counts = (0, 0, 0, 0, 0)             # done, failed, running, queued, steps left
        self.started = time.monotonic()
        self.samples: deque[tuple[float, int]] = deque(maxlen=60)   # a minute of samples, one a second
        self.last_draw = self.started
        self.width = 0

    def submitted(self, job: RunJob) -> None:
        self.jobs[job.directory] = job

    def done(self, job: RunJob, state: str) -> None:
        self.finished[job.directory] = state
        if state == "done":         # its last rollouts may have ended between two looks
            self.steps[job.directory] = job.config.steps - self.start_steps.get(job.directory, 0)

    def sample(self) -> None:
        """Read the unfinished runs' status files: counts, and steps trained for the rate."""
        running = queued = left = 0
        for directory, job in self.jobs.items():
            if directory in self.finished:
                continue
            status = read_status(directory)
            if status.get("state", "queued") != "queued":      # training, evaluating, or its process exiting
                running += 1
                steps = int(status.get("steps", 0))
                if "start_steps" in status:
                    self.start_steps[directory] = int(status["start_steps"])
                    self.steps[directory] = steps - int(status["start_steps"])
                left += max(0, int(status.get("total", job.config.steps)) - steps)
            else:
                queued += 1
                left += job.config.steps      # a resumed run has less to do: the estimate is an upper bound
        failed = sum(state != "done" for state in self.finished.values())
        self.counts = (len(self.finished) - failed, failed, running, queued, left)
        self.samples.append((time.monotonic(), sum(self.steps.values())))

    def line(self) -> str:
        """The line after a fresh :meth:`sample`, e.g.
        ``local (2 jobs): 3 done, 2 running, 5 queued | 1830 steps/s | 4m10s left | 1m02s so far``."""
        self.sample()
        return self._text()

    def _text(self) -> str:
        done, failed, running, queued, left = self.counts
        now = self.samples[-1][0]
        text = f"{self.backend}: {done} done, {running} running, {queued} queued"
        if failed:
            text += f", {failed} failed or skipped"
        first_time, first_steps = self.samples[0]
        rate = (self.samples[-1][1] - first_steps) / (now - first_time) if now - first_time >= 1 else 0.0
        if rate > 0:
            text += f" | {rate:.0f} steps/s | {_duration(left / rate)} left"
        return text + f" | {_duration(now - self.started)} so far"

    def update(self, force: bool = False) -> None:
        """Sample, and draw the line if it is due (every :attr:`every` seconds) or ``force``."""
        self.sample()        # every call (once a second): a short run is seen even between two lines
        now = time.monotonic()
        if not force and now - self.last_draw < self.every:
            return
        self.last_draw = now
        text = self._text()
        if self.live:
            self.stream.write("\r" + text.ljust(self.width))
            self.width = len(text)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def clear(self) -> None:
        """Rub the live line out before another line is printed (a terminal only)."""
        if self.live and self.width:
            self.stream.write("\r" + " " * self.width + "\r")
            self.stream.flush()
            self.width = 0
