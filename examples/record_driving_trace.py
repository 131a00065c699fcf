"""Record one highway-env episode's labels as a JSON-lines trace for ``ltlmon check``.

Usage: python examples/record_driving_trace.py [--driver racing|careful|slow|fast]
       [--seed 0] [-o examples/driving-trace.jsonl]

Each line is the list of propositions true after one step (the labels of
``ltlmon_rl.envs.driving``).  Then, for example::

    ltlmon check specs/driving-past.toml examples/driving-trace.jsonl
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ltlmon_rl.envs import driving_controllers
from ltlmon_rl.envs.driving import make_driving_env

DRIVERS = {"racing": driving_controllers.RacingDriver, "careful": driving_controllers.CarefulDriver,
           "slow": driving_controllers.SlowDriver, "fast": driving_controllers.FastDriver}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--driver", choices=sorted(DRIVERS), default="racing")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("-o", "--output", type=Path, default=Path(__file__).with_name("driving-trace.jsonl"))
    args = ap.parse_args()
    env = make_driving_env("highway", seed=args.seed)
    driver = DRIVERS[args.driver]()
    obs, _ = env.reset()
    lines = []
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(driver(obs, env.unwrapped))
        lines.append(json.dumps(sorted(name for name, value in info["labels"].items() if value)))
        done = terminated or truncated
    args.output.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"{len(lines)} steps by the {args.driver} driver (seed {args.seed}) -> {args.output}")


if __name__ == "__main__":
    main()
