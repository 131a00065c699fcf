"""Experiments (:mod:`.config`, :mod:`.running`, :mod:`.tables`, :mod:`.plots`, :mod:`.compare`,
:mod:`.statistics`, :mod:`.probes`): methods × seeds × budget, run in parallel, resumable, aggregated.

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
Student-t interval; Welch tests of each PPO-LTL or SAC-LTL method against the other methods,
and of ablation rows against the full PPO-LTL rows; the violation rates seen in the
last tenth of training), ``results.csv`` and ``tests.json``; ``plot`` draws
``learning_curves.png`` (reward, per-rule violation rate and λ against steps)
and ``pareto.png`` (reward and task progress against violations, per seed).
"""


from .config import Experiment, MethodEntry, run_dir, split_labels
from .plots import mean_curve, plot, smooth
from .running import jobs_of, run_experiment
from .tables import aggregate, comparisons, load_runs, train_seconds, training_violation_rates, untimed
from ..sweep.runner import RunFailed

__all__ = ["Experiment", "MethodEntry", "RunFailed", "aggregate", "comparisons", "jobs_of", "load_runs", "mean_curve",
           "plot", "run_dir", "run_experiment", "smooth", "split_labels", "train_seconds", "training_violation_rates", "untimed"]
