"""Files of a run that a kill cannot leave half-written, and JSON that names the file when it is damaged.

Every file a run or sweep writes and later trusts (``config.json``, ``settings.json``,
``model.zip``, the checkpoints, ``eval.json``, the status file) is written to a
temporary file beside its final place (same folder, so the same filesystem),
flushed and ``fsync``'d, and renamed over the final name with :func:`os.replace`,
which is atomic: a reader, or a run resumed after a kill at any moment, sees
the old file or the new one, never a part.  The temporary names start with a
dot and hold ``.partial-<pid>`` (:data:`PARTIAL`), so that no glob of run files
matches them; a kill leaves at most such a file, which :func:`remove_partials`
clears.

Files that belong together are written as one unit by making one of them the
commit point: it is renamed last, and a reader counts the unit only when it is
in place (a checkpoint's zip holds its own state and statistics; ``eval.json``
is renamed after ``eval.csv``).

Every rename goes through :func:`_commit`, so a test can stop a run between any
two writes (the fault-injection suite, ``tests/rl/test_fault_injection.py``).

:func:`read_json` reads JSON back with one-line errors that name the file (and
:func:`require` the key), never a bare ``JSONDecodeError`` or ``KeyError``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

#: what every temporary name holds (after the final name, before the process id)
PARTIAL = ".partial-"


class DamagedFile(ValueError):
    """A file that cannot be read, is not the JSON expected, or lacks a key (the message names both)."""


def partial_path(path: str | Path, suffix: str = "") -> Path:
    """The temporary name :func:`atomic_path` writes ``path`` under: ``.<name>.partial-<pid><suffix>``
    in the same folder (``suffix``: what a writer insists on, e.g. ``.zip`` for SB3)."""
    path = Path(path)
    return path.with_name(f".{path.name}{PARTIAL}{os.getpid()}{suffix}")


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:       # a platform or filesystem without directory handles
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _commit(partial: Path, path: Path) -> None:
    """Rename ``partial`` over ``path``: the one step at which a written file appears."""
    os.replace(partial, path)


@contextmanager
def atomic_path(path: str | Path, suffix: str = "", fsync: bool = True) -> Iterator[Path]:
    """A temporary path to write ``path``'s new contents to; when the block ends without an
    exception it is ``fsync``'d and renamed over ``path`` (and the folder ``fsync``'d), else
    removed.  ``fsync=False`` for files rewritten every second (the status file)."""
    path = Path(path)
    partial = partial_path(path, suffix)
    try:
        yield partial
        if fsync:
            _fsync_file(partial)
        _commit(partial, path)
    except BaseException:
        partial.unlink(missing_ok=True)
        raise
    if fsync:
        _fsync_dir(path.parent)


def write_bytes_atomic(path: str | Path, data: bytes, fsync: bool = True) -> Path:
    """Replace ``path`` by ``data`` at once (see the module docstring)."""
    with atomic_path(path, fsync=fsync) as partial:
        partial.write_bytes(data)
    return Path(path)


def write_text_atomic(path: str | Path, text: str, fsync: bool = True) -> Path:
    """Replace ``path`` by ``text`` (UTF-8) at once."""
    return write_bytes_atomic(path, text.encode("utf-8"), fsync=fsync)


def write_json_atomic(path: str | Path, data: Any, indent: int | None = 2, fsync: bool = True) -> Path:
    """Replace ``path`` by ``data`` as JSON (with a final newline) at once."""
    return write_text_atomic(path, json.dumps(data, indent=indent) + "\n", fsync=fsync)


def remove_partials(directory: str | Path, prefixes: Sequence[str] = ("",)) -> list[Path]:
    """Remove the temporary files a killed writer left in ``directory`` whose final names start
    with one of ``prefixes``; only call it while holding the run's lock (no live writer)."""
    directory = Path(directory)
    if not directory.is_dir():
        return []
    removed = []
    for path in directory.iterdir():
        name = path.name
        if name.startswith(".") and PARTIAL in name and any(name[1:].startswith(p) for p in prefixes):
            path.unlink(missing_ok=True)
            removed.append(path)
    return removed


def read_json(path: str | Path, what: str = "") -> Any:
    """The JSON in ``path``; a file that cannot be read or parsed (truncated, say) is a
    :class:`DamagedFile` naming it.  A missing file is a ``FileNotFoundError`` as usual."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise
    except (OSError, UnicodeDecodeError) as error:
        raise DamagedFile(f"{path}: cannot read {what or 'it'}: {getattr(error, 'strerror', None) or error}") \
            from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        raise DamagedFile(f"{path}: not valid JSON, truncated or damaged ({error.msg}: line {error.lineno} "
                          f"column {error.colno})") from None


def read_json_object(path: str | Path, required: Sequence[str] = (), what: str = "") -> dict[str, Any]:
    """:func:`read_json` of a file that must hold a JSON object with the keys ``required``."""
    data = read_json(path, what)
    if not isinstance(data, dict):
        raise DamagedFile(f"{path}: expected a JSON object, not {_kind(data)}")
    require(data, required, path)
    return data


def require(data: dict[str, Any], keys: Sequence[str], where: str | Path) -> None:
    """Refuse ``data`` (read from ``where``) without one of ``keys``, naming the first missing."""
    for key in keys:
        if key not in data:
            raise DamagedFile(f"{where}: no {key!r}")


def _kind(value: Any) -> str:
    return {list: "a list", str: "a string", int: "a number", float: "a number", bool: "true or false",
            type(None): "null"}.get(type(value), type(value).__name__)
