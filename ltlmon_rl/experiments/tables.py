"""An experiment's tables: ``table.md``, ``results.csv`` and ``tests.json`` from its finished runs."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

from ..registry import LTL_METHODS, METHODS
from ..runs.atomic import DamagedFile
from ..runs.evaluation import SUMMARY_KEYS, UnverifiedResult, read_evaluation
from ..runs.progress_log import read_progress
from .compare import PROGRESS, tests_json, welch_pair
from .config import ABLATION_SETTINGS, METHOD_KEYS, Experiment, MethodEntry, run_dir
from .statistics import t_cell


def run_progress(directory: Path) -> list[dict[str, float]]:
    """The rows of the run in ``directory``'s ``progress.csv`` (:func:`ltlmon_rl.runs.progress_log.read_progress`)."""
    return read_progress(directory / "progress.csv")


def logged_columns(rows: list[dict[str, float]]) -> list[str]:
    """Every column logged in any of ``rows``, in first-seen order."""
    return list(dict.fromkeys(key for row in rows for key in row))


def train_seconds(directory: Path) -> float | None:
    """Training wall time of a run from its SB3 log, or None when it was resumed
    (SB3's clock restarts with every ``learn`` call) or has no log."""
    log = directory / "train.log"
    if log.exists() and "resuming from" in log.read_text():
        return None
    rows = run_progress(directory)
    return rows[-1].get("time/time_elapsed") if rows else None


def training_violation_rates(directory: Path, fraction: float = 0.1) -> dict[str, float]:
    """Per rule, the mean of the violation rates logged per rollout (the share of
    the rollout's finished episodes that broke the rule) over the last
    ``fraction`` of the rollouts in which an episode ended.  Many more episodes
    than the evaluation's, but of the stochastic training policy."""
    rows = run_progress(directory)
    rates: dict[str, float] = {}
    for key in logged_columns(rows):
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
    (:func:`ltlmon_rl.runs.evaluation.read_evaluation`) counts as unfinished: left out, and
    the reason (one line naming the file and key) added to ``problems``."""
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


def rules_in(rows: list[tuple[MethodEntry, list[dict]]]) -> list[str]:
    rules: list[str] = []
    for _, evals in rows:
        for r in evals[0]["violation_rate"]:
            if r not in rules:
                rules.append(r)
    return rules


def _is_baseline_of(baseline: MethodEntry, method: MethodEntry, spec: str = "") -> bool:
    """Whether ``method`` (a PPO-LTL or SAC-LTL row, :data:`~ltlmon_rl.registry.LTL_METHODS`)
    is tested against ``baseline``: every method that is not one of those, and for an ablation row (rules dropped, or the automaton state
    hidden) the full PPO-LTL rows that are otherwise trained alike (so that the test
    isolates what was left out).  ``spec`` is the experiment's: a row that names it is
    trained like one that names none."""
    if baseline.method not in LTL_METHODS:
        return True
    def training(entry: MethodEntry) -> list:     # how a row is trained, less what an ablation leaves out
        return [entry.spec or spec if name == "spec" else getattr(entry, name) for name in METHOD_KEYS.values()
                if name not in ("method", *ABLATION_SETTINGS)]

    alike = training(baseline) == training(method)
    return method.is_ablation() and not baseline.is_ablation() and alike


def comparisons(rows: list[tuple[MethodEntry, list[dict]]], rules: list[str],
                metrics: list[str], spec: str = "") -> list[dict]:
    """Welch tests over seeds of every PPO-LTL (or SAC-LTL) method against every other method
    (PPO, PPO-Lagrangian, the shields) and of each ablation row against the full
    PPO-LTL rows, on each rule's violation rate and on ``metrics``: per pair, the two
    means, their ratio and the p-value (:func:`ltlmon_rl.experiments.compare.welch_pair`).  ``spec``:
    the experiment's, which rows without their own use."""
    return [{"method": method.label, "baseline": baseline.label} | welch_pair(evals, base_evals, rules, metrics)
            for method, evals in rows if method.method in LTL_METHODS
            for baseline, base_evals in rows if _is_baseline_of(baseline, method, spec)]


