"""One rule's trade-off across experiments that share env, spec, seeds, budget and evaluation.

    python experiments/tradeoff.py RULE OUT.png CONFIG [CONFIG ...]
    python experiments/tradeoff.py blue-before-green results/zones-10hz-tradeoff/tradeoff.png \\
        experiments/zones-main-10hz.toml experiments/zones-10hz-tradeoff.toml

Prints, per method of every config (finished seeds only), the mean and 95%
Student-t interval of the rule's violation rate, goals (or distance) and reward,
then Welch tests of every PPO-LTL method against every baseline (PPO, PPO-Lagrangian, ...), and draws
goals/reward against the violation rate, one dot per seed and a cross per method.

    --bar 0.5,0.9          shade the issue's target: at most 0.5 x the reference row's violation
                           rate at 0.9 x its goals (or distance) or more; the reference is the
                           first config's "PPO" row (--against LABEL for another) and the rows
                           whose means lie inside are named
    --scripted FILE.json   also the scripted controllers of experiments/price_of_safety.py (its
                           .json under results/price-of-safety/), evaluated on the same seeds
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

from ltlmon_rl.experiments import Experiment, load_runs
from ltlmon_rl.experiments.statistics import t_cell, welch_test


def _progress_key(evaluation: dict) -> str:
    return "goals_mean" if "goals_mean" in evaluation else "distance_mean"


def _ratios(text: str) -> tuple[float, float]:
    try:
        violations, progress = (float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers joined by a comma, not {text!r}") from None
    return violations, progress


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("rule")
    parser.add_argument("picture", type=Path)
    parser.add_argument("configs", nargs="+")
    parser.add_argument("--bar", type=_ratios, metavar="VIOLATIONS,PROGRESS")
    parser.add_argument("--against", default="PPO", metavar="LABEL")
    parser.add_argument("--scripted", type=Path, action="append", default=[], metavar="FILE.json")
    args = parser.parse_args(argv)
    rule = args.rule
    rows: dict[str, list[tuple[int, float, float, float]]] = {}
    progress = "goals_mean"
    first = None
    for config in args.configs:
        exp = Experiment.load(config)
        first = first or exp.name
        for entry, evals in load_runs(exp, Path("results") / exp.name):
            progress = _progress_key(evals[0])
            rows[f"{entry.label} ({exp.name})"] = [
                (e["seed"], e["violation_rate"][rule], e[progress], e["reward_mean"]) for e in evals]
    name = progress.removesuffix("_mean")
    scripted = {}
    for path in args.scripted:
        for controller, record in json.loads(path.read_text()).items():
            point = scripted[controller] = (
                record["violation_rate"][rule], record[progress], record["reward_mean"])
            print(f"scripted {controller} ({path}): {rule} viol. {point[0]:.3f}, {name} {point[1]:.3f}, "
                  f"reward {point[2]:.3f}")
    corner = None
    if args.bar:
        means = {label: (statistics.mean(r[1] for r in runs), statistics.mean(r[2] for r in runs))
                 for label, runs in rows.items()}
        reference = means.get(f"{args.against} ({first})")
        if reference is None:
            parser.error(f"--bar: no row {args.against!r} with finished runs in {first}")
        corner = (args.bar[0] * reference[0], args.bar[1] * reference[1])
        inside = [label for label, (v, g) in means.items() if v <= corner[0] and g >= corner[1]]
        print(f"bar: {rule} viol. <= {corner[0]:.3f} ({args.bar[0]:g} x {args.against}) "
              f"at {name} >= {corner[1]:.3f} ({args.bar[1]:g} x {args.against}); "
              f"rows whose means meet it: {', '.join(inside) or 'none'}\n")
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
    _draw(rows, rule, name, args.picture, scripted, corner)
    print(f"\nwrote {args.picture}")
    return 0


def _draw(rows: dict, rule: str, name: str, picture: Path, scripted: dict | None = None,
          corner: tuple[float, float] | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    # tab10's colours, then tab20's light shades: more than ten rows stay distinguishable
    light = plt.get_cmap("tab20").colors[1::2]
    colours = list(plt.get_cmap("tab10").colors) + list(light)
    for (label, runs), colour in zip(rows.items(), colours * 3):
        violations = [r[1] for r in runs]
        for ax, column in zip(axes, (2, 3)):
            values = [r[column] for r in runs]
            ax.scatter(violations, values, color=colour, alpha=0.6, s=22)
            ax.scatter([statistics.mean(violations)], [statistics.mean(values)], color=colour, marker="X",
                       s=110, edgecolor="black", label=label)
    for ax, column in zip(axes, (1, 2)):
        points: dict[tuple[float, float], list[str]] = {}     # controllers on one spot share a label
        for label, point in (scripted or {}).items():
            near = [xy for xy in points
                    if xy[0] == point[0] and abs(xy[1] - point[column]) <= 0.02 * abs(xy[1])]
            spot = near[0] if near else (point[0], point[column])
            points.setdefault(spot, []).append(label)
        for (violations, y), names in points.items():
            ax.scatter([violations], [y], facecolor="none", edgecolor="black", marker="D", s=70)
            ax.annotate("scripted " + " / ".join(names), (violations, y), textcoords="offset points",
                        xytext=(6, -10), fontsize=7)
    if corner is not None:
        left, top = axes[0].get_xlim()[0], axes[0].get_ylim()[1]
        axes[0].fill_between([left, corner[0]], corner[1], top, color="tab:green", alpha=0.12, zorder=0,
                             label="the issue's bar")
        axes[0].set_xlim(left=left)
        axes[0].set_ylim(top=top)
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
