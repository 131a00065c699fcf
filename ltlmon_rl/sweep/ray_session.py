"""A Ray session that starts and stops in the background, so that its seconds overlap other work.

Starting a private Ray takes about 2.5 s here and stopping it about 1.2 s; a sweep's
driver meanwhile has its own work to do (imports, loading the experiment, the run
cache lookups before the first run; the tables and plots after the last).
:class:`RaySession` runs ``ray.init`` and later ``ray.shutdown`` in one thread of
its own, which the rest of the process never waits for except in :meth:`wait_ready`.

Why one thread for both, kept alive in between: Ray starts its GCS and raylet with
``PR_SET_PDEATHSIG``, which Linux delivers when the *thread* that forked them ends,
not the process; a thread that only called ``ray.init`` would take the cluster
with it when it returned (seen here: every task then hangs until Ray's 60 s GCS
timeout).  The thread is a daemon so that an exception in the driver never leaves
the interpreter waiting on it; an ``atexit`` hook stops Ray and joins the thread
before Ray's own exit hook runs.
"""

from __future__ import annotations

import atexit
import threading
from typing import Any

#: the session whose shutdown may still be running: a new one waits for it first
_previous: RaySession | None = None


def settle() -> None:
    """Wait until the last session's shutdown, if one is running, has finished."""
    if _previous is not None:
        _previous.join()


class RaySession:
    """``ray.init(**options)`` in a background thread now; ``ray.shutdown()`` there on :meth:`stop`."""

    def __init__(self, ray: Any, options: dict[str, Any]):
        global _previous
        settle()
        _previous = self
        self._ray, self._options = ray, options
        self._ready, self._stop = threading.Event(), threading.Event()
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._own, name="ray-session", daemon=True)
        self._thread.start()
        atexit.register(self.join)

    def _own(self) -> None:
        try:
            self._ray.init(**self._options)
        except BaseException as error:    # noqa: BLE001 - handed to the waiting thread
            self.error = error
            self._ready.set()
            return
        self._ready.set()
        self._stop.wait()
        self._ray.shutdown()

    def wait_ready(self) -> None:
        """Block until Ray is up; re-raise what ``ray.init`` raised."""
        self._ready.wait()
        if self.error is not None:
            raise self.error

    def stop(self) -> None:
        """Ask for ``ray.shutdown`` and return at once (it finishes in the background)."""
        self._stop.set()

    def join(self) -> None:
        """Stop and wait until Ray is shut down."""
        self._stop.set()
        self._thread.join()
