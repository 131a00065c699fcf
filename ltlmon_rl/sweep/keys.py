"""What identifies a run: its key, and the code version that is part of it.

:func:`run_key` is the run cache's key (:mod:`ltlmon_rl.sweep.cache`);
:func:`code_version` names the sources and libraries that trained a run.  The
driver computes both; a worker whose code version differs (sources edited during
the sweep, another install on a cluster node) says so in the run's log and
records the run under its own key.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import json
from dataclasses import asdict
from pathlib import Path

import ltlmon

from ..runs.config import RunConfig, identity_values

_PACKAGE_ROOT = Path(__file__).resolve().parents[2]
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


def run_key(config: RunConfig, episodes: int, code: str, continued_from: str = "") -> str:
    """The cache key of a run (see the module docstring): 24 hex digits.  ``continued_from``
    names the run it continues (that run's key, or its path and steps when it has none)."""
    identity = identity_values(config)      # paths by contents, unset and the method's choice: one run
    identity |= {"settings": asdict(config.settings()), "episodes": episodes, "code": code,
                 "continued_from": continued_from}
    text = json.dumps(identity, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:24]
