"""Does a shielded policy still need its shield, and does the shield need the rules' memory?
Evaluate the policy three ways: behind its shield, as trained and as ``ltlmon-rl eval``
does; with the shield taken away (the policy's own actions are executed; costs and
verdicts from the same monitors); and behind a *memoryless* shield, whose lookahead
restarts the monitors before every predicted step, so that it judges each step by its
labels alone (on Zones: blue vetoed even after green), while the real monitors go on
charging as before.

    python experiments/shield_probe.py CONFIG [--episodes 50] [--labels LABEL,...] [--fresh]
    python experiments/shield_probe.py experiments/zones-main-10hz-shield.toml
    python experiments/shield_probe.py experiments/zones-main-10hz.toml --labels PPO-Shielding

For every method of CONFIG with a shield, and every seed whose ``model.zip`` is still on
disk (models are not committed), the evaluation episodes (``reset(seed=10000 + i)``, as
``ltlmon-rl eval``) are played each way, and kept in the run's ``probe-shield.json``
(reused while the model and the settings are the same; ``--fresh`` plays them again).
Printed per method, as means over seeds (shielded / unshielded / memoryless shield):
reward, goals, each rule's violation rate, and the shield's interventions per episode;
then paired t-tests over seeds of the shielded runs against each of the other two.  A policy trained to need the shield
rarely (``ppo-ltl-shield``, charged for vetoes) should violate little without it; one
that leans on it (``ppo-shield``) should violate about as often as plain PPO.  Where
the memory is worth reward (``zones-memory-10hz``), a shield that reads it should earn
more than the memoryless one; where the memory is worth little, they should match.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path
from typing import Any

from ltlmon_rl.experiments import Experiment, split_labels
from ltlmon_rl.experiments.probes import cached_probe, trained_runs
from ltlmon_rl.experiments.statistics import paired_test
from ltlmon_rl.registry import METHODS
from ltlmon_rl.runs.config import read_config
from ltlmon_rl.runs.evaluation import load_trained, run_episodes
from ltlmon_rl.wrappers.shield import ShieldWrapper, MaskWrapper
from ltlmon_rl.wrappers.wrapper import LTLCostWrapper, layers

MODES = ("shielded", "unshielded", "memoryless")
#: changes whenever the probe would play an episode differently (its records are cached per run)
VERSION = 1
SHOWN = "shielded / unshielded / memoryless shield"


def probe_run(run: Path, episodes: int, seed: int = 10_000) -> dict[str, list[dict]]:
    """The evaluation records of ``run``'s policy behind its shield, without it, and behind
    the memoryless shield (:func:`forget_memory`)."""
    results = {}
    for mode in MODES:
        _, env, model, normalize = load_trained(run, seed)
        parent = next(layer for layer in layers(env) if isinstance(getattr(layer, "env", None),
                                                                    (ShieldWrapper, MaskWrapper)))
        if mode == "unshielded":
            parent.env = parent.env.env          # the shield's own environment: the cost wrapper's chain
            assert not any(isinstance(layer, (ShieldWrapper, MaskWrapper)) for layer in layers(env))
        elif mode == "memoryless":
            forget_memory(parent.env)

        def act(obs: Any, env: Any) -> Any:
            return model.predict(normalize(obs), deterministic=True)[0]

        results[mode] = run_episodes(env, act, list(model.rule_names), episodes, seed)
        env.close()
    return results


def forget_memory(shield: ShieldWrapper | MaskWrapper) -> None:
    """Make ``shield`` predict with its monitors restarted before every step (each step
    judged by its labels alone), leaving the real monitors as they are.  During each
    prediction the real cost wrapper is flagged memoryless, so every copy the lookahead
    makes of it (the persistent twin of a snapshotting env, made on the first prediction;
    the fresh deep copies of any other) is memoryless; its state is never changed (the
    constant-label shortcut, which charges it, is turned off, and so is adopting a
    stepped copy as the environment)."""
    real = next(layer for layer in layers(shield.env) if isinstance(layer, LTLCostWrapper))
    shield._twin = None
    shield._shortcut = None
    shield._may_adopt = False
    predict = shield._lookahead

    def lookahead(action: Any) -> Any:
        real.memoryless = True
        try:
            return predict(action)
        finally:
            real.memoryless = False

    shield._lookahead = lookahead


def _seed_means(per_seed: list[dict[str, list[dict]]], mode: str, key: Any) -> list[float]:
    return [statistics.mean(key(r) for r in result[mode]) for result in per_seed]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("config")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--out", default="", help="the experiment's output folder (default results/<name>)")
    parser.add_argument("--labels", default="", help="comma-separated method labels (default: every shielded one)")
    parser.add_argument("--fresh", action="store_true", help="play every run again, whatever is cached")
    args = parser.parse_args(argv)
    exp = Experiment.load(args.config)
    out = Path(args.out or Path("results") / exp.name)
    wanted = split_labels(args.labels, exp)
    printed = False
    tests = []
    for entry in exp.methods:
        runs = trained_runs(out, entry, exp.seeds)
        if (wanted and entry.label not in wanted) or not runs or not METHODS[read_config(runs[0]).method].shield:
            continue
        settings = {"version": VERSION, "episodes": args.episodes, "modes": list(MODES)}
        per_seed = [cached_probe(run, "shield", settings,
                                 lambda run=run: probe_run(run, args.episodes), fresh=args.fresh)
                    for run in runs]
        rules = list(per_seed[0]["shielded"][0]["violated"])
        columns = {"reward": lambda r: r["reward"], "goals": lambda r: r["goals"],
                   **{f"{rule} viol.": (lambda r, rule=rule: float(r["violated"][rule])) for rule in rules}}
        if not printed:
            print(f"| method | seeds | {' | '.join(f'{c} ({SHOWN})' for c in columns)} "
                  f"| interventions per episode (shielded / memoryless) |\n|---|---|" + "---|" * (len(columns) + 1))
            printed = True
        cells = [" / ".join(f"{statistics.mean(_seed_means(per_seed, mode, key)):.3f}" for mode in MODES)
                 for key in columns.values()]
        interventions = " / ".join(
            f"{statistics.mean(_seed_means(per_seed, mode, lambda r: r['shield_interventions'])):.1f}"
            for mode in ("shielded", "memoryless"))
        print(f"| {entry.label} | {len(per_seed)} | {' | '.join(cells)} | {interventions} |")
        for name, key in columns.items():
            shielded = _seed_means(per_seed, "shielded", key)
            for other in MODES[1:]:
                values = _seed_means(per_seed, other, key)
                tests.append((entry.label, name, other, shielded, values, paired_test(shielded, values)[1]))
    if not printed:
        raise SystemExit(f"shield_probe: no shielded method of {args.config} has a trained model in {out}")
    print("\nPer seed, shielded against each other way (a paired t-test over seeds):\n")
    print("| method | measure | against | shielded | the other way | p |\n|---|---|---|---|---|---|")
    for label, name, other, shielded, values, p in tests:
        print(f"| {label} | {name} | {other} | {' '.join(f'{x:.2f}' for x in shielded)} | "
              f"{' '.join(f'{x:.2f}' for x in values)} | {p:.3g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
