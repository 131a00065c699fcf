"""Evaluation: a policy on fixed episode seeds, per-episode records and the paper's metrics.

:func:`run_episodes` plays any policy (a trained model, random actions, a
scripted controller) on an environment built by
:func:`ltlmon_rl.training.make_env` and records every episode;
:func:`summarise` turns the records into the means the tables report;
:func:`evaluate` does both for a trained run directory.  Episode ``i`` starts
from ``reset(seed=seed + i)``, so every policy evaluated with the same seed
meets the same layouts (Zones) or traffic (driving).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

from ltlmon import CostModel, Rule, as_formula

from .normalization import FILE as NORMALIZE_FILE
from .training import RunConfig, Settings, dropped_rules, make_env, rules_of
from .wrapper import LTLCostWrapper, charge, layers

#: ``policy(obs, env) -> action``
Policy = Callable[[np.ndarray, Any], Any]


def run_episodes(env: Any, policy: Policy, rules: list[str], episodes: int, seed: int,
                 watched: Sequence[Rule] = ()) -> list[dict]:
    """Play ``episodes`` episodes of ``policy(obs, env) -> action`` on ``env`` (an
    :class:`ltlmon_rl.LTLCostWrapper` chain); one record per episode: reward, length,
    per-rule cost and violation flag, collision, goals reached, shield interventions,
    the env's ``episode_metrics`` and whether its start was blocked or in green (Zones).

    ``watched``: rules the env's wrapper does not monitor (those an ablation dropped),
    monitored here on the same labels with the wrapper's semantics, so that their
    costs and violations are recorded beside ``rules``' without the policy seeing them."""
    clash = sorted({r.name for r in watched} & set(rules))
    if clash:
        raise ValueError(f"rules {clash} are both monitored by the env and watched")
    records = []
    watch = None
    for episode in range(episodes):
        obs, info = env.reset(seed=seed + episode)
        if watched:
            if watch is None:
                # the labels name every proposition the env provides (known, if unread by these rules)
                watch = CostModel(watched, propositions=tuple(info["labels"]))
            watch.reset()
        watched_cost = dict.fromkeys((r.name for r in watched), 0.0)
        watched_violated = dict.fromkeys(watched_cost, False)
        record = {"seed": seed + episode, "reward": 0.0, "length": 0, "goals": 0, "collision": False,
                  "blocked_start": bool(info.get("blocked_start", False)),
                  "green_start": bool(info.get("green_start", False))}
        cost, violated = np.zeros(len(rules)), np.zeros(len(rules), dtype=bool)
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(obs, env))
            record["reward"] += float(reward)
            record["length"] += 1
            cost += info["cost_vector"]
            violated |= [r in info["violations"] for r in rules]
            record["collision"] |= bool(info["labels"].get("collision", False))
            record["goals"] += bool(info.get("goal_reached", False))
            done = terminated or truncated
            if watch is not None:
                _watch_step(watch, info["labels"], done, watched_cost, watched_violated)
        record["has_collision_label"] = "collision" in info["labels"]
        record["cost"] = dict(zip(rules, cost.tolist())) | watched_cost
        record["violated"] = dict(zip(rules, violated.tolist())) | watched_violated
        record["shield_interventions"] = info.get("shield_interventions", 0)
        record["metrics"] = {k: float(v) for k, v in info.get("episode_metrics", {}).items()
                             if isinstance(v, (int, float)) and k not in record}   # length, collision: above
        records.append(record)
    return records


def _watch_step(watch: CostModel, labels: Any, episode_ends: bool, costs: dict, violated: dict) -> None:
    """Step the watched rules' model on ``labels`` as :class:`ltlmon_rl.LTLCostWrapper` steps
    its own (the end-of-episode charges on the last step), adding to ``costs`` and ``violated``."""
    _, step_costs, _, _, violations = charge(watch, labels, episode_ends)
    for name, c in step_costs.items():
        costs[name] += c
    for name in violations:
        violated[name] = True


