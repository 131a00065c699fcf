"""One trainer per run directory: a lock file holding the trainer's process id.

Two ``ltlmon-rl train --out DIR`` (or two experiment sweeps over the same
results folder) would otherwise write the same ``model.zip``, checkpoints and
``progress.csv`` at once.  The lock is ``DIR/.lock``, created exclusively; a
lock whose process is gone (a killed trainer, a machine restart) is stale and
taken over.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

LOCK_NAME = ".lock"


class RunLocked(ValueError):
    """The run directory is being trained by another live process."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:      # exists, owned by someone else
        return True
    return True


def holder(directory: str | Path) -> int | None:
    """The process id of the live trainer holding ``directory``'s lock, or None."""
    try:
        text = (Path(directory) / LOCK_NAME).read_text().strip()
    except (FileNotFoundError, NotADirectoryError):
        return None
    pid = int(text) if text.isdigit() else None
    return pid if pid is not None and pid != os.getpid() and _alive(pid) else None


@contextmanager
def run_lock(directory: str | Path) -> Iterator[None]:
    """Hold ``directory``'s lock for the duration of the block; raises
    :class:`RunLocked` when another live process holds it."""
    path = Path(directory) / LOCK_NAME
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            pid = holder(directory)
            if pid is not None:
                raise RunLocked(f"{directory} is being trained by process {pid} (lock file {path}); "
                                "wait for it or stop it") from None
            path.unlink(missing_ok=True)     # stale: its process is gone
            continue
        with os.fdopen(fd, "w") as fh:
            fh.write(f"{os.getpid()}\n")
        break
    else:
        raise RunLocked(f"{directory}: could not take the lock file {path}")
    try:
        yield
    finally:
        if path.exists() and path.read_text().strip() == str(os.getpid()):
            path.unlink()
