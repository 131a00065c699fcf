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
    observe_automaton = false            # optional: hide the monitors' states (ablation of the memory)
    spec = "specs/other.toml"            # optional: this method's own spec (cost variants)

    [[methods]]
    label = "PPO-Shielding-25"
    method = "ppo-shield"
    shield = { horizon = 25 }            # optional: lookahead steps (ppo-shield, ppo-mask)

A longer budget can build on a finished experiment: ``continue_from =
"results/zones-main-10hz"`` copies each run of that folder with the same
label and seed (and the same settings) before training it on to ``steps``,
recording the source in ``continued_from.json`` and ``eval.json``.

``run_experiment`` trains and evaluates every (method, seed) under
``<out>/runs/<label>-s<seed>``, each in its own process, on a backend
(:mod:`ltlmon_rl.sweep`: local processes, ``--jobs`` at a time, or Ray tasks),
seed by seed; a run with an ``eval.json`` for the full budget is skipped, one
finished under the same configuration and code in another experiment folder is
copied (the run cache), an interrupted one resumes from its last checkpoint.
``aggregate`` writes ``table.md`` (per method the mean over seeds with a 95%
Student-t interval; Welch tests of each PPO-LTL method against the other methods,
and of ablation rows against the full PPO-LTL rows; the violation rates seen in the
last tenth of training), ``results.csv`` and ``tests.json``; ``plot`` draws
``learning_curves.png`` (reward, per-rule violation rate and λ against steps)
and ``pareto.png`` (reward and task progress against violations, per seed).
"""

from __future__ import annotations

import csv
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ltlmon.io.textfile import read_text

from .paths import check_inside, check_plain_name
from .registry import METHODS, resolve_spec
from .compare import PROGRESS, tests_json, welch_pair
from .statistics import t_cell
from .sweep.backends import Backend, LocalBackend
from .sweep.job import RunJob
from .sweep.runner import RunFailed, run_sweep
from .training import RunConfig, read_progress, rules_of

__all__ = ["Experiment", "MethodEntry", "RunFailed", "aggregate", "jobs_of", "load_runs", "plot", "run_dir",
           "run_experiment", "untimed"]


def _check_table(data: object, kinds: dict[str, tuple[type, ...]], required: tuple[str, ...],
                 where: str) -> None:
    """Refuse a config table with a missing, unknown or mistyped key, naming it and ``where`` it is."""
    if not isinstance(data, dict):
        raise ValueError(f"{where} must be a table, not {type(data).__name__}")
    missing = [k for k in required if k not in data]
    if missing:
        raise ValueError(f"{where}: missing {', '.join(missing)}")
    unknown = sorted(set(data) - set(kinds))
    if unknown:
        raise ValueError(f"{where}: unknown key {unknown[0]!r}; expected one of {', '.join(kinds)}")
    for key, value in data.items():
        allowed = kinds[key]
        # TOML's booleans are Python ints: refuse true where a count is meant, and 1 for a flag
        if not isinstance(value, allowed) or (isinstance(value, bool) and bool not in allowed):
            raise ValueError(f"{where}: {key} must be {_KIND_NAMES[allowed[0]]}, not {value!r}")
        if key in _LIST_ITEMS:
            item, name = _LIST_ITEMS[key]
            if not all(isinstance(v, item) and not isinstance(v, bool) for v in value):
                raise ValueError(f"{where}: {key} must list {name}, not {value!r}")


@dataclass
class MethodEntry:
    label: str
    method: str
    limits: dict[str, float] = field(default_factory=dict)
    algo: dict = field(default_factory=dict)
    drop: list[str] = field(default_factory=list)
    shield: dict = field(default_factory=dict)
    spec: str = ""          # another spec than the experiment's (cost variants of a rule)
    observe_automaton: bool | None = None   # None: the method's choice

    def spec_of(self, exp: "Experiment") -> str:
        return self.spec or exp.spec

    def is_ablation(self) -> bool:
        """Whether this PPO-LTL row leaves out an ingredient: a rule or the automaton state."""
        return bool(self.drop) or self.observe_automaton is False


_STR, _INT, _TABLE = (str,), (int,), (dict,)
_METHOD_KEYS: dict[str, tuple[type, ...]] = {
    "label": _STR, "method": _STR, "limits": _TABLE, "algo": _TABLE, "drop": (list,), "shield": _TABLE,
    "spec": _STR, "observe_automaton": (bool,)}
_EXPERIMENT_KEYS: dict[str, tuple[type, ...]] = {
    "name": _STR, "env": _STR, "spec": _STR, "steps": _INT, "seeds": (list,), "methods": (list,),
    "episodes": _INT, "checkpoint_every": _INT, "n_envs": _INT, "continue_from": _STR}
_KIND_NAMES = {str: "a string", int: "an integer", dict: "a table", list: "a list", bool: "true or false"}
#: what the lists hold, and its name in an error
_LIST_ITEMS: dict[str, tuple[type, str]] = {"seeds": (int, "integers"), "drop": (str, "rule names")}
#: the least value of a count, and its name in an error
_MINIMUM: dict[str, tuple[int, str]] = {"steps": (1, "positive"), "episodes": (1, "positive"),
                                        "checkpoint_every": (0, "0 or more"), "n_envs": (1, "positive")}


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
    continue_from: str = ""   # another experiment's output folder whose runs this one extends

    @classmethod
    def load(cls, path: str | Path) -> "Experiment":
        """Read and check a config: a missing, unknown or mistyped key, an unknown method or
        rule is a ``ValueError`` naming the file and the key, before any run starts."""
        try:  # UTF-8 with or without a BOM, as every file ltlmon reads
            data = tomllib.loads(read_text(path, "the experiment config"))
        except tomllib.TOMLDecodeError as error:
            raise ValueError(f"{path}: invalid TOML: {error}") from None
        _check_table(data, _EXPERIMENT_KEYS, ("name", "env", "spec", "steps", "seeds", "methods"), str(path))
        if not data["methods"] or not data["seeds"]:
            raise ValueError(f"{path}: {'methods' if not data['methods'] else 'seeds'} is empty")
        for key, (least, name) in _MINIMUM.items():
            if key in data and data[key] < least:
                raise ValueError(f"{path}: {key} must be {name}, not {data[key]}")
        # the name and the labels become folders: plain names only, so that nothing is written
        # (or, with --force, deleted) outside the output folder
        check_plain_name(data["name"], "name", str(path), "the folder results/<name>")
        seeds = data["seeds"]
        negative = [s for s in seeds if s < 0]
        if negative:
            raise ValueError(f"{path}: seeds must be 0 or more, not {negative[0]}")
        twice = sorted({s for s in seeds if seeds.count(s) > 1})
        if twice:
            raise ValueError(f"{path}: seeds lists {twice[0]} twice (each seed is one run folder)")
        for i, m in enumerate(data["methods"]):
            _check_table(m, _METHOD_KEYS, ("label", "method"), f"{path}: methods[{i}]")
            check_plain_name(m["label"], "label", f"{path}: methods[{i}]", "the folder runs/<label>-s<seed>")
        labels = [m["label"] for m in data["methods"]]
        twice = sorted({label for label in labels if labels.count(label) > 1})
        if twice:
            raise ValueError(f"{path}: method label {twice[0]!r} is used twice (runs are stored by label)")
        methods = [MethodEntry(**m) for m in data.pop("methods")]
        exp = cls(methods=methods, **data)
        for m in methods:
            if m.method not in METHODS:
                raise ValueError(f"{path}: method {m.method!r} of {m.label!r} is not one of {', '.join(METHODS)}")
            try:  # rule names in limits and drop must exist, before hours of training start
                config = RunConfig(exp.env, m.method, m.spec_of(exp), exp.steps, limits=m.limits, drop_rules=m.drop,
                                   shield=m.shield, observe_automaton=m.observe_automaton)
                config.validate()
                rules_of(config)
            except ValueError as error:
                raise ValueError(f"{path}: {m.label!r}: {error}") from None
        return exp


def run_dir(out: Path, entry: MethodEntry, seed: int) -> Path:
    return out / "runs" / f"{entry.label}-s{seed}"


def jobs_of(exp: Experiment, out: str | Path, labels: list[str] | None = None, threads: int = 1) -> list[RunJob]:
    """The sweep's jobs, seed by seed (every method of a seed before the next seed), so that
    an interrupted sweep compares all methods on the seeds it finished.  ``labels``
    restricts them to those methods."""
    out = Path(out).resolve()
    unknown = sorted(set(labels or ()) - {m.label for m in exp.methods})
    if unknown:
        raise ValueError(f"no methods labelled {unknown} in {exp.name}; labels: {[m.label for m in exp.methods]}")
    methods = [m for m in exp.methods if labels is None or m.label in labels]
    jobs = []
    for seed in exp.seeds:
        for entry in methods:
            spec = str(resolve_spec(entry.spec_of(exp)))     # as `ltlmon-rl train --spec` records it
            config = RunConfig(exp.env, entry.method, spec, exp.steps, seed=seed, n_envs=exp.n_envs,
                               algo=dict(entry.algo), limits={k: float(v) for k, v in entry.limits.items()},
                               drop_rules=list(entry.drop), shield=dict(entry.shield),
                               observe_automaton=entry.observe_automaton)
            directory = check_inside(run_dir(out, entry, seed), out / "runs", "the run folder")
            source = str(run_dir(Path(exp.continue_from), entry, seed)) if exp.continue_from else ""
            jobs.append(RunJob(name=directory.name, origin=f"{exp.name}'s {entry.label!r}", config=config,
                               directory=str(directory), episodes=exp.episodes,
                               checkpoint_every=exp.checkpoint_every, continue_from=source, threads=threads))
    return jobs


def run_experiment(exp: Experiment, out: str | Path, jobs: int = 2, labels: list[str] | None = None,
                   backend: Backend | None = None, force: bool = False, cache: bool = True) -> None:
    """Train and evaluate every (method, seed) of ``exp`` not finished yet into
    ``<out>/runs/<label>-s<seed>``, on ``backend`` (default: :class:`LocalBackend` with
    ``jobs`` processes), seed by seed (:func:`jobs_of`).  With ``cache``, a run finished
    under the same key in any experiment folder beside ``out`` is copied instead of
    trained (:mod:`ltlmon_rl.sweep.cache`); ``force`` retrains from scratch.  Raises
    :class:`RunFailed` at the end if some runs failed (the others still ran)."""
    backend = backend if backend is not None else LocalBackend(jobs)
    sweep = jobs_of(exp, out, labels, threads=backend.cpus_per_run)
    run_sweep(sweep, backend, cache_root=Path(out).resolve().parent if cache else None, force=force,
              root=Path(out) / "runs")


def _progress(directory: Path) -> list[dict[str, float]]:
    return read_progress(directory / "progress.csv")


def _columns(rows: list[dict[str, float]]) -> list[str]:
    """Every column logged in any of ``rows``, in first-seen order."""
    return list(dict.fromkeys(key for row in rows for key in row))


def train_seconds(directory: Path) -> float | None:
    """Training wall time of a run from its SB3 log, or None when it was resumed
    (SB3's clock restarts with every ``learn`` call) or has no log."""
    log = directory / "train.log"
    if log.exists() and "resuming from" in log.read_text():
        return None
    rows = _progress(directory)
    return rows[-1].get("time/time_elapsed") if rows else None


def training_violation_rates(directory: Path, fraction: float = 0.1) -> dict[str, float]:
    """Per rule, the mean of the violation rates logged per rollout (the share of
    the rollout's finished episodes that broke the rule) over the last
    ``fraction`` of the rollouts in which an episode ended.  Many more episodes
    than the evaluation's, but of the stochastic training policy."""
    rows = _progress(directory)
    rates: dict[str, float] = {}
    for key in _columns(rows):
        if key.startswith("cost/") and key.endswith("/violation_rate"):
            logged = [r[key] for r in rows if key in r]
            if logged:
                last = logged[-max(1, round(fraction * len(logged))):]
                rates[key[len("cost/"):-len("/violation_rate")]] = float(np.mean(last))
    return rates


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def load_runs(exp: Experiment, out: str | Path, required: tuple[str, ...] = (),
              problems: list[str] | None = None) -> list[tuple[MethodEntry, list[dict]]]:
    """Per method (config order), the ``eval.json`` of each finished seed, with the
    training wall time and training violation rates added; methods without one left out.
    An ``eval.json`` that is damaged, lacks a key of ``required`` or does not verify
    (:func:`ltlmon_rl.evaluation.read_evaluation`) counts as unfinished: left out, and
    the reason (one line naming the file and key) added to ``problems``."""
    from .atomic import DamagedFile
    from .evaluation import UnverifiedResult, read_evaluation

    out = Path(out)
    rows = []
    for entry in exp.methods:
        done, evals = [], []
        for seed in exp.seeds:
            path = run_dir(out, entry, seed) / "eval.json"
            if not path.exists():
                continue
            try:
                evals.append(read_evaluation(path, required))
            except (DamagedFile, UnverifiedResult) as error:
                if problems is not None:
                    problems.append(str(error))
                continue
            done.append(path.parent)
        for e, d in zip(evals, done):
            e["train_seconds"] = train_seconds(d)
            e["training_violation_rate"] = training_violation_rates(d)
        if evals:
            rows.append((entry, evals))
    return rows


def _rules(rows: list[tuple[MethodEntry, list[dict]]]) -> list[str]:
    rules: list[str] = []
    for _, evals in rows:
        for r in evals[0]["violation_rate"]:
            if r not in rules:
                rules.append(r)
    return rules


def _is_baseline_of(baseline: MethodEntry, method: MethodEntry, spec: str = "") -> bool:
    """Whether ``method`` (a PPO-LTL row) is tested against ``baseline``: every method
    that is not PPO-LTL, and for an ablation row (rules dropped, or the automaton state
    hidden) the full PPO-LTL rows that are otherwise trained alike (so that the test
    isolates what was left out).  ``spec`` is the experiment's: a row that names it is
    trained like one that names none."""
    if baseline.method != "ppo-ltl":
        return True
    alike = (baseline.algo, baseline.limits, baseline.spec or spec, baseline.shield) == (
        method.algo, method.limits, method.spec or spec, method.shield)
    return method.is_ablation() and not baseline.is_ablation() and alike


def comparisons(rows: list[tuple[MethodEntry, list[dict]]], rules: list[str],
                metrics: list[str], spec: str = "") -> list[dict]:
    """Welch tests over seeds of every PPO-LTL method against every other method
    (PPO, PPO-Lagrangian, the shields) and of each ablation row against the full
    PPO-LTL rows, on each rule's violation rate and on ``metrics``: per pair, the two
    means, their ratio and the p-value (:func:`ltlmon_rl.compare.welch_pair`).  ``spec``:
    the experiment's, which rows without their own use."""
    return [{"method": method.label, "baseline": baseline.label} | welch_pair(evals, base_evals, rules, metrics)
            for method, evals in rows if method.method == "ppo-ltl"
            for baseline, base_evals in rows if _is_baseline_of(baseline, method, spec)]


def _test_cell(test: dict) -> str:
    """``a vs b (×ratio, p=…)``; a ratio to a zero mean, or a p-value of one seed, is left out."""
    parts = [f"×{test['ratio']:.2f}"] if np.isfinite(test["ratio"]) else []
    parts += [f"p={test['p']:.3g}"] if np.isfinite(test["p"]) else []
    return f"{test['mean']:.3f} vs {test['baseline_mean']:.3f}" + (f" ({', '.join(parts)})" if parts else "")


def aggregate(exp: Experiment, out: str | Path) -> str:
    """``table.md``, ``results.csv`` and ``tests.json`` from the finished runs; returns the
    main table (Markdown).  Cells are the mean over seeds and its 95% Student-t interval."""
    import sys

    from .evaluation import SUMMARY_KEYS

    out = Path(out)
    problems: list[str] = []
    rows = load_runs(exp, out, SUMMARY_KEYS, problems)
    for problem in problems:       # counted as unfinished (a sweep evaluates it anew): not a silent gap
        print(f"ltlmon-rl: warning: {problem}; left out of the table", file=sys.stderr)
    rules = _rules(rows)
    extra = [k for k in PROGRESS if rows and k in rows[0][1][0]]
    header = ["method", "seeds", "steps", "train time (s)", "reward"] + [PROGRESS[k] for k in extra] + ["length", "cost"]
    header += [f"{r} viol." for r in rules] + [f"{r} λ" for r in rules]
    lines = [_row(header), "|" + "---|" * len(header)]
    training_header = ["method"] + [f"{r} viol." for r in rules]
    training_lines = [_row(training_header), "|" + "---|" * len(training_header)]
    records = []
    for entry, evals in rows:
        cells = [entry.label, str(len(evals)), str(min(e["train_steps"] for e in evals)),
                 t_cell([e["train_seconds"] for e in evals], digits=0),
                 t_cell([e["reward_mean"] for e in evals], digits=2)]
        cells += [t_cell([e.get(k) for e in evals]) for k in extra]
        cells += [t_cell([e["length_mean"] for e in evals], digits=0), t_cell([e["cost_mean"] for e in evals])]
        # a rule left out of training is measured all the same (eval.json's dropped_rules): marked †
        dropped = {r for e in evals for r in e.get("dropped_rules", ())}
        cells += [t_cell([e["violation_rate"].get(r) for e in evals]) + (" †" if r in dropped else "")
                  for r in rules]
        cells += [t_cell([e["lambda"].get(r) for e in evals], digits=2) for r in rules]
        lines.append(_row(cells))
        training = [t_cell([e["training_violation_rate"].get(r) for e in evals]) for r in rules]
        label = entry.label + (" (memoryless monitors)" if entry.method == "ppo-lag" else "")
        training_lines.append(_row([label] + training))
        records.append(dict(zip(header, cells)) | {f"{r} training viol.": t for r, t in zip(rules, training)})
    table = "\n".join(lines) + "\n"
    if problems:
        table += ("\nLeft out (their eval.json is damaged or does not verify; the experiment run again "
                  "evaluates them anew):\n\n" + "".join(f"- {problem}\n" for problem in problems))
    metrics = ["reward_mean"] + extra
    tests = comparisons(rows, rules, metrics, spec=exp.spec)
    test_keys = [f"{r} viol." for r in rules] + metrics
    names = [PROGRESS.get(k, k.replace("_mean", "")) for k in test_keys]
    test_lines = [_row(["PPO-LTL method", "vs"] + names), "|" + "---|" * (2 + len(test_keys))]
    for test in tests:
        test_lines.append(_row([test["method"], test["baseline"]]
                               + [_test_cell(test[k]) if k in test else "-" for k in test_keys]))
    episodes = {e["episodes"] for _, evals in rows for e in evals}
    own_specs = "".join(f", {entry.label} on {entry.spec}" for entry, _ in rows if entry.spec)
    (out / "table.md").write_text(
        f"# {exp.name}\n\n{exp.env}, spec {exp.spec}{own_specs}, budget {exp.steps} steps, seeds {exp.seeds}, "
        f"{'/'.join(map(str, sorted(episodes))) or exp.episodes} evaluation episodes per run.  Each cell: the mean "
        "over seeds of the per-run evaluation means, and its 95% Student-t interval.\n\n"
        + table
        + ("\n† the rule was left out of training (no cost, no automaton state): measured only; the cost "
           "column counts the rules trained on.\n"
           if any(e.get("dropped_rules") for _, evals in rows for e in evals) else "")
        + "\n## Tests\n\nWelch's t-test over seeds (two-sided), each PPO-LTL method against each other "
        "method, and each ablation row (a rule dropped, or the automaton state hidden) against the full "
        "PPO-LTL rows trained alike: "
        "the two means, their ratio and the p-value.\n\n" + "\n".join(test_lines) + "\n"
        + "\n## Violation rates in training\n\nThe share of episodes that broke each rule, in the last tenth "
        "of each run's rollouts (the stochastic training policy).  PPO-Lagrangian's monitors restart every "
        "step, so for it an episode counts if any single step looked bad on its own, even where the rule "
        "allows it (blue after green).\n\n"
        + "\n".join(training_lines) + "\n")
    (out / "tests.json").write_text(tests_json(tests))
    if records:
        with (out / "results.csv").open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(records[0]))
            writer.writeheader()
            writer.writerows(records)
    return table