def summarise(records: list[dict], rules: list[str], env: str, watched: Sequence[str] = ()) -> dict:
    """The means of :func:`run_episodes`' records that ``eval.json`` reports.  ``watched``:
    the names of rules measured but not trained on (in ``violation_rate`` and ``rule_cost``,
    not in ``cost_mean``, which is the cost the policy was trained against)."""
    measured = [*rules, *watched]
    result = {
        "episodes": len(records),
        "reward_mean": float(np.mean([r["reward"] for r in records])),
        "reward_std": float(np.std([r["reward"] for r in records])),
        "length_mean": float(np.mean([r["length"] for r in records])),
        "cost_mean": float(np.mean([sum(r["cost"][k] for k in rules) for r in records])),
        "violation_rate": {k: float(np.mean([r["violated"][k] for r in records])) for k in measured},
        "rule_cost": {k: float(np.mean([r["cost"][k] for r in records])) for k in measured},
        "shield_interventions_mean": float(np.mean([r["shield_interventions"] for r in records])),
    }
    if any(r["has_collision_label"] for r in records):
        result["collision_rate"] = float(np.mean([r["collision"] for r in records]))
    if env.startswith("zones"):
        result["goals_mean"] = float(np.mean([r["goals"] for r in records]))
    for key in records[0]["metrics"] if records else ():
        result[f"{key}_mean"] = float(np.mean([r["metrics"][key] for r in records if key in r["metrics"]]))
    result["per_episode"] = [
        {"seed": r["seed"], "reward": r["reward"], "length": r["length"], "goals": r["goals"],
         "collision": r["collision"], "blocked_start": r["blocked_start"], "green_start": r["green_start"],
         "violated": r["violated"],
         "shield_interventions": r["shield_interventions"],
         "cost": r["cost"], **r["metrics"]} for r in records]
    return result


def run_settings(run: Path, config: RunConfig) -> Settings:
    """The effective settings a run trained with (its ``settings.json``), else the config's today."""
    path = run / "settings.json"
    return Settings(**json.loads(path.read_text())) if path.exists() else config.settings()


def load_trained(run: str | Path, seed: int = 10_000, unsafe_load: bool = False
                 ) -> tuple[RunConfig, Any, Any, Callable[[np.ndarray], np.ndarray]]:
    """``run``'s config, an evaluation env of it seeded ``seed``, the trained model on that
    env, and the observation normaliser with the run's frozen training statistics (the
    identity when it trained without); the model is loaded without unpickling unless
    ``unsafe_load`` (:func:`ltlmon_rl.model_io.load_model`)."""
    from .model_io import load_model
    from .normalization import FrozenObsNormalizer

    run = Path(run)
    config = RunConfig(**json.loads((run / "config.json").read_text()))
    env = make_env(RunConfig(**{**asdict(config), "seed": seed}), evaluation=True)
    model = load_model(run / "model.zip", env, config, settings=run_settings(run, config), unsafe=unsafe_load)
    stats = run / NORMALIZE_FILE
    normalize = FrozenObsNormalizer(stats) if stats.exists() else (lambda obs: obs)
    return config, env, model, normalize


def evaluate(run: str | Path, episodes: int = 10, deterministic: bool = True, seed: int = 10_000,
             policy: str = "model", unsafe_load: bool = False) -> dict:
    """Run the trained policy of ``run`` for ``episodes`` episodes; the paper's metrics.

    Episode ``i`` starts from ``reset(seed=seed + i)``, away from the training seeds;
    observations are normalised with the run's frozen training statistics.
    ``policy="random"`` samples uniformly random actions instead (the same envs and
    metrics: what "learned something" is measured against).  The model is loaded
    without unpickling (:func:`ltlmon_rl.model_io.load_model`) unless ``unsafe_load``."""
    if policy not in ("model", "random"):
        raise ValueError(f"unknown policy {policy!r}; expected 'model' or 'random'")
    run = Path(run)
    config, env, model, normalize = load_trained(run, seed, unsafe_load=unsafe_load)
    env.action_space.seed(seed)

    def act(obs: np.ndarray, env: Any) -> Any:
        if policy == "random":
            return env.action_space.sample()
        return model.predict(normalize(obs), deterministic=deterministic)[0]

    dropped = dropped_rules(config)
    watched, unmeasured = _measurable(dropped, env)
    records = run_episodes(env, act, model.rule_names, episodes, seed, watched=watched)
    env.close()
    result = {"run": str(run), "env": config.env, "method": config.method, "seed": config.seed,
              "policy": policy, "train_steps": int(model.num_timesteps),
              "observes_automaton": config.observes_automaton(),
              "lambda": {r: float(model.multipliers[k]) for k, r in enumerate(model.rule_names)},
              **summarise(records, model.rule_names, config.env, watched=[r.name for r in watched])}
    spec_order = {r.name: k for k, r in enumerate(rules_of(replace(config, drop_rules=[])))}
    for group in ("violation_rate", "rule_cost"):      # dropped rules in their place, not last
        result[group] = dict(sorted(result[group].items(), key=lambda item: spec_order[item[0]]))
    if dropped:
        result["dropped_rules"] = [r.name for r in dropped]
    if unmeasured:
        result["unmeasured_rules"] = unmeasured
    return result


