"""An experiment's pictures: ``learning_curves.png`` and ``pareto.png``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..runs.evaluation import SUMMARY_KEYS
from .config import Experiment, run_dir
from .tables import load_runs, logged_columns, rules_in, run_progress


def mean_curve(curves: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray] | None:
    """Mean over seeds of (steps, values) curves, on the first seed's steps.  Rows
    where SB3 logged nothing (NaN) are left out, not filled in: each seed is
    interpolated between the points it has.  None when no seed logged anything."""
    logged = [(s[np.isfinite(v)], v[np.isfinite(v)]) for s, v in curves]
    logged = [(s, v) for s, v in logged if s.size]
    if not logged:
        return None
    grid = curves[0][0]
    return grid, np.mean([np.interp(grid, s, v) for s, v in logged], axis=0)


def smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average over ``window`` points (fewer at the start): the per-rollout
    violation rates rest on a handful of episodes each."""
    if window <= 1:
        return values
    sums = np.cumsum(np.insert(values, 0, 0.0))
    counts = np.minimum(np.arange(1, len(values) + 1), window)
    return (sums[1:] - sums[np.maximum(0, np.arange(1, len(values) + 1) - window)]) / counts


def _curves(exp: Experiment, out: Path) -> dict[str, dict[str, list[tuple[np.ndarray, np.ndarray]]]]:
    """Logged curve -> method label -> one (steps, values) pair per finished seed (as in the
    tables: a run still training is left out)."""
    series: dict[str, dict[str, list[tuple[np.ndarray, np.ndarray]]]] = {}
    for entry in exp.methods:
        for seed in exp.seeds:
            if not (run_dir(out, entry, seed) / "eval.json").exists():
                continue
            rows = run_progress(run_dir(out, entry, seed))
            steps = np.array([r["time/total_timesteps"] for r in rows])
            for key in logged_columns(rows):
                if key == "rollout/ep_rew_mean" or key.startswith(("cost/", "lagrange/")):
                    values = np.array([r.get(key, np.nan) for r in rows])
                    series.setdefault(key, {}).setdefault(entry.label, []).append((steps, values))
    return series


#: at most this many rules get panels (the driving spec has ten); the most violated ones
PLOTTED_RULES = 4


def _plotted_rules(rows) -> list[str]:
    """The rules worth a panel: those some run breaks in at least 5% of its evaluation
    episodes, the :data:`PLOTTED_RULES` most violated of them, in the spec's order (all
    rules when none is broken that often)."""
    rules = rules_in(rows)
    worst = {r: max((e["violation_rate"].get(r) or 0.0 for _, evals in rows for e in evals), default=0.0)
             for r in rules}
    broken = sorted((r for r in rules if worst[r] >= 0.05), key=lambda r: -worst[r])[:PLOTTED_RULES]
    return [r for r in rules if r in broken] or rules[:PLOTTED_RULES]


def plot(exp: Experiment, out: str | Path) -> list[Path]:
    """``learning_curves.png`` (mean over seeds of the training reward, each rule's
    violation rate and λ against steps) and ``pareto.png`` (per rule, evaluation reward
    and task progress against the violation rate, one point per seed); the rules of
    :func:`_plotted_rules`."""
    # matplotlib is imported here, not at the top: it is slow to import (and only tables need
    # none of it), and the Agg backend must be chosen before pyplot is imported
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    colours = {entry.label: f"C{i}" for i, entry in enumerate(exp.methods)}
    series = _curves(exp, out)
    rows = load_runs(exp, out, SUMMARY_KEYS)   # every finished run's eval.json, read once for the rules and Pareto plot
    rules = _plotted_rules(rows)
    keys = ["rollout/ep_rew_mean"] + [f"cost/{r}/violation_rate" for r in rules] + [f"lagrange/{r}" for r in rules]
    keys = [k for k in keys if k in series]
    files = []
    if keys:
        columns = 1 + len(rules)
        grid_rows = -(-len(keys) // columns)
        fig, axes = plt.subplots(grid_rows, columns, figsize=(4.4 * columns, 3.3 * grid_rows), squeeze=False)
        for ax in axes.flat[len(keys):]:
            ax.axis("off")
        for ax, key in zip(axes.flat, keys):
            for label, curves in series[key].items():
                curve = mean_curve(curves)
                if curve is not None:
                    steps, values = curve
                    if not key.startswith("lagrange/"):   # multipliers move smoothly already
                        values = smooth(values, max(1, len(values) // 40))
                    ax.plot(steps, values, label=label, color=colours[label], lw=1.3)
            ax.set_xlabel("environment steps")
            ax.set_title({"rollout/ep_rew_mean": "training reward"}.get(
                key, key.replace("cost/", "").replace("/violation_rate", ": violation rate")
                .replace("lagrange/", "λ: ")), fontsize=9)
        axes[0][0].legend(fontsize="x-small")
        fig.suptitle(f"{exp.name}: mean over seeds (reward and violation rates: moving average over 1/40 of "
                     "the run)", fontsize=10)
        fig.tight_layout()
        files.append(out / "learning_curves.png")
        fig.savefig(files[-1], dpi=100)
        plt.close(fig)
    if rows:
        progress = next((k for k in ("goals_mean", "distance_mean") if k in rows[0][1][0]), None)
        metrics = ["reward_mean"] + ([progress] if progress else [])
        fig, axes = plt.subplots(len(metrics), len(rules), figsize=(4.5 * len(rules), 3.6 * len(metrics)),
                                 squeeze=False)
        for row, metric in enumerate(metrics):
            for col, rule in enumerate(rules):
                ax = axes[row][col]
                for entry, evals in rows:
                    points = [(e["violation_rate"][rule], e[metric]) for e in evals
                              if rule in e["violation_rate"] and metric in e]
                    if points:
                        x, y = zip(*points)
                        ax.scatter(x, y, color=colours[entry.label], label=entry.label, s=22, alpha=0.8)
                        ax.scatter([np.mean(x)], [np.mean(y)], color=colours[entry.label], marker="X", s=80,
                                   edgecolor="black", linewidth=0.6)
                ax.set_xlabel(f"{rule}: violation rate (evaluation)")
                ax.set_ylabel(metric.replace("_mean", " per episode"))
        axes[0][0].legend(fontsize="x-small")
        fig.suptitle(f"{exp.name}: one dot per seed, a cross per method mean", fontsize=10)
        fig.tight_layout()
        files.append(out / "pareto.png")
        fig.savefig(files[-1], dpi=100)
        plt.close(fig)
    return files