def untimed(table_md: str) -> list[str]:
    """The lines of a ``table.md`` with the training time column cut out of its main table:
    what two trainings of the same runs must agree on (the time is a measurement)."""
    lines, column = [], None
    for line in table_md.splitlines():
        cells = line.split("|")
        if "train time (s)" in line:
            column = [c.strip() for c in cells].index("train time (s)")
        if column is not None and line.startswith("|"):
            cells = cells[:column] + cells[column + 1:]
        elif not line.startswith("|"):
            column = None
        lines.append("|".join(cells))
    return lines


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


def smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average over ``window`` points (fewer at the start): the per-rollout
    violation rates rest on a handful of episodes each."""
    if window <= 1:
        return values
    sums = np.cumsum(np.insert(values, 0, 0.0))
    counts = np.minimum(np.arange(1, len(values) + 1), window)
    return (sums[1:] - sums[np.maximum(0, np.arange(1, len(values) + 1) - window)]) / counts


def _curves(exp: Experiment, out: Path) -> dict[str, dict[str, list[tuple[np.ndarray, np.ndarray]]]]:
    """Logged curve -> method label -> one (steps, values) pair per finished seed (as in the
    tables: a run still training is left out)."""
    series: dict[str, dict[str, list[tuple[np.ndarray, np.ndarray]]]] = {}
    for entry in exp.methods:
        for seed in exp.seeds:
            if not (run_dir(out, entry, seed) / "eval.json").exists():
                continue
            rows = _progress(run_dir(out, entry, seed))
            steps = np.array([r["time/total_timesteps"] for r in rows])
            for key in _columns(rows):
                if key == "rollout/ep_rew_mean" or key.startswith(("cost/", "lagrange/")):
                    values = np.array([r.get(key, np.nan) for r in rows])
                    series.setdefault(key, {}).setdefault(entry.label, []).append((steps, values))
    return series


#: at most this many rules get panels (the driving spec has ten); the most violated ones
PLOTTED_RULES = 4


def _plotted_rules(rows) -> list[str]:
    """The rules worth a panel: those some run breaks in at least 5% of its evaluation
    episodes, the :data:`PLOTTED_RULES` most violated of them, in the spec's order (all
    rules when none is broken that often)."""
    rules = _rules(rows)
    worst = {r: max((e["violation_rate"].get(r) or 0.0 for _, evals in rows for e in evals), default=0.0)
             for r in rules}
    broken = sorted((r for r in rules if worst[r] >= 0.05), key=lambda r: -worst[r])[:PLOTTED_RULES]
    return [r for r in rules if r in broken] or rules[:PLOTTED_RULES]


def plot(exp: Experiment, out: str | Path) -> list[Path]:
    """``learning_curves.png`` (mean over seeds of the training reward, each rule's
    violation rate and λ against steps) and ``pareto.png`` (per rule, evaluation reward
    and task progress against the violation rate, one point per seed); the rules of
    :func:`_plotted_rules`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    colours = {entry.label: f"C{i}" for i, entry in enumerate(exp.methods)}
    series = _curves(exp, out)
    from .evaluation import SUMMARY_KEYS

    rows = load_runs(exp, out, SUMMARY_KEYS)   # every finished run's eval.json, read once for the rules and Pareto plot
    rules = _plotted_rules(rows)
    keys = ["rollout/ep_rew_mean"] + [f"cost/{r}/violation_rate" for r in rules] + [f"lagrange/{r}" for r in rules]
    keys = [k for k in keys if k in series]
    files = []
    if keys:
        columns = 1 + len(rules)
        grid_rows = -(-len(keys) // columns)
        fig, axes = plt.subplots(grid_rows, columns, figsize=(4.4 * columns, 3.3 * grid_rows), squeeze=False)
        for ax in axes.flat[len(keys):]:
            ax.axis("off")
        for ax, key in zip(axes.flat, keys):
            for label, curves in series[key].items():
                curve = mean_curve(curves)
                if curve is not None:
                    steps, values = curve
                    if not key.startswith("lagrange/"):   # multipliers move smoothly already
                        values = smooth(values, max(1, len(values) // 40))
                    ax.plot(steps, values, label=label, color=colours[label], lw=1.3)
            ax.set_xlabel("environment steps")
            ax.set_title({"rollout/ep_rew_mean": "training reward"}.get(
                key, key.replace("cost/", "").replace("/violation_rate", ": violation rate")
                .replace("lagrange/", "λ: ")), fontsize=9)
        axes[0][0].legend(fontsize="x-small")
        fig.suptitle(f"{exp.name}: mean over seeds (reward and violation rates: moving average over 1/40 of "
                     "the run)", fontsize=10)
        fig.tight_layout()
        files.append(out / "learning_curves.png")
        fig.savefig(files[-1], dpi=100)
        plt.close(fig)
    if rows:
        progress = next((k for k in ("goals_mean", "distance_mean") if k in rows[0][1][0]), None)
        metrics = ["reward_mean"] + ([progress] if progress else [])
        fig, axes = plt.subplots(len(metrics), len(rules), figsize=(4.5 * len(rules), 3.6 * len(metrics)),
                                 squeeze=False)
        for row, metric in enumerate(metrics):
            for col, rule in enumerate(rules):
                ax = axes[row][col]
                for entry, evals in rows:
                    points = [(e["violation_rate"][rule], e[metric]) for e in evals
                              if rule in e["violation_rate"] and metric in e]
                    if points:
                        x, y = zip(*points)
                        ax.scatter(x, y, color=colours[entry.label], label=entry.label, s=22, alpha=0.8)
                        ax.scatter([np.mean(x)], [np.mean(y)], color=colours[entry.label], marker="X", s=80,
                                   edgecolor="black", linewidth=0.6)
                ax.set_xlabel(f"{rule}: violation rate (evaluation)")
                ax.set_ylabel(metric.replace("_mean", " per episode"))
        axes[0][0].legend(fontsize="x-small")
        fig.suptitle(f"{exp.name}: one dot per seed, a cross per method mean", fontsize=10)
        fig.tight_layout()
        files.append(out / "pareto.png")
        fig.savefig(files[-1], dpi=100)
        plt.close(fig)
    return files
