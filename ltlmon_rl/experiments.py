"""Experiments: methods × seeds × budget, run in parallel, resumable, aggregated.

An experiment config (TOML) names an environment, a spec, a budget, seeds
and a list of methods::

    name = "zones-table1"
    env = "zones"
    spec = "specs/zones.toml"
    steps = 200000
    seeds = [0, 1, 2]
    episodes = 10                # evaluation episodes per run
    checkpoint_every = 20000     # so that interrupted runs resume

    [[methods]]
    label = "PPO-LTL-B"
    method = "ppo-ltl"
    limits = { "no-wall" = 0.05 }        # optional: override rule limits
    algo = { lambda_lr = 0.1 }           # optional: PPOLagrangian options
    drop = ["no-wall"]                   # optional: rules left out (ablations)

    [[methods]]
    label = "PPO-Shielding-25"
    method = "ppo-shield"
    shield = { horizon = 25 }            # optional: lookahead steps (ppo-shield, ppo-mask)

``run_experiment`` trains and evaluates every (method, seed) in its own
process (``--jobs`` at a time) under ``<out>/runs/<label>-s<seed>``; a run
with an ``eval.json`` for the full budget is skipped, an interrupted one
resumes from its last checkpoint.  ``aggregate`` writes ``table.md`` (mean ±
std over seeds, one row per method: the evaluation, then the violation rates
seen in the last tenth of training) and ``results.csv``; ``plot`` draws
reward, per-rule cost and multiplier curves against steps.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .registry import METHODS
from .training import RunConfig, rules_of


@dataclass
class MethodEntry:
    label: str
    method: str
    limits: dict[str, float] = field(default_factory=dict)
    algo: dict = field(default_factory=dict)
    drop: list[str] = field(default_factory=list)
    shield: dict = field(default_factory=dict)


@dataclass
class Experiment:
    name: str
    env: str
    spec: str
    steps: int
    seeds: list[int]
    methods: list[MethodEntry]
    episodes: int = 10
    checkpoint_every: int = 0
    n_envs: int | None = None

    @classmethod
    def load(cls, path: str | Path) -> "Experiment":
        data = tomllib.loads(Path(path).read_text())
        methods = [MethodEntry(**m) for m in data.pop("methods")]
        exp = cls(methods=methods, **data)
        for m in methods:
            if m.method not in METHODS:
                raise ValueError(f"{path}: method {m.method!r} of {m.label!r} is not one of {', '.join(METHODS)}")
            try:  # rule names in limits and drop must exist, before hours of training start
                config = RunConfig(exp.env, m.method, exp.spec, exp.steps, limits=m.limits, drop_rules=m.drop,
                                   shield=m.shield)
                config.validate()
                rules_of(config)
            except ValueError as error:
                raise ValueError(f"{path}: {m.label!r}: {error}") from None
        return exp


def run_dir(out: Path, entry: MethodEntry, seed: int) -> Path:
    return out / "runs" / f"{entry.label}-s{seed}"


def _finished(directory: Path, steps: int) -> bool:
    path = directory / "eval.json"
    return path.exists() and json.loads(path.read_text()).get("train_steps", 0) >= steps


def _run_one(exp: Experiment, entry: MethodEntry, seed: int, out: Path) -> str:
    directory = run_dir(out, entry, seed)
    if _finished(directory, exp.steps):
        return f"{directory.name}: done already"
    directory.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "ltlmon_rl", "train", "--env", exp.env, "--spec", exp.spec,
           "--method", entry.method, "--steps", str(exp.steps), "--seed", str(seed), "--out", str(directory),
           "--resume"]
    if exp.n_envs:
        cmd += ["--n-envs", str(exp.n_envs)]
    if exp.checkpoint_every:
        cmd += ["--checkpoint-every", str(exp.checkpoint_every)]
    for key, value in entry.algo.items():
        cmd += ["--algo", f"{key}={json.dumps(value)}"]
    for rule, limit in entry.limits.items():
        cmd += ["--limit", f"{rule}={limit}"]
    for rule in entry.drop:
        cmd += ["--drop", rule]
    for key, value in entry.shield.items():
        cmd += ["--shield", f"{key}={json.dumps(value)}"]
    with (directory / "train.log").open("a") as log:
        subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT)
        subprocess.run([sys.executable, "-m", "ltlmon_rl", "eval", str(directory), "--episodes",
                        str(exp.episodes)], check=True, stdout=log, stderr=subprocess.STDOUT)
    return f"{directory.name}: trained and evaluated"


def run_experiment(exp: Experiment, out: str | Path, jobs: int = 2, labels: list[str] | None = None) -> None:
    """Train and evaluate every (method, seed) not finished yet, ``jobs`` at a time,
    seed by seed (every method of a seed before the next seed), so that an
    interrupted sweep compares all methods on the seeds it finished.  ``labels``
    restricts the sweep to those methods."""
    out = Path(out)
    unknown = sorted(set(labels or ()) - {m.label for m in exp.methods})
    if unknown:
        raise ValueError(f"no methods labelled {unknown} in {exp.name}; labels: {[m.label for m in exp.methods]}")
    methods = [m for m in exp.methods if labels is None or m.label in labels]
    tasks = [(entry, seed) for seed in exp.seeds for entry in methods]
    with ThreadPoolExecutor(max_workers=jobs) as pool:  # each task is its own process
        for message in pool.map(lambda t: _run_one(exp, t[0], t[1], out), tasks):
            print(message, flush=True)


def _mean_std(values: list[float], digits: int = 3) -> str:
    values = [v for v in values if v is not None and np.isfinite(v)]
    if not values:
        return "-"
    return f"{np.mean(values):.{digits}f} ± {np.std(values):.{digits}f}"


def _progress(directory: Path) -> list[dict[str, str]]:
    """The rows of a run's SB3 log (``progress.csv``); none when it has no log."""
    path = directory / "progress.csv"
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def train_seconds(directory: Path) -> float | None:
    """Training wall time of a run from its SB3 log, or None when it was resumed
    (SB3's clock restarts with every ``learn`` call) or has no log."""
    log = directory / "train.log"
    if log.exists() and "resuming from" in log.read_text():
        return None
    rows = _progress(directory)
    return float(rows[-1]["time/time_elapsed"]) if rows else None


