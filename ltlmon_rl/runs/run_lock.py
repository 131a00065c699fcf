"""One trainer per run directory: a lock file holding the trainer's process id.

Two ``ltlmon-rl train --out DIR`` (or two experiment sweeps over the same
results folder) would otherwise write the same ``model.zip``, checkpoints and
``progress.csv`` at once.  The lock is ``DIR/.lock``, created exclusively, holding
the trainer's process id and host name; a lock whose process is gone (a killed
trainer, a machine restart) is stale and taken over.  A lock taken on another
host (a cluster sweep over a shared filesystem) cannot be checked from here and
counts as held: if that machine is gone, delete the lock file.
"""

from __future__ import annotations

import os
import socket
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


def _lock_owner(directory: str | Path) -> tuple[int, str] | None:
    """(process id, host) written in ``directory``'s lock file, alive or not; None without one."""
    try:
        pid_text, _, host = (Path(directory) / LOCK_NAME).read_text().strip().partition(" ")
    except (FileNotFoundError, NotADirectoryError):
        return None
    if not pid_text.isdigit():
        return None
    return int(pid_text), host or socket.gethostname()   # a bare pid: a lock from before hosts were written


def lock_holder(directory: str | Path) -> tuple[int, str] | None:
    """(process id, host) of the trainer holding ``directory``'s lock: a live process of
    this host or any process of another host; None when unlocked or stale."""
    owner = _lock_owner(directory)
    if owner is None:
        return None
    pid, host = owner
    if host != socket.gethostname():
        return pid, host
    return (pid, host) if pid != os.getpid() and _alive(pid) else None


def holder(directory: str | Path) -> int | None:
    """The process id of the trainer holding ``directory``'s lock (:func:`lock_holder`), or None."""
    held = lock_holder(directory)
    return held[0] if held else None


def describe_holder(directory: str | Path) -> str | None:
    """``process 123`` (``process 123 on node-b`` for another host), or None when unlocked."""
    held = lock_holder(directory)
    if held is None:
        return None
    return f"process {held[0]}" + ("" if held[1] == socket.gethostname() else f" on {held[1]}")


@contextmanager
def run_lock(directory: str | Path) -> Iterator[None]:
    """Hold ``directory``'s lock for the duration of the block; raises
    :class:`RunLocked` when another live process holds it.  Reentrant: a block inside
    another of the same process (a sweep worker locks the run, then ``train`` does)
    neither takes nor releases it."""
    path = Path(directory) / LOCK_NAME
    if _lock_owner(directory) == (os.getpid(), socket.gethostname()):
        yield
        return
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            who = describe_holder(directory)
            if who is not None:
                raise RunLocked(f"{directory} is being trained by {who} (lock file {path}); "
                                "wait for it or stop it") from None
            path.unlink(missing_ok=True)     # stale: its process is gone
            continue
        with os.fdopen(fd, "w") as fh:
            fh.write(f"{os.getpid()} {socket.gethostname()}\n")
        break
    else:
        raise RunLocked(f"{directory}: could not take the lock file {path}")
    try:
        yield
    finally:
        if path.exists() and path.read_text().split()[:1] == [str(os.getpid())]:
            path.unlink()
