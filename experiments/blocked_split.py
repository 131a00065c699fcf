"""Violation rates of an experiment's runs split by blocked and unblocked starts (zones-blocked).

    python experiments/blocked_split.py experiments/zones-main.toml [RULE]

Reads each finished run's ``eval.json`` (its per-episode records) and prints, per
method, the mean over seeds of the rule's violation rate on the evaluation
episodes whose first goal lay behind a blue zone and on the others.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ltlmon_rl.experiments import Experiment, load_runs


def main(argv: list[str]) -> int:
    exp = Experiment.load(argv[0])
    rows = load_runs(exp, Path("results") / exp.name)
    rule = argv[1] if len(argv) > 1 else next(iter(rows[0][1][0]["violation_rate"]))
    print(f"| method | seeds | {rule} violated, blocked starts | unblocked starts |\n|---|---|---|---|")
    for entry, evals in rows:
        split = {True: [], False: []}
        for e in evals:
            for blocked in split:
                episodes = [p for p in e["per_episode"] if p["blocked_start"] == blocked]
                split[blocked].append(np.mean([p["violated"][rule] for p in episodes]))
        print(f"| {entry.label} | {len(evals)} | {np.mean(split[True]):.2f} | {np.mean(split[False]):.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
