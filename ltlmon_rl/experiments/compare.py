"""Welch tests between rows of any result folders: ``ltlmon-rl compare``.

An experiment's ``tests.json`` tests the rows of one table against each other.
A control trained later, in another experiment with the same setup (a driving
ablation against driving-main's PPO row, say), is compared here instead::

    ltlmon-rl compare "results/driving-main-ablation/No automaton state" \\
        results/driving-main/PPO results/driving-main/PPO-Lagrangian-dual0.5

A row is ``<results folder>/<label>``: the ``eval.json`` of every finished seed
``<results folder>/runs/<label>-s<seed>``.  The first row is tested against
each of the others on every metric both have (reward, task progress, each
measured rule's violation rate).  Rows evaluated on another environment, or on
other evaluation episodes, are refused: their means would not measure the same
thing.  Budgets may differ (a longer run against a shorter one); the header
shows each row's.  A seed whose ``eval.json`` is damaged, lacks a key the tests
read, or does not verify (:func:`ltlmon_rl.runs.evaluation.read_evaluation`) is refused
with one line naming the file and key, rather than dropped from a mean.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..runs.evaluation import read_evaluation
from .statistics import t_cell, welch_test

__all__ = ["Row", "compare_rows", "format_comparison", "load_row", "tests_json", "welch_pair"]

#: the task-progress metrics reported next to the violations, when the runs have them, and their column names
PROGRESS = {"goals_mean": "goals", "collision_rate": "collision rate", "distance_mean": "distance (m)",
            "route_completion_mean": "route completion", "mean_speed_mean": "speed (m/s)",
            "mean_lane_deviation_mean": "lane deviation (m)", "collisions_mean": "collisions"}


#: what a row's every ``eval.json`` must hold
ROW_KEYS = ("env", "seed", "train_steps", "episodes", "reward_mean", "violation_rate")


def _values(evals: Sequence[dict], key: str, rule: str | None) -> list[float]:
    if rule is None:
        return [e[key] for e in evals if key in e]
    return [e[key][rule] for e in evals if rule in e.get(key, {})]


def welch_pair(evals: Sequence[dict], base_evals: Sequence[dict], rules: Sequence[str],
               metrics: Sequence[str]) -> dict[str, dict]:
    """Welch's test over seeds of two rows of ``eval.json`` records, on each rule's violation
    rate (key ``"<rule> viol."``) and each metric: the two means, their ratio, the p-value.
    Keys that either row lacks are left out."""
    tests = {}
    keys = [("violation_rate", r) for r in rules] + [(m, None) for m in metrics]
    for key, rule in keys:
        a, b = _values(evals, key, rule), _values(base_evals, key, rule)
        if not a or not b:
            continue
        _, p = welch_test(a, b)
        mean_a, mean_b = float(np.mean(a)), float(np.mean(b))
        tests[f"{rule} viol." if rule else key] = {
            "mean": mean_a, "baseline_mean": mean_b, "p": p,
            "ratio": mean_a / mean_b if mean_b else (1.0 if mean_a == 0 else float("inf"))}
    return tests


@dataclass
class Row:
    """One method's finished seeds in a results folder."""

    folder: Path
    label: str
    evals: list[dict]

    @property
    def name(self) -> str:
        return f"{self.folder}/{self.label}"

    def setup(self) -> str:
        steps = sorted({e["train_steps"] for e in self.evals})
        seeds = sorted(e["seed"] for e in self.evals)
        episodes = sorted({e["episodes"] for e in self.evals})
        return (f"{self.name}: env {'/'.join(self.envs())}, seeds {seeds}, {'/'.join(map(str, steps))} "
                f"training steps, {'/'.join(map(str, episodes))} evaluation episodes")

    def envs(self) -> list[str]:
        return sorted({e["env"] for e in self.evals})


def load_row(path: str | Path) -> Row:
    """The row ``<results folder>/<label>``: the ``eval.json`` of each finished seed, in seed order."""
    path = Path(path)
    folder, label = path.parent, path.name
    if not (folder / "runs").is_dir():
        raise ValueError(f"{path}: {folder} is not a results folder (it has no runs/)")
    pattern = re.compile(re.escape(label) + r"-s(\d+)")
    found = sorted((int(m.group(1)), d) for d in (folder / "runs").iterdir()
                   if (m := pattern.fullmatch(d.name)) and (d / "eval.json").is_file())
    if not found:
        raise ValueError(f"{path}: no finished run of {label!r} in {folder} "
                         f"(no runs/{label}-s<seed>/eval.json)")
    return Row(folder, label, [read_evaluation(d / "eval.json", ROW_KEYS) for _, d in found])


