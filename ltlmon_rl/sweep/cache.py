"""The run cache: a finished run is reused wherever the same run is asked for again.

A run's key (:func:`ltlmon_rl.sweep.keys.run_key`) is a hash of everything that decides its
``eval.json``: the :class:`~ltlmon_rl.training.RunConfig` (env, method, budget,
seed, overrides: algo, limits, drop, shield, observe_automaton, n_envs, vec_env,
normalize), the *contents* of its spec file, its effective settings (the preset's contents with
the overrides applied), the number of evaluation episodes, the run it continues
(``continue_from``), and the code version (:func:`ltlmon_rl.sweep.keys.code_version`: the
package version, a hash of the sources that train and evaluate, and the versions
of the libraries they call).  Paths are not in the key: the same spec file under
another name is the same run.

There is no index file to keep in step: a worker writes the key into the run's
``eval.json`` (``run_key``), and :class:`RunCache` scans
``<root>/*/runs/*/eval.json`` once per sweep, ``root`` being the results folder
that holds the experiments' folders.  A hit is copied into the new run
directory, with ``cached_from`` (the source directory and key) in its
``eval.json``.  Runs finished before keys existed have none and are not reused.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from ..evaluation import save_evaluation
from .job import STATUS


class RunCache:
    """The finished runs with a key under ``root`` (``<root>/*/runs/*/eval.json``), scanned
    on first use."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self._runs: dict[str, Path] | None = None

    def _scan(self) -> dict[str, Path]:
        runs: dict[str, Path] = {}
        for path in sorted(self.root.glob("*/runs/*/eval.json")):
            try:
                key = json.loads(path.read_text()).get("run_key")
            except (OSError, json.JSONDecodeError):
                continue         # being written, or not ours
            if key and (path.parent / "model.zip").exists():
                runs.setdefault(key, path.parent)
        return runs

    def find(self, key: str, exclude: Path | None = None) -> Path | None:
        """A finished run directory with ``key`` (other than ``exclude``), or None."""
        if self._runs is None:
            self._runs = self._scan()
        found = self._runs.get(key)
        if found is not None and exclude is not None and found.resolve() == exclude.resolve():
            return None
        return found

#: never copied from a cached run: its lock and sweep state belong to the source
_NOT_COPIED = shutil.ignore_patterns(".lock", STATUS + "*")


def reuse(source: Path, directory: Path, key: str) -> None:
    """Copy the finished run ``source`` into ``directory`` and record where it came from
    in the copy's ``eval.json`` (``cached_from``; ``run`` names the new directory)."""
    shutil.copytree(source, directory, dirs_exist_ok=True, ignore=_NOT_COPIED)
    result = json.loads((directory / "eval.json").read_text())
    result["run"] = str(directory)
    result["cached_from"] = {"run": str(source), "run_key": key}
    save_evaluation(directory, result)