def limit_lines(rows: list[tuple[MethodEntry, list[dict]]], rules: list[str]) -> list[str]:
    """The ``table.md`` section on the constraints: per method and rule, the limit d_k, in
    how many seeds the evaluation's cost per episode met it, and in how many the
    multiplier ended at its cap (a Lagrangian at its cap no longer enforces the limit).
    Evaluations written before ``eval.json`` recorded its limits give ``-``."""
    header = ["method"] + [f"{r} {what}" for r in rules for what in ("limit", "met", "λ at cap")]
    lines = [_row(header), "|" + "---|" * len(header)]
    for entry, evals in rows:
        cells = [entry.label]
        for r in rules:
            limits = {e["limits"][r] for e in evals if r in e.get("limits", {})}
            if len(limits) != 1 or any(r not in e.get("limits", {}) for e in evals):
                cells += ["-", "-", "-"]
                continue
            limit = limits.pop()
            met = sum(e["rule_cost"][r] <= limit for e in evals)
            trained = [e for e in evals if r in e["lambda"] and "lambda_max" in e]
            capped = sum(e["lambda"][r] >= e["lambda_max"] for e in trained)
            cells += [f"{limit:g}", f"{met}/{len(evals)}",
                      f"{capped}/{len(trained)}" if trained and METHODS[entry.method].lagrangian else "-"]
        lines.append(_row(cells))
    return lines


def _test_cell(test: dict) -> str:
    """``a vs b (×ratio, p=…)``; a ratio to a zero mean, or a p-value of one seed, is left out."""
    parts = [f"×{test['ratio']:.2f}"] if np.isfinite(test["ratio"]) else []
    parts += [f"p={test['p']:.3g}"] if np.isfinite(test["p"]) else []
    return f"{test['mean']:.3f} vs {test['baseline_mean']:.3f}" + (f" ({', '.join(parts)})" if parts else "")


def aggregate(exp: Experiment, out: str | Path) -> str:
    """``table.md``, ``results.csv`` and ``tests.json`` from the finished runs; returns the
    main table (Markdown).  Cells are the mean over seeds and its 95% Student-t interval."""
    out = Path(out)
    problems: list[str] = []
    rows = load_runs(exp, out, SUMMARY_KEYS, problems)
    for problem in problems:       # counted as unfinished (a sweep evaluates it anew): not a silent gap
        print(f"ltlmon-rl: warning: {problem}; left out of the table", file=sys.stderr)
    rules = rules_in(rows)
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
    test_lines = [_row(["LTL method", "vs"] + names), "|" + "---|" * (2 + len(test_keys))]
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
        + "\n## Tests\n\nWelch's t-test over seeds (two-sided), each PPO-LTL or SAC-LTL method against each other "
        "method, and each ablation row (a rule dropped, or the automaton state hidden) against the full "
        "PPO-LTL rows trained alike: "
        "the two means, their ratio and the p-value.\n\n" + "\n".join(test_lines) + "\n"
        + "\n## Violation rates in training\n\nThe share of episodes that broke each rule, in the last tenth "
        "of each run's rollouts (the stochastic training policy).  PPO-Lagrangian's monitors restart every "
        "step, so for it an episode counts if any single step looked bad on its own, even where the rule "
        "allows it (blue after green).\n\n"
        + "\n".join(training_lines) + "\n"
        + "\n## Constraint limits\n\nPer rule, its limit d_k on the cost per episode, in how many seeds the "
        "evaluation's mean cost per episode met it, and in how many the multiplier ended at its cap "
        "(lambda_max), where it no longer enforces the limit.\n\n" + "\n".join(limit_lines(rows, rules)) + "\n")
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