def _episode_seeds(row: Row) -> list[int] | None:
    seeds = {tuple(r["seed"] for r in e["per_episode"]) for e in row.evals if "per_episode" in e}
    return list(seeds.pop()) if len(seeds) == 1 else None


def _check_comparable(row: Row, base: Row) -> None:
    if len(set(row.envs()) | set(base.envs())) > 1:
        raise ValueError(f"{base.name}: evaluated on {'/'.join(base.envs())}, {row.name} on "
                         f"{'/'.join(row.envs())}: not comparable")
    mine, theirs = _episode_seeds(row), _episode_seeds(base)
    if mine is not None and theirs is not None and mine != theirs:
        raise ValueError(f"{base.name}: evaluated on episode seeds {theirs[0]}..{theirs[-1]} "
                         f"({len(theirs)}), {row.name} on {mine[0]}..{mine[-1]} ({len(mine)}): "
                         "not comparable")


def _rules_of(row: Row) -> list[str]:
    return list(dict.fromkeys(r for e in row.evals for r in e["violation_rate"]))


def compare_rows(row: Row, baselines: Sequence[Row]) -> list[dict]:
    """``row`` against each baseline (see :func:`welch_pair`), on the rules and metrics both measured."""
    tests = []
    for base in baselines:
        _check_comparable(row, base)
        measured = set(_rules_of(base))
        rules = [r for r in _rules_of(row) if r in measured]
        metrics = ["reward_mean"] + [k for k in PROGRESS if k in row.evals[0] and k in base.evals[0]]
        pair = welch_pair(row.evals, base.evals, rules, metrics)
        tests.append({"method": row.name, "baseline": base.name} | pair)
    return tests


def _finite_or_null(value):
    """``value`` with NaN and infinities as ``None``: a p-value needs two seeds per row, a
    ratio a non-zero baseline mean."""
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite_or_null(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite_or_null(v) for v in value]
    return value


def tests_json(tests: Sequence[dict]) -> str:
    """The tests as strict JSON (the layout of an experiment's ``tests.json``): undefined
    p-values and ratios are ``null``."""
    return json.dumps(_finite_or_null(list(tests)), indent=1, allow_nan=False) + "\n"


def format_comparison(row: Row, baselines: Sequence[Row], tests: Sequence[dict]) -> str:
    """Markdown: each row's setup, then per baseline one line per metric with both means over
    seeds (95% Student-t interval), their ratio and Welch's p-value."""
    lines = ["Rows (mean over seeds of the per-run evaluation means, 95% Student-t interval):", ""]
    lines += [f"- {r.setup()}" for r in [row, *baselines]]
    for base, test in zip(baselines, tests):
        lines += ["", f"{row.name} vs {base.name} (Welch's t-test over seeds, two-sided):", "",
                  f"| metric | {row.label} | {base.label} | ratio | p |", "|---|---|---|---|---|"]
        never = []      # rules neither row ever broke: one line, not a row of zeros each
        for key, cell in test.items():
            if not isinstance(cell, dict):
                continue
            rule = key[:-len(" viol.")] if key.endswith(" viol.") else None
            metric = "violation_rate" if rule else key
            a, b = _values(row.evals, metric, rule), _values(base.evals, metric, rule)
            if rule and not any(a) and not any(b):
                never.append(rule)
                continue
            p = "-" if not np.isfinite(cell["p"]) else f"{cell['p']:.3g}"
            ratio = "-" if not np.isfinite(cell["ratio"]) else f"{cell['ratio']:.2f}"
            lines.append(f"| {PROGRESS.get(key, key.replace('_mean', ''))} | {t_cell(a)} | "
                         f"{t_cell(b)} | {ratio} | {p} |")
        if never:
            lines += ["", f"Never broken by either row: {', '.join(never)}."]
    return "\n".join(lines) + "\n"