def training_violation_rates(directory: Path, fraction: float = 0.1) -> dict[str, float]:
    """Per rule, the mean of the violation rates logged per rollout (the share of
    the rollout's finished episodes that broke the rule) over the last
    ``fraction`` of the rollouts in which an episode ended.  Many more episodes
    than the evaluation's, but of the stochastic training policy."""
    rows = _progress(directory)
    rates: dict[str, float] = {}
    for key in rows[0] if rows else ():
        if key.startswith("cost/") and key.endswith("/violation_rate"):
            logged = [float(r[key]) for r in rows if r[key] != ""]
            if logged:
                last = logged[-max(1, round(fraction * len(logged))):]
                rates[key[len("cost/"):-len("/violation_rate")]] = float(np.mean(last))
    return rates


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def aggregate(exp: Experiment, out: str | Path) -> str:
    """``table.md`` and ``results.csv`` from the finished runs; returns the Markdown."""
    out = Path(out)
    rules: list[str] = []
    rows = []
    for entry in exp.methods:
        done = [run_dir(out, entry, s) for s in exp.seeds if (run_dir(out, entry, s) / "eval.json").exists()]
        evals = [json.loads((d / "eval.json").read_text()) for d in done]
        if not evals:
            continue
        for e, d in zip(evals, done):
            e["train_seconds"] = train_seconds(d)
            e["training_violation_rate"] = training_violation_rates(d)
        for r in evals[0]["violation_rate"]:
            if r not in rules:
                rules.append(r)
        rows.append((entry, evals))
    extra = [k for k in ("collision_rate", "distance_mean", "route_completion_mean", "mean_speed_mean",
                         "mean_lane_deviation_mean", "collisions_mean") if rows and k in rows[0][1][0]]
    header = ["method", "seeds", "steps", "train time (s)", "reward", "length"] + extra + ["cost"]
    header += [f"{r} viol." for r in rules] + [f"{r} λ" for r in rules]
    lines = [_row(header), "|" + "---|" * len(header)]
    training_header = ["method"] + [f"{r} viol." for r in rules]
    training_lines = [_row(training_header), "|" + "---|" * len(training_header)]
    records = []
    for entry, evals in rows:
        cells = [entry.label, str(len(evals)), str(min(e["train_steps"] for e in evals)),
                 _mean_std([e["train_seconds"] for e in evals if e["train_seconds"] is not None], digits=0),
                 _mean_std([e["reward_mean"] for e in evals]), _mean_std([e["length_mean"] for e in evals])]
        cells += [_mean_std([e[k] for e in evals if k in e]) for k in extra]
        cells.append(_mean_std([e["cost_mean"] for e in evals]))
        cells += [_mean_std([e["violation_rate"].get(r) for e in evals]) for r in rules]  # "-": rule dropped
        cells += [_mean_std([e["lambda"].get(r) for e in evals]) for r in rules]
        lines.append(_row(cells))
        training = [_mean_std([e["training_violation_rate"].get(r) for e in evals]) for r in rules]
        label = entry.label + (" (memoryless monitors)" if entry.method == "ppo-lag" else "")
        training_lines.append(_row([label] + training))
        records.append(dict(zip(header, cells)) | {f"{r} training viol.": t for r, t in zip(rules, training)})
    table = "\n".join(lines) + "\n"
    training_table = "\n".join(training_lines) + "\n"
    (out / "table.md").write_text(
        f"# {exp.name}\n\n{exp.env}, spec {exp.spec}, budget {exp.steps} steps, seeds {exp.seeds}, "
        f"{exp.episodes} evaluation episodes per run (mean ± std over seeds).\n\n" + table
        + "\n## Violation rates in training\n\nThe share of episodes that broke each rule, in the last tenth "
        "of each run's rollouts (the stochastic training policy; mean ± std over seeds).  PPO-Lagrangian's "
        "monitors restart every step, so for it an episode counts if any single step looked bad on its own, "
        "even where the rule allows it (blue after green).\n\n"
        + training_table)
    if records:
        with (out / "results.csv").open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(records[0]))
            writer.writeheader()
            writer.writerows(records)
    return table


