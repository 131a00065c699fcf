"""Does a trained policy use a rule's memory?  Evaluate it twice: once as trained, once
with that rule's monitor state hidden (the policy is shown the monitor's initial state
all episode, whatever the monitor really is in; costs and verdicts still come from the
real monitor).

    python experiments/memory_probe.py CONFIG --rule RULE[,RULE...] --count PROPOSITION
    python experiments/memory_probe.py experiments/zones-memory-10hz.toml --rule blue-before-green \\
        --count blue --by green_start --episodes 50
    python experiments/memory_probe.py experiments/driving-main-ablation.toml --by "" \\
        --rule no-weaving,keep-distance,return-right,smooth-steering --count lane_change \\
        --labels "PPO + automaton state"

For every method of CONFIG whose policy observes the monitors' states, and every seed
whose ``model.zip`` is still on disk (models are not committed), the evaluation episodes
(``reset(seed=10000 + i)``, as ``ltlmon-rl eval``) are played both ways, and kept in the
run's ``probe-memory.json`` (reused while the model and the settings are the same;
``--fresh`` plays them again).  Printed per method, split by ``--by`` (an episode flag
of the evaluation records: ``green_start``, ``blocked_start``): reward, steps on which
the ``--count`` proposition holds, and the rule's violation rate, each as trained /
hidden, means over seeds.  A policy that uses
the memory on zones-memory-10hz goes through blue after green: in green starts it
spends more steps in blue, and earns more, when it sees the state than when it is
told that green is still to come.  Equal columns mean the state is ignored (on
driving, where the policies do read the states, hiding them changes everything:
results/driving-main-ablation/memory_probe.md).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ltlmon_rl.runs.evaluation import load_trained, run_episodes
from ltlmon_rl.experiments import Experiment, split_labels
from ltlmon_rl.experiments.probes import cached_probe, trained_runs
from ltlmon_rl.experiments.statistics import paired_test
from ltlmon_rl.runs.config import read_config
from ltlmon_rl.wrappers.wrapper import LTLCostWrapper, layers

#: changes whenever the probe would play an episode differently (its records are cached per run)
VERSION = 1


def probe_run(run: Path, rules: list[str], count: str, episodes: int,
              seed: int = 10_000) -> dict[str, list[dict]]:
    """The evaluation records of ``run``'s policy as trained and with the states of
    ``rules`` hidden; each record gains ``count_steps``, the steps on which ``count`` held."""
    results = {}
    for mode in ("trained", "hidden"):
        _, env, model, normalize = load_trained(run, seed)
        wrapper = next(layer for layer in layers(env) if isinstance(layer, LTLCostWrapper))
        unknown = [rule for rule in rules if rule not in wrapper.rule_names]
        if unknown:
            raise SystemExit(f"memory_probe: {run} has no rule {unknown[0]!r}; "
                             f"its rules: {list(wrapper.rule_names)}")
        # the rules' blocks of the one-hot, which the wrapper appends last to the observation
        total = int(sum(wrapper.monitor_sizes))
        blocks = []
        for rule in rules:
            k = wrapper.rule_names.index(rule)
            start = int(sum(wrapper.monitor_sizes[:k])) - total
            blocks.append((start, start + wrapper.monitor_sizes[k]))
        steps = {"n": 0}

        def act(obs: np.ndarray, env: Any, mode: str = mode) -> Any:
            obs = np.array(obs, dtype=np.float32)
            assert np.array_equal(obs[-total:], wrapper.automaton_onehot()), "the one-hot is not last"
            if mode == "hidden":
                for start, stop in blocks:
                    obs[start:stop or None] = 0.0
                    obs[start] = 1.0                  # the monitor's initial state
            steps["n"] += bool(wrapper.labeler(wrapper.env)[count])
            return model.predict(normalize(obs), deterministic=True)[0]

        records = []
        for episode in range(episodes):             # one at a time, to read the count per episode
            steps["n"] = 0
            record = run_episodes(env, act, list(wrapper.rule_names), 1, seed + episode)[0]
            record["count_steps"] = steps["n"]
            records.append(record)
        env.close()
        results[mode] = records
    return results


def _group(records: list[dict], by: str, inside: bool | None) -> list[dict]:
    """The records whose flag ``by`` is ``inside``; all of them when ``inside`` is None."""
    return [r for r in records if inside is None or bool(r[by]) == inside]


def _mean(records: list[dict], key: Any) -> float:
    return statistics.mean(key(r) for r in records) if records else float("nan")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("config")
    parser.add_argument("--rule", required=True,
                        help="the rule whose monitor state is hidden (several: comma-separated)")
    parser.add_argument("--count", required=True,
                        help="a proposition: the steps on which it holds are counted")
    parser.add_argument("--by", default="green_start",
                        help="the episode flag to split by ('' for no split)")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--out", default="", help="the experiment's output folder (default results/<name>)")
    parser.add_argument("--labels", default="", help="comma-separated method labels (default: every one "
                                                        "whose policy observes the monitors)")
    parser.add_argument("--fresh", action="store_true", help="play every run again, whatever is cached")
    args = parser.parse_args(argv)
    exp = Experiment.load(args.config)
    out = Path(args.out or Path("results") / exp.name)
    wanted = split_labels(args.labels, exp)
    rules = [s for s in args.rule.split(",") if s]
    columns = {"reward": lambda r: r["reward"], f"{args.count} steps": lambda r: r["count_steps"],
               f"{rules[0]} violated": lambda r: float(r["violated"][rules[0]])}
    groups = {f"{args.by}": True, "other starts": False} if args.by else {"all episodes": None}
    header = None
    paired = []       # per method: each seed's mean reward over all episodes, trained and hidden
    for entry in exp.methods:
        runs = trained_runs(out, entry, exp.seeds)
        observes = [read_config(run).observes_automaton() for run in runs]
        if (wanted and entry.label not in wanted) or not runs or not all(observes):
            continue
        settings = {"version": VERSION, "episodes": args.episodes, "rules": rules, "count": args.count}
        per_seed = [cached_probe(run, "memory", settings,
                                 lambda run=run: probe_run(run, rules, args.count, args.episodes),
                                 fresh=args.fresh) for run in runs]
        if header is None:
            if per_seed[0]["trained"][0]["has_collision_label"]:
                columns["collision"] = lambda r: float(r["collision"])
            header = [f"{c}, {g} (trained / hidden)" for g in groups for c in columns]
            print(f"| method | seeds | {' | '.join(header)} |\n|---|---|" + "---|" * len(header))
        cells = []
        for inside in groups.values():
            for key in columns.values():
                trained, hidden = (
                    statistics.mean(_mean(_group(result[mode], args.by, inside), key) for result in per_seed)
                    for mode in ("trained", "hidden"))
                cells.append(f"{trained:.2f} / {hidden:.2f}")
        print(f"| {entry.label} | {len(per_seed)} | {' | '.join(cells)} |")
        paired.append((entry.label, [[_mean(result[mode], columns["reward"]) for result in per_seed]
                                     for mode in ("trained", "hidden")]))
    if paired:
        print("\nReward over all episodes, per seed as trained and hidden (a paired t-test over seeds):\n")
        print("| method | seeds | trained | hidden | hidden / trained | p |\n|---|---|---|---|---|---|")
        for label, (trained, hidden) in paired:
            p = paired_test(trained, hidden)[1]
            ratio = statistics.mean(hidden) / statistics.mean(trained) if statistics.mean(trained) else float("nan")
            print(f"| {label} | {len(trained)} | {' '.join(f'{x:.2f}' for x in trained)} | "
                  f"{' '.join(f'{x:.2f}' for x in hidden)} | {ratio:.2f} | {p:.3g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
