"""One rule's trade-off across experiments that share env, spec, seeds, budget and evaluation.

    python experiments/tradeoff.py RULE OUT.png CONFIG [CONFIG ...]
    python experiments/tradeoff.py blue-before-green results/zones-10hz-tradeoff/tradeoff.png \\
        experiments/zones-main-10hz.toml experiments/zones-10hz-tradeoff.toml

Prints, per method of every config (finished seeds only), the mean and 95%
Student-t interval of the rule's violation rate, goals (or distance) and reward,
then Welch tests of every PPO-LTL method against every baseline (PPO, PPO-Lagrangian, ...), and draws
goals/reward against the violation rate, one dot per seed and a cross per method.
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

from ltlmon_rl.experiments import Experiment, load_runs
from ltlmon_rl.statistics import t_cell, welch_test


def _progress_key(evaluation: dict) -> str:
    return "goals_mean" if "goals_mean" in evaluation else "distance_mean"


def main(argv: list[str]) -> int:
    rule, picture, configs = argv[0], Path(argv[1]), argv[2:]
    rows: dict[str, list[tuple[int, float, float, float]]] = {}
    progress = "goals_mean"
    for config in configs:
        exp = Experiment.load(config)
        for entry, evals in load_runs(exp, Path("results") / exp.name):
            progress = _progress_key(evals[0])
            rows[f"{entry.label} ({exp.name})"] = [
                (e["seed"], e["violation_rate"][rule], e[progress], e["reward_mean"]) for e in evals]
    name = progress.removesuffix("_mean")
    print(f"| method | seeds | {rule} viol. | {name} | reward |\n|---|---|---|---|---|")
    for label, runs in rows.items():
        seeds = ",".join(str(r[0]) for r in runs)
        print(f"| {label} | {seeds} | " + " | ".join(t_cell([r[i] for r in runs]) for i in (1, 2, 3)) + " |")
    print(f"\nWelch tests (two-sided) | vs | {rule} viol. | {name} | reward |\n|---|---|---|---|---|")
    for label, runs in rows.items():
        if not label.startswith("PPO-LTL"):
            continue
        for other, baseline in rows.items():
            if other.startswith("PPO-LTL") or len(runs) < 2 or len(baseline) < 2:
                continue
            cells = []
            for i in (1, 2, 3):
                a, b = [r[i] for r in runs], [r[i] for r in baseline]
                cells.append(f"{statistics.mean(a):.3f} vs {statistics.mean(b):.3f} (p = {welch_test(a, b)[1]:.2g})")
            print(f"| {label} | {other} | " + " | ".join(cells) + " |")
    _draw(rows, rule, name, picture)
    print(f"\nwrote {picture}")
    return 0


def _draw(rows: dict, rule: str, name: str, picture: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for (label, runs), colour in zip(rows.items(), colours * 3):
        violations = [r[1] for r in runs]
        for ax, column in zip(axes, (2, 3)):
            values = [r[column] for r in runs]
            ax.scatter(violations, values, color=colour, alpha=0.6, s=22)
            ax.scatter([statistics.mean(violations)], [statistics.mean(values)], color=colour, marker="X",
                       s=110, edgecolor="black", label=label)
    for ax, ylabel in zip(axes, (f"{name} per episode", "reward per episode")):
        ax.set_xlabel(f"{rule}: violation rate (evaluation)")
        ax.set_ylabel(ylabel)
    axes[0].legend(fontsize=7)
    fig.suptitle("one dot per seed, a cross per method")
    fig.tight_layout()
    picture.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(picture, dpi=110)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
