"""How far the driving shields must look ahead: reckless scripted drivers behind
the shield and the mask, for each lookahead horizon.

    python experiments/shield_horizon.py --episodes 20

A shield judges an action by its predicted cost over ``horizon`` steps: the action,
then the fallback (SLOWER) for the rest (:mod:`ltlmon_rl.wrappers.shield`).  At highway-env's
1 Hz policy rate one step is one second.  Each row plays ``--episodes`` episodes of a
scripted driver that ignores the rules (``faster``: always FASTER; ``racing``: always
FASTER and overtaking into any gap, 45% collisions unshielded) on the evaluation seeds
(10000...), unshielded and through each shield, and reports the collision rate and the
distance with 95% bootstrap intervals over episodes, the shield's interventions per
episode and the seconds per step.  Output: stdout and
``results/shield-horizon/<env>.md`` (per-episode records in ``.json``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from ltlmon_rl.envs.driving_controllers import CONTROLLERS
from ltlmon_rl.runs.evaluation import run_episodes
from ltlmon_rl.experiments.statistics import bootstrap_cell
from ltlmon_rl.runs.config import RunConfig
from ltlmon_rl.runs.build import make_env, rules_of


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="highway-speed")
    parser.add_argument("--drivers", default="faster,racing")
    parser.add_argument("--horizons", default="1,2,3")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=10_000)
    parser.add_argument("--out", default="results/shield-horizon")
    args = parser.parse_args(argv)
    horizons = [int(h) for h in args.horizons.split(",")]
    setups = [("ppo", None)] + [(m, h) for m in ("ppo-shield", "ppo-mask") for h in horizons]
    header = ["driver", "method", "horizon", "collision rate", "distance (m)", "interventions / episode",
              "seconds / step"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    records = {}
    for driver in args.drivers.split(","):
        for method, horizon in setups:
            config = RunConfig(args.env, method, "", seed=args.seed,
                               shield={"horizon": horizon} if horizon else {})
            rules = [r.name for r in rules_of(config)]
            env = make_env(config, evaluation=True)
            start = time.perf_counter()
            episodes = run_episodes(env, CONTROLLERS[driver](), rules, args.episodes, args.seed)
            seconds = time.perf_counter() - start
            env.close()
            steps = sum(e["length"] for e in episodes)
            records[f"{driver}/{method}/{horizon or '-'}"] = {"seconds": seconds, "episodes": episodes}
            collisions = [float(e["collision"]) for e in episodes]
            cells = [driver, method, str(horizon or "-"), bootstrap_cell(collisions),
                     bootstrap_cell([e["metrics"]["distance"] for e in episodes], 0),
                     f"{np.mean([e['shield_interventions'] for e in episodes]):.1f}",
                     f"{seconds / steps:.3f}"]
            lines.append("| " + " | ".join(cells) + " |")
            print(lines[-1], flush=True)
    command = "python experiments/shield_horizon.py " + " ".join(sys.argv[1:] if argv is None else argv)
    text = (f"# Shield lookahead on {args.env}\n\n{args.episodes} episodes per row, seeds "
            f"{args.seed}..{args.seed + args.episodes - 1}; mean [95% bootstrap interval over episodes].\n"
            f"Command: `{command}`\n\n" + "\n".join(lines) + "\n")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{args.env}.md").write_text(text)
    (out / f"{args.env}.json").write_text(json.dumps(records, indent=1) + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