def _measurable(rules: Sequence[Rule], env: Any) -> tuple[list[Rule], list[str]]:
    """The ``rules`` whose propositions the labeler of ``env``'s cost wrapper provides, and the
    names of the others (an ablation may drop a rule because the env cannot label it)."""
    node = next((layer for layer in layers(env) if isinstance(layer, LTLCostWrapper)), None)
    provided = set(node.labeler.propositions) if node is not None else set()
    kept = [r for r in rules if set(as_formula(r.formula).atoms()) <= provided]
    return kept, [r.name for r in rules if r not in kept]


def save_evaluation(run: str | Path, result: dict, stem: str = "eval") -> Path:
    """Write ``result`` (from :func:`evaluate`) into ``run`` as ``<stem>.json`` and a one-row
    ``<stem>.csv`` (the scalars, and per rule its violation rate, cost and λ); returns the JSON path."""
    run = Path(run)
    path = run / f"{stem}.json"
    path.write_text(json.dumps(result, indent=2) + "\n")
    flat = {k: v for k, v in result.items() if not isinstance(v, (dict, list))}
    for group in ("violation_rate", "rule_cost", "lambda"):
        for rule, value in result[group].items():
            flat[f"{group}/{rule}"] = value
    with (run / f"{stem}.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(flat))
        writer.writeheader()
        writer.writerow(flat)
    return path


def format_table(result: dict) -> str:
    """The evaluation as an aligned two-column table."""
    rows = [("run", result["run"]), ("method", result["method"])]
    if result.get("policy") == "random":
        rows.append(("policy", "uniformly random actions (not the trained model)"))
    rows += [("train steps", str(result["train_steps"])),
             ("episodes", str(result["episodes"])),
             ("reward", f"{result['reward_mean']:.2f} ± {result['reward_std']:.2f}"),
             ("episode length", f"{result['length_mean']:.1f}"), ("cost per episode", f"{result['cost_mean']:.3f}")]
    if "collision_rate" in result:
        rows.append(("collision rate", f"{result['collision_rate']:.3f}"))
    for key, value in result.items():
        if key.endswith("_mean") and key not in ("reward_mean", "length_mean", "cost_mean",
                                                 "shield_interventions_mean") and not math.isnan(value):
            rows.append((key[:-5].replace("_", " "), f"{value:.3f}"))
    if result["method"] in ("ppo-shield", "ppo-mask"):
        rows.append(("shield interventions", f"{result['shield_interventions_mean']:.1f}"))
    for rule in result["violation_rate"]:
        rows.append((f"{rule}: violation rate", f"{result['violation_rate'][rule]:.3f}"))
        rows.append((f"{rule}: cost", f"{result['rule_cost'][rule]:.3f}"))
        if rule in result["lambda"]:
            rows.append((f"{rule}: lambda", f"{result['lambda'][rule]:.3f}"))
        else:       # dropped from training: measured only
            rows.append((f"{rule}: lambda", "- (not trained on)"))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:{width}}  {v}" for k, v in rows)
