"""Probes of trained runs: a saved policy played several ways on the evaluation episodes
(``experiments/shield_probe.py``, ``experiments/memory_probe.py``), each run's records
cached beside it.

A probe of one run takes minutes (a shielded policy, three ways, 50 episodes), and a
sweep finishes its seeds one by one, so each run's records are kept in
``<run>/probe-<name>.json`` together with what they depend on: the probe's settings
(episodes, modes, rules, the probe's version) and the sha256 of ``model.zip``.  A later
probe reuses them only where both match, so a retrained model or a changed probe is
played again; nothing else is trusted from the file.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from ..runs.atomic import DamagedFile, read_json_object, write_json_atomic
from .config import MethodEntry, run_dir

#: a probe's records: per mode (``"shielded"``, ``"hidden"``, ...), one record per episode
Records = dict[str, list[dict]]


def trained_runs(out: Path, entry: MethodEntry, seeds: Iterable[int]) -> list[Path]:
    """The run folders of ``entry`` under ``out`` whose model and evaluation are on disk
    (models are not committed, so a fresh clone has none)."""
    runs = [run_dir(out, entry, seed) for seed in seeds]
    return [run for run in runs if (run / "model.zip").exists() and (run / "eval.json").exists()]


def model_digest(run: Path) -> str:
    """The sha256 (hex) of ``run``'s ``model.zip``."""
    return hashlib.sha256((run / "model.zip").read_bytes()).hexdigest()


def cached_probe(run: Path, name: str, settings: dict[str, Any], play: Callable[[], Records],
                 fresh: bool = False) -> Records:
    """``play()``'s records for ``run``, read from ``<run>/probe-<name>.json`` when that file
    was written for the same ``settings`` (JSON values) and the same ``model.zip``, else
    played and written there (atomically); ``fresh`` plays them again whatever is cached."""
    path = run / f"probe-{name}.json"
    key = {"settings": settings, "model_sha256": model_digest(run)}
    if path.exists() and not fresh:
        try:
            saved = read_json_object(path)
        except DamagedFile:
            saved = {}
        # (compared as JSON reads it back: a tuple in the settings is a list in the file)
        if saved.get("key") == json.loads(json.dumps(key)) and isinstance(saved.get("records"), dict):
            return saved["records"]
    records = play()
    write_json_atomic(path, {"key": key, "records": records}, indent=None)
    return records