def mean_curve(curves: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray] | None:
    """Mean over seeds of (steps, values) curves, on the first seed's steps.  Rows
    where SB3 logged nothing (NaN) are left out, not filled in: each seed is
    interpolated between the points it has.  None when no seed logged anything."""
    logged = [(s[np.isfinite(v)], v[np.isfinite(v)]) for s, v in curves]
    logged = [(s, v) for s, v in logged if s.size]
    if not logged:
        return None
    grid = curves[0][0]
    return grid, np.mean([np.interp(grid, s, v) for s, v in logged], axis=0)


def plot(exp: Experiment, out: str | Path) -> list[Path]:
    """PNG curves (mean over seeds) of reward, per-rule episode cost and λ against steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    series: dict[str, dict[str, list[tuple[np.ndarray, np.ndarray]]]] = {}
    for entry in exp.methods:
        for seed in exp.seeds:
            rows = _progress(run_dir(out, entry, seed))
            steps = np.array([float(r["time/total_timesteps"]) for r in rows])
            for key in rows[0] if rows else ():
                if key == "rollout/ep_rew_mean" or key.startswith(("cost/", "lagrange/")):
                    values = np.array([float(r[key]) if r[key] else np.nan for r in rows])
                    series.setdefault(key, {}).setdefault(entry.label, []).append((steps, values))
    files = []
    for key, by_method in sorted(series.items()):
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for label, curves in by_method.items():
            curve = mean_curve(curves)
            if curve is not None:
                ax.plot(*curve, label=label)
        ax.set_xlabel("environment steps")
        ax.set_ylabel(key)
        ax.legend(fontsize="small")
        fig.tight_layout()
        name = out / f"plot_{key.replace('/', '_')}.png"
        fig.savefig(name, dpi=100)
        plt.close(fig)
        files.append(name)
    return files
