"""The run cache: a finished run is reused wherever the same run is asked for again.

A run's key (:func:`ltlmon_rl.sweep.keys.run_key`) is a hash of everything that decides its
``eval.json``: the :class:`~ltlmon_rl.runs.config.RunConfig` (env, method, budget,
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

A hit is reused only if it verifies: its ``eval.json`` carries the digest of its
per-episode records, they match it, and its summary is what they give
(:func:`ltlmon_rl.runs.evaluation.read_evaluation`), and its ``model.zip`` is a readable,
complete save.  A hit that does not is reported (:meth:`RunCache.find`'s
``refused``) and passed over, and the run is trained.  A damaged ``eval.json``
under the root (not JSON, not an object, truncated) blocks nothing: the scan
leaves it out and says so once (:meth:`RunCache.notes`).

The copy is crash-safe: everything but the evaluation is copied first, and the
copy's ``eval.json`` is written last, atomically, so that a copy cut off halfway
counts as unfinished (and is copied again, or trained, by the next sweep).
"""

from __future__ import annotations

import shutil
from pathlib import Path

from ..runs.atomic import PARTIAL, DamagedFile, read_json
from ..runs.evaluation import UnverifiedResult, read_evaluation, save_evaluation
from ..runs.model_io import IncompleteSave, check_saved
from .job import STATUS


class RunCache:
    """The finished runs with a key under ``root`` (``<root>/*/runs/*/eval.json``), scanned
    on first use."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self._runs: dict[str, list[Path]] | None = None
        self._notes: list[str] = []

    def _scan(self) -> dict[str, list[Path]]:
        runs: dict[str, list[Path]] = {}
        for path in sorted(self.root.glob("*/runs/*/eval.json")):
            try:
                data = read_json(path, "the evaluation")
            except FileNotFoundError:
                continue         # removed since the glob
            except DamagedFile as error:
                self._notes.append(f"run cache: leaving out {error}")
                continue
            if not isinstance(data, dict):
                self._notes.append(f"run cache: leaving out {path}: expected a JSON object, not "
                                   f"{type(data).__name__}")
                continue
            key = data.get("run_key")
            if isinstance(key, str) and key and (path.parent / "model.zip").exists():
                runs.setdefault(key, []).append(path.parent)
        return runs

    def notes(self) -> list[str]:
        """What the scan left out and why (each once: the list empties)."""
        notes, self._notes = self._notes, []
        return notes

    def find(self, key: str, exclude: Path | None = None, refused: list[str] | None = None) -> Path | None:
        """A finished run directory with ``key`` (other than ``exclude``) that verifies
        (:func:`verify`), or None; each one with the key that does not is added to
        ``refused`` as ``"<directory>: <why>"``."""
        if self._runs is None:
            self._runs = self._scan()
        for found in self._runs.get(key, []):
            if exclude is not None and found.resolve() == exclude.resolve():
                continue
            why = verify(found, key)
            if why is None:
                return found
            if refused is not None:
                refused.append(why)
        return None


def verify(directory: Path, key: str) -> str | None:
    """Why the finished run ``directory`` cannot be reused under ``key`` (one line naming the
    file and key), or None when it can: see the module docstring."""
    try:
        result = read_evaluation(directory / "eval.json", ("run_key", "train_steps"), require_digest=True)
    except FileNotFoundError:
        return f"{directory / 'eval.json'}: gone"
    except (DamagedFile, UnverifiedResult) as error:
        return str(error)
    if result["run_key"] != key:
        return f"{directory / 'eval.json'}: run_key is {result['run_key']!r}, not {key!r}"
    try:
        steps = check_saved(directory / "model.zip")
    except (IncompleteSave, FileNotFoundError) as error:
        return str(error)
    if steps < result["train_steps"]:
        return (f"{directory / 'model.zip'}: saved at {steps} steps, its eval.json says "
                f"{result['train_steps']}")
    return None

#: never copied from a cached run: its lock and sweep state belong to the source, a
#: temporary file is a writer's; the evaluation is written last, by :func:`reuse`
_NOT_COPIED = shutil.ignore_patterns(".lock", STATUS + "*", f"*{PARTIAL}*", "eval.json", "eval.csv")


def reuse(source: Path, directory: Path, key: str) -> None:
    """Copy the finished run ``source`` into ``directory`` and record where it came from
    in the copy's ``eval.json`` (``cached_from``; ``run`` names the new directory), which is
    written last: the copy counts as finished only once it is complete."""
    result = read_evaluation(source / "eval.json", ("run_key",), require_digest=True)
    (directory / "eval.json").unlink(missing_ok=True)      # an earlier, damaged one: unfinished until the end
    shutil.copytree(source, directory, dirs_exist_ok=True, ignore=_NOT_COPIED)
    result["run"] = str(directory)
    result["cached_from"] = {"run": str(source), "run_key": key}
    save_evaluation(directory, result)
