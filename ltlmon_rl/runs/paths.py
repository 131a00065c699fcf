"""Names that become path components, and the folders that output must stay in.

An experiment's ``name`` becomes ``results/<name>`` and a method's ``label`` the
run folder ``<out>/runs/<label>-s<seed>``: a name holding a separator, ``..``
or an absolute path would write (and, with ``--force``, delete) outside the
output folder.  :func:`check_plain_name` refuses such a name when the config
is loaded, naming the key and the problem; :func:`check_inside` refuses a
resolved path that leaves its folder (symbolic links included); and
:func:`remove_tree` is the only way a folder is deleted, after the same check.
"""

from __future__ import annotations

import shutil
import unicodedata
from pathlib import Path, PureWindowsPath

__all__ = ["MAX_NAME_BYTES", "check_inside", "check_plain_name", "name_problem", "remove_tree"]

#: the longest name, in UTF-8 bytes (a file name may have 255; ``-s<seed>`` follows a label)
MAX_NAME_BYTES = 200


def name_problem(name: object) -> str | None:
    """Why ``name`` is not a plain name (one path component, printable, no ``|``), or None."""
    if not isinstance(name, str):
        return f"must be a string, not {type(name).__name__}"
    if not name.strip():
        return "is empty"
    for sep in ("/", "\\"):
        if sep in name:
            return f"holds a path separator {sep!r}"
    if ".." in name:
        return "holds '..'"
    if name == "." or PureWindowsPath(name).drive or Path(name).is_absolute():
        return "is a path"
    for ch in name:
        if ch in "\n\r\t" or unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp"):
            return f"holds a control character {ch!r}"
    if "|" in name:
        return "holds '|' (it would break the Markdown tables)"
    if len(name.encode("utf-8")) > MAX_NAME_BYTES:
        return f"is longer than {MAX_NAME_BYTES} bytes"
    return None


def check_plain_name(name: object, key: str, where: str = "", becomes: str = "") -> str:
    """``name`` if it is a plain name, else a ``ValueError`` naming ``where`` (a file, a
    table), the ``key``, the problem and what the name ``becomes`` (a folder)."""
    problem = name_problem(name)
    if problem is not None:
        prefix = f"{where}: " if where else ""
        role = f" (it becomes {becomes})" if becomes else ""
        raise ValueError(f"{prefix}{key} {name!r} must be a plain name{role}: it {problem}")
    return name  # type: ignore[return-value]


def check_inside(path: str | Path, folder: str | Path, what: str = "") -> Path:
    """``path`` resolved, if it lies strictly inside ``folder`` (resolved: a symbolic link
    that leads out is refused); else a ``ValueError`` naming both."""
    resolved, root = Path(path).resolve(), Path(folder).resolve()
    if resolved == root or not resolved.is_relative_to(root):
        label = f"{what} " if what else ""
        raise ValueError(f"{label}{path} resolves to {resolved}, outside {root}")
    return resolved


def remove_tree(path: str | Path, folder: str | Path, what: str = "") -> None:
    """Delete the folder ``path``, which must lie inside ``folder`` (:func:`check_inside`) and
    not be a symbolic link: what ``--force`` removes, and nothing outside the output folder."""
    path = Path(path)
    if path.is_symlink():
        raise ValueError(f"{what + ' ' if what else ''}{path} is a symbolic link; not deleting it "
                         "(remove it by hand)")
    check_inside(path, folder, what)
    shutil.rmtree(path)
