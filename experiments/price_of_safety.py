"""The price of safety: scripted controllers that ignore or keep the rules, on the
environments and evaluation seeds of the main tables.

    python experiments/price_of_safety.py zones-blocked --spec specs/zones-safety.toml --episodes 50
    python experiments/price_of_safety.py highway-speed --episodes 50
    python experiments/price_of_safety.py zones-blocked-10hz --spec specs/zones-safety.toml --episodes 50 \
        --paired avoiding,never-blue      # what the rule's memory is worth, episode by episode

Each controller plays ``--episodes`` episodes from ``reset(seed=10000 + i)`` (the
seeds ``ltlmon-rl eval`` uses) through the same cost wrapper and spec as the
learners; the table (reward, task progress, per-rule violation rate with 95%
bootstrap intervals over episodes) goes to stdout and to
``results/price-of-safety/<env>-<spec>.md`` with the per-episode records in ``.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from ltlmon_rl.runs.evaluation import run_episodes, summarise
from ltlmon_rl.registry import default_spec, resolve_spec
from ltlmon_rl.experiments.statistics import bootstrap_cell, bootstrap_ci
from ltlmon_rl.runs.config import RunConfig
from ltlmon_rl.runs.build import make_env, rules_of


def controllers_for(env: str) -> dict:
    if env.startswith("zones"):
        from ltlmon_rl.envs.zones_controllers import CONTROLLERS
    else:
        from ltlmon_rl.envs.driving_controllers import CONTROLLERS
    return CONTROLLERS


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("env")
    parser.add_argument("--spec", default="", help="spec file (default: the env's)")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--seed", type=int, default=10_000)
    parser.add_argument("--out", default="results/price-of-safety")
    parser.add_argument("--paired", metavar="A,B", action="append", default=[],
                        help="also the per-episode reward difference A - B of two controllers on the same "
                             "episodes, with its 95%% bootstrap interval (repeatable)")
    args = parser.parse_args(argv)
    pairs = [tuple(p.split(",")) for p in args.paired]
    known = controllers_for(args.env)
    for pair in pairs:
        if len(pair) != 2 or not set(pair) <= set(known):
            parser.error(f"--paired expects two of {', '.join(known)} joined by a comma, "
                         f"not {','.join(pair)!r}")
    config = RunConfig(args.env, "ppo", args.spec, seed=args.seed)
    rules = [r.name for r in rules_of(config)]
    progress = "goals" if args.env.startswith("zones") else "distance"
    header = ["controller", "reward", progress] + [f"{r} viol." for r in rules]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    records = {}
    for name, cls in known.items():
        env = make_env(config, evaluation=True)
        start = time.perf_counter()
        episodes = run_episodes(env, cls(), rules, args.episodes, args.seed)
        seconds = time.perf_counter() - start
        env.close()
        summary = summarise(episodes, rules, args.env)
        records[name] = {"description": cls.description, "seconds": seconds, **summary}
        task = [e["goals"] for e in episodes] if progress == "goals" else [e["metrics"].get("distance", np.nan) for e in episodes]
        cells = [f"{name} ({cls.description})", bootstrap_cell([e["reward"] for e in episodes]),
                 bootstrap_cell(task)]
        cells += [bootstrap_cell([float(e["violated"][r]) for e in episodes]) for r in rules]
        lines.append("| " + " | ".join(cells) + " |")
        print(lines[-1], f"({seconds:.0f} s)", flush=True)
    paired = []
    for a, b in pairs:
        diff = np.array([x["reward"] - y["reward"]
                         for x, y in zip(records[a]["per_episode"], records[b]["per_episode"])])
        low, high = bootstrap_ci(diff)
        paired.append(f"- reward {a} - {b}, paired by episode: {diff.mean():.3f} [{low:.3f}, {high:.3f}], "
                      f"{int(np.count_nonzero(diff))} of {diff.size} episodes differ")
    command = "python experiments/price_of_safety.py " + " ".join(sys.argv[1:] if argv is None else argv)
    text = (f"# Price of safety on {args.env}\n\n{args.episodes} episodes per controller, seeds "
            f"{args.seed}..{args.seed + args.episodes - 1}; mean [95% bootstrap interval over episodes].\n"
            f"Command: `{command}`\n\n" + "\n".join(lines) + "\n"
            + ("\n" + "\n".join(paired) + "\n" if paired else ""))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = f"{args.env}-{resolve_spec(args.spec or default_spec(args.env)).stem}"
    (out / f"{stem}.md").write_text(text)
    (out / f"{stem}.json").write_text(json.dumps(records, indent=1) + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
