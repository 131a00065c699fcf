"""Violation rates and reward of an experiment's runs split by how episodes started (Zones).

    python experiments/blocked_split.py experiments/zones-main.toml [RULE]
    python experiments/blocked_split.py experiments/zones-memory-10hz.toml --by green_start

Reads each finished run's ``eval.json`` (its per-episode records) and prints, per
method, the mean over seeds of the rule's violation rate and of the reward on the
evaluation episodes with the start flag ``--by`` set (``blocked_start``: the first
goal lay behind a blue zone; ``green_start``: the robot started inside a green
zone) and on the others.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ltlmon_rl.experiments import Experiment, load_runs

FLAGS = {"blocked_start": ("blocked starts", "unblocked"), "green_start": ("green starts", "other starts")}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("config")
    parser.add_argument("rule", nargs="?", default="", help="default: the spec's first rule")
    parser.add_argument("--by", choices=sorted(FLAGS), default="blocked_start")
    parser.add_argument("--out", default="", help="the experiment's result folder (default: results/<name>)")
    args = parser.parse_args(argv)
    exp = Experiment.load(args.config)
    rows = load_runs(exp, args.out or Path("results") / exp.name)
    rule = args.rule or next(iter(rows[0][1][0]["violation_rate"]))
    yes, no = FLAGS[args.by]
    print(f"| method | seeds | {rule} violated, {yes} | {no} | reward, {yes} | {no} |")
    print("|---|---|---|---|---|---|")
    for entry, evals in rows:
        split: dict[bool, dict[str, list[float]]] = {s: {"violated": [], "reward": []} for s in (True, False)}
        for e in evals:
            for flag, values in split.items():
                episodes = [p for p in e["per_episode"] if p.get(args.by, False) == flag]
                values["violated"].append(np.mean([p["violated"][rule] for p in episodes]))
                values["reward"].append(np.mean([p["reward"] for p in episodes]))
        cells = [f"{np.mean(split[s]['violated']):.2f}" for s in (True, False)]
        cells += [f"{np.mean(split[s]['reward']):.2f}" for s in (True, False)]
        print(f"| {entry.label} | {len(evals)} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
