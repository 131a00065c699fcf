"""Where a run's code came from: :func:`code_version` (a hash of the sources and library
versions that affect training) and, from a git checkout, the commit and whether the tree
had changes (:func:`git_state`).  :func:`provenance` is what ``config.json`` and
``eval.json`` record of both (:data:`KEYS`)."""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import subprocess
from pathlib import Path
from typing import Any

import ltlmon

_PACKAGE_ROOT = Path(__file__).resolve().parents[2]   # the checkout, or site-packages
#: source files that drive sweeps or print tables but never touch a run's training or
#: evaluation: editing them does not invalidate the cache
NOT_IN_KEY = {"ltlmon/cli.py", "ltlmon_rl/cli.py",
              *(f"ltlmon_rl/experiments/{name}.py" for name in ("__init__", "config", "running", "tables", "plots",
                                                                "compare", "statistics")),
              *(f"ltlmon_rl/sweep/{name}.py" for name in ("__init__", "__main__", "backends", "cache", "keys",
                                                          "progress", "ray_session", "runner"))}
#: the libraries whose versions change what training computes
LIBRARIES = ("torch", "stable-baselines3", "gymnasium", "numpy", "mujoco", "highway-env", "lark", "networkx")


def _sources() -> list[Path]:
    """The files whose contents are in the code version: every ``.py`` of ``ltlmon`` and
    ``ltlmon_rl`` (less :data:`NOT_IN_KEY`), the presets and the formula grammar."""
    roots = [Path(ltlmon.__file__).parent, _PACKAGE_ROOT / "ltlmon_rl"]
    files = [p for root in roots for p in root.rglob("*.py")]
    files += sorted((roots[1] / "presets").glob("*.toml"))
    grammar = roots[0] / "grammars"                        # an installed wheel
    files += sorted((grammar if grammar.is_dir() else _PACKAGE_ROOT / "grammars").glob("*.lark"))
    return sorted((p for p in files if "__pycache__" not in p.parts and _relative(p) not in NOT_IN_KEY),
                  key=_relative)


def _relative(path: Path) -> str:
    """``path`` from its top package down (``ltlmon_rl/training.py``), the same in a checkout and a wheel."""
    parts = path.resolve().parts
    for i in range(len(parts) - 1, -1, -1):
        if parts[i] in ("ltlmon", "ltlmon_rl", "grammars"):
            return "/".join(parts[i:])
    return path.name


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """``<package version>+<12 hex digits>``: the version and a hash of the sources that
    affect training (:func:`_sources`) and of the versions of :data:`LIBRARIES`."""
    digest = hashlib.sha256()
    for path in _sources():
        digest.update(_relative(path).encode() + b"\0" + path.read_bytes() + b"\0")
    for name in LIBRARIES:
        try:
            version = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            version = "-"
        digest.update(f"{name}=={version}\0".encode())
    return f"{ltlmon.__version__}+{digest.hexdigest()[:12]}"



#: what :func:`provenance` adds to ``config.json`` and ``eval.json``
KEYS = ("code_version", "git_commit", "git_dirty")


def _git(*args: str) -> str | None:
    try:
        done = subprocess.run(["git", "-C", str(_PACKAGE_ROOT), *args], capture_output=True, text=True, timeout=10,
                              check=False)
    except (OSError, subprocess.SubprocessError):     # no git, or it hangs
        return None
    return done.stdout if done.returncode == 0 else None


@functools.lru_cache(maxsize=1)
def git_state() -> tuple[str | None, bool | None]:
    """``(commit, dirty)`` of the git checkout this ``ltlmon_rl`` runs from: the commit's full
    hash and whether tracked files differ from it (untracked ones do not count); ``(None,
    None)`` outside a checkout (an installed wheel) or without a working ``git``."""
    if not (_PACKAGE_ROOT / ".git").exists():       # a folder, or a file in a git worktree
        return None, None
    commit = _git("rev-parse", "HEAD")
    if commit is None:
        return None, None
    status = _git("status", "--porcelain", "--untracked-files=no")
    return commit.strip(), (None if status is None else bool(status.strip()))


def provenance() -> dict[str, Any]:
    """``{"code_version": ..., "git_commit": ..., "git_dirty": ...}`` for this process's code."""
    commit, dirty = git_state()
    return {"code_version": code_version(), "git_commit": commit, "git_dirty": dirty}
