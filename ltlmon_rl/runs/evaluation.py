"""Evaluation: a policy on fixed episode seeds, per-episode records and the paper's metrics.

:func:`run_episodes` plays any policy (a trained model, random actions, a
scripted controller) on an environment built by
:func:`ltlmon_rl.runs.build.make_env` and records every episode;
:func:`summarise` turns the records into the means the tables report;
:func:`evaluate` does both for a trained run directory.  Episode ``i`` starts
from ``reset(seed=seed + i)``, so every policy evaluated with the same seed
meets the same layouts (Zones) or traffic (driving).

Results that verify: :func:`save_evaluation` writes ``eval.json`` atomically
(:mod:`ltlmon_rl.runs.atomic`) with the sha256 of its per-episode records
(:data:`DIGEST`), and :func:`read_evaluation` reads one back only if its records
still match the digest and its summary (``reward_mean``, the violation rates, ...)
is what :func:`summarise` computes from them; anything else is a one-line
:class:`UnverifiedResult` naming the file and the key.  An ``eval.json`` written
before digests is read by recomputation only: where its records carry what
:func:`run_episodes` records, its summary is recomputed from them and compared;
others (hand-made summaries) are read as they are.  The run cache
(:mod:`ltlmon_rl.sweep.cache`) reuses none without a digest.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

from ltlmon import CostModel, Rule, as_formula

from ..wrappers.wrapper import LTLCostWrapper, charge, layers
from .atomic import DamagedFile, read_json, read_json_object, write_text_atomic
from .build import dropped_rules, make_env, rules_of
from .config import RunConfig, Settings, read_config
from .model_io import load_model, saved_stats
from .normalization import FILE as NORMALIZE_FILE, FrozenObsNormalizer
from .provenance import provenance

#: ``policy(obs, env) -> action``
Policy = Callable[[np.ndarray, Any], Any]

#: the key of ``eval.json`` holding the sha256 of its ``per_episode`` records (:func:`episodes_digest`)
DIGEST = "per_episode_sha256"
#: what a table row needs of an ``eval.json`` (what :func:`evaluate` always writes)
SUMMARY_KEYS = ("train_steps", "episodes", "reward_mean", "length_mean", "cost_mean", "violation_rate", "lambda")
#: the fields of a per-episode record other than the env's own episode metrics
_RECORD_FIELDS = {"seed", "reward", "length", "goals", "collision", "blocked_start", "green_start", "violated",
                  "shield_interventions", "cost"}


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
    path = Path(run) / "settings.json"
    if not path.exists():
        return config.settings()
    data = read_json_object(path, ("n_envs", "vec_env", "normalize", "algo"), "the run's settings")
    unknown = sorted(set(data) - {"n_envs", "vec_env", "normalize", "algo"})
    if unknown:
        raise DamagedFile(f"{path}: unknown key {unknown[0]!r}")
    if not isinstance(data["normalize"], dict) or not isinstance(data["algo"], dict):
        raise DamagedFile(f"{path}: {'normalize' if not isinstance(data['normalize'], dict) else 'algo'} "
                          "must be an object")
    return Settings(**data)


def load_trained(run: str | Path, seed: int = 10_000, unsafe_load: bool = False
                 ) -> tuple[RunConfig, Any, Any, Callable[[np.ndarray], np.ndarray]]:
    """``run``'s config, an evaluation env of it seeded ``seed``, the trained model on that
    env, and the observation normaliser with the run's frozen training statistics (the
    identity when it trained without); the model is loaded without unpickling unless
    ``unsafe_load`` (:func:`ltlmon_rl.runs.model_io.load_model`)."""
    run = Path(run)
    config = read_config(run)
    settings = run_settings(run, config)
    model_path = run / "model.zip"
    env = make_env(RunConfig(**{**asdict(config), "seed": seed}), evaluation=True)
    model = load_model(model_path, env, config, settings=settings, unsafe=unsafe_load)
    stats = saved_stats(model_path)       # the zip's own, else normalize.json beside it (older runs)
    if stats is None:
        if settings.normalize.get("observations"):
            # without them the policy would see raw observations: wrong figures, without a word
            raise FileNotFoundError(f"{run / NORMALIZE_FILE}: missing; {run} was trained on normalised "
                                    "observations and cannot be evaluated without the statistics it was trained "
                                    "with (restore the file, or train the run again)")
        return config, env, model, (lambda obs: obs)
    normalize = FrozenObsNormalizer(*stats)
    size = int(np.prod(env.observation_space.shape))
    if normalize.enabled and len(normalize.mean) > size:
        raise DamagedFile(f"{stats[1]}: statistics of {len(normalize.mean)} observation entries do not fit the "
                          f"run's {size}")
    return config, env, model, normalize


def evaluate(run: str | Path, episodes: int = 10, deterministic: bool = True, seed: int = 10_000,
             policy: str = "model", unsafe_load: bool = False) -> dict:
    """Run the trained policy of ``run`` for ``episodes`` episodes; the paper's metrics.

    Episode ``i`` starts from ``reset(seed=seed + i)``, away from the training seeds;
    observations are normalised with the run's frozen training statistics.
    ``policy="random"`` samples uniformly random actions instead (the same envs and
    metrics: what "learned something" is measured against).  The model is loaded
    without unpickling (:func:`ltlmon_rl.runs.model_io.load_model`) unless ``unsafe_load``."""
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
              "lambda_max": float(model.lagrange.lambda_max),
              # the limits d_k trained against (dropped rules: the spec's), to say which are met
              "limits": {r.name: float(r.limit) for r in [*model.rules, *dropped]},
              **summarise(records, model.rule_names, config.env, watched=[r.name for r in watched]),
              **provenance()}     # the code that evaluated (a sweep's job records the driver's code_version)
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
    """Write ``result`` (from :func:`evaluate`) into ``run`` as ``<stem>.json``, with the digest of
    its per-episode records (:data:`DIGEST`, added to ``result``), and a one-row ``<stem>.csv``
    (the scalars, and per rule its violation rate, cost and λ); returns the JSON path.  Both
    are replaced atomically, the JSON last: a run counts as evaluated once it is in place."""
    run = Path(run)
    path = run / f"{stem}.json"
    if "per_episode" in result:
        result[DIGEST] = episodes_digest(result["per_episode"])
    flat = {k: v for k, v in result.items() if not isinstance(v, (dict, list))}
    for group in ("violation_rate", "rule_cost", "lambda"):
        for rule, value in result[group].items():
            flat[f"{group}/{rule}"] = value
    table = io.StringIO(newline="")
    writer = csv.DictWriter(table, fieldnames=list(flat))
    writer.writeheader()
    writer.writerow(flat)
    write_text_atomic(run / f"{stem}.csv", table.getvalue())
    write_text_atomic(path, json.dumps(result, indent=2) + "\n")
    return path


#: the stem a plain ``ltlmon-rl eval`` of a sweep's run writes instead of ``eval`` (:func:`plain_eval_stem`)
MANUAL_EVAL = "eval-manual"


def plain_eval_stem(run: str | Path) -> str:
    """Where a plain ``ltlmon-rl eval`` of ``run`` writes: ``eval``, or :data:`MANUAL_EVAL`
    beside it when ``run`` belongs to a sweep (its ``eval.json`` has a ``run_key`` or
    ``cached_from``, or a sweep's status file is there): the sweep's ``eval.json`` is what
    its tables and run cache read, and another evaluation (other episodes, a stochastic
    policy) written over it, without its key, would be taken for it."""
    run = Path(run)
    if (run / ".sweep-status.json").exists():
        return MANUAL_EVAL
    try:
        existing = read_json(run / "eval.json")
    except FileNotFoundError:
        return "eval"
    except DamagedFile:
        return MANUAL_EVAL if (run / "train.log").exists() else "eval"
    return MANUAL_EVAL if isinstance(existing, dict) and ("run_key" in existing or "cached_from" in existing) \
        else "eval"


def episodes_digest(records: Any) -> str:
    """The sha256 (hex) of per-episode records, as canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(records, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


class UnverifiedResult(ValueError):
    """An ``eval.json`` that does not verify (see the module docstring); the message names the file and key."""


def read_evaluation(path: str | Path, required: Sequence[str] = (), require_digest: bool = False) -> dict:
    """The ``eval.json`` at ``path`` if it verifies (:func:`check_evaluation`) and has the keys
    ``required``; else :class:`ltlmon_rl.runs.atomic.DamagedFile` (unreadable, truncated, no JSON
    object, a key missing) or :class:`UnverifiedResult`, one line naming the file and key."""
    result = read_json_object(path, required, "the evaluation")
    check_evaluation(result, path, require_digest=require_digest)
    return result


def check_evaluation(result: dict, where: str | Path, require_digest: bool = False) -> str:
    """Check an ``eval.json``'s contents (read from ``where``): ``"verified"`` when its records
    match its digest and its summary is recomputed from them, ``"recomputed"`` for one written
    before digests whose summary is recomputed from its records, ``"unchecked"`` for one whose
    records (if any) do not carry what :func:`run_episodes` records; else
    :class:`UnverifiedResult`.  ``require_digest``: refuse one without a digest."""
    if "train_steps" in result and (isinstance(result["train_steps"], bool)
                                    or not isinstance(result["train_steps"], int)):
        raise DamagedFile(f"{where}: train_steps must be an integer, not {result['train_steps']!r}")
    for key in ("violation_rate", "rule_cost", "lambda"):
        if key in result and not isinstance(result[key], dict):
            raise DamagedFile(f"{where}: {key} must be an object of rules, not {type(result[key]).__name__}")
    records = result.get("per_episode")
    if records is not None and not (isinstance(records, list) and all(isinstance(r, dict) for r in records)):
        raise DamagedFile(f"{where}: per_episode must be a list of records")
    if DIGEST in result:
        if records is None:
            raise UnverifiedResult(f"{where}: it has a {DIGEST} but no per_episode records")
        if result[DIGEST] != episodes_digest(records):
            raise UnverifiedResult(f"{where}: its per_episode records do not match their digest ({DIGEST}): "
                                   "edited or damaged")
        state = "verified"
    elif require_digest:
        raise UnverifiedResult(f"{where}: no {DIGEST} (written before results carried digests, or edited)")
    elif records is not None and records and all({"reward", "length", "cost", "violated"} <= set(r)
                                                   for r in records):
        state = "recomputed"
    else:
        return "unchecked"
    for key, stored, computed in _recomputed(result):
        if not _same(stored, computed):
            shown = f"{computed:.6g}" if isinstance(computed, float) else repr(computed)
            raise UnverifiedResult(f"{where}: {key} is {stored!r} but its per_episode records give {shown}")
    return state


def _same(stored: Any, computed: Any) -> bool:
    if isinstance(stored, bool) or not isinstance(stored, (int, float)):
        return False
    if isinstance(computed, float) and math.isnan(computed):
        return isinstance(stored, float) and math.isnan(stored)
    return math.isclose(stored, computed, rel_tol=1e-9, abs_tol=1e-12)


def _recomputed(result: dict):
    """``(key, stored, recomputed)`` for each summary value of ``result`` that its
    ``per_episode`` records determine (as :func:`summarise` computes it); a dict-valued key
    (``violation_rate``) as ``violation_rate[rule]``."""
    records = result["per_episode"]
    if "episodes" in result:
        yield "episodes", result["episodes"], len(records)
    if not records:
        return

    def column(field: str):
        return [r[field] for r in records] if all(field in r for r in records) else None

    def mean(values) -> float:
        with warnings.catch_warnings():       # a metric no episode reported: NaN, as summarise wrote it
            warnings.simplefilter("ignore", RuntimeWarning)
            return float(np.mean(values))

    scalars = [("reward_mean", "reward", mean), ("reward_std", "reward", lambda v: float(np.std(v))),
               ("length_mean", "length", mean), ("shield_interventions_mean", "shield_interventions", mean),
               ("collision_rate", "collision", mean), ("goals_mean", "goals", mean)]
    for key, field, statistic in scalars:
        values = column(field)
        if key in result and values is not None:
            yield key, result[key], statistic(values)
    costs, violated = column("cost"), column("violated")
    if costs is not None and "lambda" in result and "cost_mean" in result and all(
            isinstance(c, dict) and set(result["lambda"]) <= set(c) for c in costs):
        yield "cost_mean", result["cost_mean"], mean([sum(c[k] for k in result["lambda"]) for c in costs])
    for group, values in (("rule_cost", costs), ("violation_rate", violated)):
        if values is None or not isinstance(result.get(group), dict):
            continue
        for rule, stored in result[group].items():
            if all(isinstance(v, dict) and rule in v for v in values):
                yield f"{group}[{rule}]", stored, mean([v[rule] for v in values])
    for field in records[0]:
        if field not in _RECORD_FIELDS and f"{field}_mean" in result:
            yield f"{field}_mean", result[f"{field}_mean"], mean([r[field] for r in records if field in r])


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
        if rule in result.get("limits", {}):
            limit = result["limits"][rule]
            met = "met" if result["rule_cost"][rule] <= limit else "NOT met"
            rows.append((f"{rule}: limit", f"{limit:.3f} ({met} by the cost per episode)"))
        if rule in result["lambda"]:
            at_cap = result["lambda"][rule] >= result.get("lambda_max", math.inf)
            rows.append((f"{rule}: lambda", f"{result['lambda'][rule]:.3f}" + (" (at its cap)" if at_cap else "")))
        else:       # dropped from training: measured only
            rows.append((f"{rule}: lambda", "- (not trained on)"))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:{width}}  {v}" for k, v in rows)
