"""The ``ltlmon-rl`` command line (also ``python -m ltlmon_rl``): ``train``, ``eval``, ``experiment``,
``compare``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from ltlmon import LTLError

from .experiments import Experiment, RunFailed, aggregate, plot, run_experiment, split_labels
from .experiments.compare import compare_rows, format_comparison, load_row, tests_json
from .runs.config import add_run_arguments, config_from_args
from .runs.evaluation import MANUAL_EVAL, evaluate, format_table, plain_eval_stem, save_evaluation
from .runs.paths import check_inside
from .runs.training import TrainingInterrupted, train
from .sweep.backends import make_backend


UNSAFE_HELP = ("load model.zip with stable-baselines3's own loader, which unpickles objects from the file "
               "(runs any code a crafted file holds): only for trusted models saved before safe loading")

def _at_least(value: int | None, least: int, flag: str) -> None:
    """Refuse ``flag``'s ``value`` below ``least`` (None: not given), as one line naming the flag."""
    if value is not None and value < least:
        what = "positive" if least == 1 else f"{least} or more"
        raise ValueError(f"{flag} must be {what}, not {value}")


def _writable_folder(path: Path, flag: str) -> Path:
    """``path`` as an output folder (created): a one-line error when it is a file or cannot be made."""
    if path.exists() and not path.is_dir():
        raise ValueError(f"{flag} {path}: not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValueError(f"{flag} {path}: cannot create the folder: {error.strerror or error}") from None
    return path


def cmd_train(args: argparse.Namespace) -> int:
    for value, least, flag in ((args.checkpoint_every, 0, "--checkpoint-every"), (args.threads, 1, "--threads")):
        _at_least(value, least, flag)
    config = config_from_args(args)      # the run's own flags, from RunConfig's schema
    print(f"training {config.method} on {config.env} for {config.steps} steps (seed {config.seed}) -> {args.out}")
    try:
        train(config, args.out, resume=args.resume, checkpoint_every=args.checkpoint_every, threads=args.threads,
              tensorboard=args.tensorboard, unsafe_load=args.unsafe_load)
    except TrainingInterrupted as stop:
        print(f"ltlmon-rl: {stop}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:       # outside the training loop
        print("ltlmon-rl: interrupted while setting up or saving; nothing new saved", file=sys.stderr)
        return 130
    print(f"saved {Path(args.out) / 'model.zip'}")
    return 0


def cmd_eval(args: argparse.Namespace) -> int:
    _at_least(args.episodes, 1, "--episodes")
    result = evaluate(args.run_dir, episodes=args.episodes, deterministic=not args.stochastic,
                      policy="random" if args.random else "model", unsafe_load=args.unsafe_load)
    print(format_table(result))
    stem = "eval-random" if args.random else plain_eval_stem(args.run_dir)
    path = save_evaluation(args.run_dir, result, stem)
    if stem != "eval":
        print(f"wrote {path}" + (" (the sweep's eval.json is kept: its figures are the experiment's)"
                                 if stem == MANUAL_EVAL else ""))
    return 0


def cmd_experiment(args: argparse.Namespace) -> int:
    _at_least(args.jobs, 1, "--jobs")
    _at_least(args.cpus_per_run, 1, "--cpus-per-run")
    if args.out is not None and Path(args.out).exists() and not Path(args.out).is_dir():
        raise ValueError(f"--out {args.out}: not a directory")
    backend = make_backend(args.backend, jobs=args.jobs, address=args.address, cpus_per_run=args.cpus_per_run)
    if not args.aggregate_only:
        backend.warm_up()      # Ray starts while the experiment is loaded and its runs looked up
    exp = Experiment.load(args.config)
    if args.out:
        out = Path(args.out)
    else:   # the name is a plain name (checked at load): results/<name> stays in results/
        out = Path("results") / exp.name
        check_inside(out, "results", "the experiment's folder")
    _writable_folder(out, "--out")
    failed = None
    if not args.aggregate_only:
        try:
            run_experiment(exp, out, labels=split_labels(args.methods, exp) if args.methods else None, backend=backend,
                           force=args.force, cache=not args.no_cache)
        except RunFailed as failure:     # the finished runs still make a table
            failed = failure
        except KeyboardInterrupt:
            print("ltlmon-rl: interrupted; the running runs saved checkpoints: run the same command again to "
                  "resume", file=sys.stderr)
            return 130
    print(aggregate(exp, out))
    for path in plot(exp, out):
        print(f"wrote {path}")
    if failed is not None:
        print(f"ltlmon-rl: {failed}", file=sys.stderr)
        return 1
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    if args.json and Path(args.json).is_dir():
        raise ValueError(f"--json {args.json}: is a directory; give a file name")
    row, baselines = load_row(args.row), [load_row(b) for b in args.baselines]
    tests = compare_rows(row, baselines)
    print(format_comparison(row, baselines, tests), end="")
    if args.json:
        try:
            Path(args.json).write_text(tests_json(tests))
        except OSError as error:
            raise ValueError(f"--json {args.json}: cannot write: {error.strerror or error}") from None
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ltlmon-rl", description="PPO-LTL and baselines on LTL-constrained envs.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("train", help="train a policy", description="Train one method on one environment.")
    add_run_arguments(p)         # one flag per RunConfig field (ltlmon_rl.runs.config.Option)
    p.add_argument("--out", required=True, help="run directory")
    p.add_argument("--resume", action="store_true", help="continue from the run directory's model or checkpoint")
    p.add_argument("--unsafe-load", action="store_true", help=UNSAFE_HELP)
    p.add_argument("--checkpoint-every", type=int, default=0, metavar="STEPS", help="save a checkpoint every STEPS")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1: faster on 2 cores)")
    p.add_argument("--tensorboard", action="store_true", help="also write TensorBoard logs (progress.csv always)")
    p.set_defaults(run=cmd_train)
    p = sub.add_parser("experiment", help="run an experiment config (methods × seeds), then tables and plots",
                       description="Train and evaluate every method and seed of an experiment config that is "
                                   "not finished yet (resumable), then write table.md, results.csv and plots.")
    p.add_argument("config", help="experiment TOML (see ltlmon_rl/experiments/__init__.py)")
    p.add_argument("--out", help="results directory (default results/<name>)")
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local: processes on this machine (default); ray: Ray tasks (pip install 'ltlmon[cluster]')")
    p.add_argument("--address", metavar="auto|HOST:PORT",
                   help="--backend ray: the cluster to join (default: start a Ray in this process with "
                        "--jobs × --cpus-per-run CPUs)")
    p.add_argument("--jobs", type=int, default=2,
                   help="runs in parallel on the local backend, or the in-process Ray's CPUs (default 2)")
    p.add_argument("--cpus-per-run", type=int, default=1, metavar="N",
                   help="CPUs (Ray num_cpus) and torch threads per run (default 1)")
    p.add_argument("--force", action="store_true",
                   help="retrain the selected runs from scratch, even finished or cached ones")
    p.add_argument("--no-cache", action="store_true",
                   help="do not reuse runs finished with the same configuration in other experiment folders")
    p.add_argument("--aggregate-only", action="store_true", help="only rebuild the table and plots")
    p.add_argument("--methods", metavar="LABEL,...",
                   help="train only these methods (labels of the config), e.g. to run the cheap ones first")
    p.set_defaults(run=cmd_experiment)
    p = sub.add_parser("compare", help="Welch tests between rows of any result folders",
                       description="Test one row (a method's finished seeds in a results folder) against "
                                   "others, e.g. a control from another experiment with the same setup: "
                                   "means over seeds with 95% intervals, ratios and Welch's p-values.")
    p.add_argument("row", metavar="FOLDER/LABEL", help="the row tested, e.g. results/driving-main/PPO-LTL")
    p.add_argument("baselines", nargs="+", metavar="FOLDER/LABEL", help="the rows it is tested against")
    p.add_argument("--json", metavar="FILE", help="also write the tests as JSON (the layout of tests.json)")
    p.set_defaults(run=cmd_compare)
    p = sub.add_parser("eval", help="evaluate a trained run", description="Evaluate a run; writes eval.json/csv.")
    p.add_argument("run_dir", metavar="RUN", help="run directory (from train --out)")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--stochastic", action="store_true", help="sample actions instead of the greedy policy")
    p.add_argument("--unsafe-load", action="store_true", help=UNSAFE_HELP)
    p.add_argument("--random", action="store_true",
                   help="uniformly random actions instead of the trained policy (a baseline; "
                        "writes eval-random.json)")
    p.set_defaults(run=cmd_eval)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ltlmon-rl``."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (LTLError, ValueError, FileNotFoundError) as err:
        print(f"ltlmon-rl: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
