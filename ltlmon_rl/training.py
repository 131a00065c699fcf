"""Training and evaluation runs: the methods of the paper (:data:`ltlmon_rl.registry.METHODS`) on one entry point.

A run is a :class:`RunConfig`: environment, method, spec, budget, seed, and
a training preset (:func:`ltlmon_rl.registry.load_preset`: number of envs,
vectorisation, observation/reward normalisation, PPO hyperparameters) with
per-run overrides.  Every method trains through the same code path
(:class:`ltlmon_rl.algos.PPOLagrangian`, the same preset and advantage
processing); they differ only in what :class:`ltlmon_rl.registry.Method` names.

The training envs: each sub-env reports its labels in ``info["labels"]``,
a ``DummyVecEnv`` or ``SubprocVecEnv`` (preset ``vec_env``) steps them,
``VecNormalize`` normalises their observations and rewards, and one
:class:`ltlmon_rl.VecLTLCostWrapper` steps every rule's monitor for all of
them in numpy (and appends the monitors' one-hot states, unscaled).
The shielded methods need the monitors inside each env (their lookahead
steps a copy of it), so there each sub-env has its own
:class:`ltlmon_rl.LTLCostWrapper` and shield.

A run directory holds ``config.json``, ``model.zip``, ``normalize.json``
(VecNormalize's statistics, applied frozen by :func:`ltlmon_rl.evaluation.evaluate`),
``progress.csv`` (SB3's logger: rewards, per-rule episode costs and violation
rates, multipliers, losses), TensorBoard logs with ``tensorboard=True``,
and ``checkpoints/``.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any


from .registry import ENVS, METHODS, default_spec, load_preset, resolve_spec
from .run_lock import run_lock
from .normalization import FILE as NORMALIZE_FILE

VEC_ENVS = ("dummy", "subproc")


@dataclass
class RunConfig:
    """Everything needed to rebuild a run's environments and algorithm.

    ``preset``: a shipped preset name or a TOML path (default: the env's).
    ``n_envs``, ``vec_env``, ``normalize`` and ``algo`` override the preset's
    values (``algo`` and ``normalize`` key by key).
    """

    env: str
    method: str
    spec: str = ""
    steps: int = 20_000
    seed: int = 0
    n_envs: int | None = None
    algo: dict[str, Any] = field(default_factory=dict)
    limits: dict[str, float] = field(default_factory=dict)  # override the spec's rule limits
    drop_rules: list[str] = field(default_factory=list)     # ablations: rules left out
    shield: dict[str, Any] = field(default_factory=dict)    # ppo-shield / ppo-mask: horizon, samples
    observe_automaton: bool | None = None  # ablations: override the method's choice (None: the method's)
    preset: str | None = None
    vec_env: str | None = None
    normalize: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.spec and self.env in ENVS:
            self.spec = str(default_spec(self.env))

    def validate(self) -> None:
        if self.env not in ENVS:
            raise ValueError(f"unknown env {self.env!r}; expected one of {', '.join(ENVS)}")
        if self.method not in METHODS:
            raise ValueError(f"unknown method {self.method!r}; expected one of {', '.join(METHODS)}")
        if self.steps <= 0:
            raise ValueError(f"steps must be positive, not {self.steps}")
        if self.n_envs is not None and self.n_envs <= 0:
            raise ValueError(f"n_envs must be positive, not {self.n_envs}")
        if self.seed < 0:
            raise ValueError(f"seed must be 0 or more, not {self.seed}")
        if self.vec_env is not None and self.vec_env not in VEC_ENVS:
            raise ValueError(f"unknown vec_env {self.vec_env!r}; expected one of {', '.join(VEC_ENVS)}")
        allowed = set(METHODS[self.method].shield_options)
        unknown = sorted(set(self.shield) - allowed)
        if unknown:
            raise ValueError(f"shield options {unknown} do not apply to {self.method}"
                             + (f"; it takes {sorted(allowed)}" if allowed else ""))
        unknown = sorted(set(self.normalize) - {"observations", "reward", "clip_obs", "clip_reward"})
        if unknown:
            raise ValueError(f"unknown normalize options {unknown}; expected observations, reward, clip_obs, "
                             "clip_reward")
        if self.observe_automaton is not None and not isinstance(self.observe_automaton, bool):
            raise ValueError(f"observe_automaton must be true or false, not {self.observe_automaton!r}")
        if self.observe_automaton and METHODS[self.method].shield:
            # a shield's monitors live inside each env, under VecNormalize, which would scale the one-hot
            raise ValueError(f"observe_automaton does not apply to {self.method} (its monitors sit under the "
                             "observation normalisation)")
        check_algo_options(self.algo)

    def observes_automaton(self) -> bool:
        """Whether the policy sees the monitors' states: the method's choice unless overridden."""
        return _observes_automaton(self.method, self.observe_automaton)

    def settings(self) -> "Settings":
        """The preset with this run's overrides applied."""
        preset = load_preset(self.preset or ENVS[self.env].preset)
        normalize = {"observations": False, "reward": False, "clip_obs": 10.0, "clip_reward": 10.0,
                     **preset.get("normalize", {}), **self.normalize}
        return Settings(n_envs=int(self.n_envs or preset.get("n_envs", 1)),
                        vec_env=self.vec_env or preset.get("vec_env", "dummy"),
                        normalize=normalize, algo={**preset.get("algo", {}), **self.algo})


#: the JSON types of each key of a run's ``config.json`` (None: the key may be null)
_CONFIG_TYPES: dict[str, tuple[type | None, ...]] = {
    "env": (str,), "method": (str,), "spec": (str,), "steps": (int,), "seed": (int,), "n_envs": (int, None),
    "algo": (dict,), "limits": (dict,), "drop_rules": (list,), "shield": (dict,),
    "observe_automaton": (bool, None), "preset": (str, None), "vec_env": (str, None), "normalize": (dict,)}


_JSON_NAMES = {str: "a string", int: "an integer", dict: "an object", list: "a list", bool: "true or false",
               None: "null"}


def read_config_data(run: str | Path) -> dict[str, Any]:
    """The checked contents of ``run``'s ``config.json``: a JSON object with ``env`` and
    ``method`` and only :class:`RunConfig`'s keys, each of its type; anything else is a
    ``ValueError`` naming the file and the key (a missing file: ``FileNotFoundError``)."""
    path = Path(run) / "config.json"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file ({run} is not a run directory: "
                                "train one with ltlmon-rl train --out)") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"{path}: cannot read: {getattr(error, 'strerror', None) or error}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: invalid JSON: {error}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a JSON object (the run's settings), not {type(data).__name__}")
    for key in ("env", "method"):
        if key not in data:
            raise ValueError(f"{path}: missing key {key!r}")
    for key, value in data.items():
        if key not in _CONFIG_TYPES:
            raise ValueError(f"{path}: unknown key {key!r}; expected one of {', '.join(_CONFIG_TYPES)}")
        kinds = _CONFIG_TYPES[key]
        if not ((value is None and None in kinds) or any(
                k is not None and isinstance(value, k) and not (isinstance(value, bool) and k is int)
                for k in kinds)):
            names = " or ".join(_JSON_NAMES[k] for k in kinds)
            raise ValueError(f"{path}: {key} must be {names}, not {value!r}")
    if data["env"] not in ENVS:
        raise ValueError(f"{path}: env {data['env']!r} is not one of {', '.join(ENVS)}")
    if data["method"] not in METHODS:
        raise ValueError(f"{path}: method {data['method']!r} is not one of {', '.join(METHODS)}")
    return data


def read_config(run: str | Path) -> "RunConfig":
    """``run``'s ``config.json`` as a :class:`RunConfig` (checked: :func:`read_config_data`)."""
    return RunConfig(**read_config_data(run))


def _observes_automaton(method: str | None, override: bool | None) -> bool | None:
    """The override, or where there is none the choice of ``method`` (None for an unknown one)."""
    if override is None and method in METHODS:
        return METHODS[method].observe_automaton
    return override


def differing_settings(stored: dict[str, Any], config: RunConfig, keys: tuple[str, ...]) -> list[str]:
    """Which of ``keys`` differ between a run's stored ``config.json`` and ``config``.
    ``observe_automaton`` is compared by its effective value, so that leaving it out
    (the method's choice, as in run folders older than the option) equals naming it."""
    def effective(values: dict[str, Any], key: str):
        if key == "observe_automaton":
            return _observes_automaton(values.get("method"), values.get(key))
        return values.get(key)

    wanted = asdict(config)
    return sorted(k for k in keys if effective(stored, k) != effective(wanted, k))


#: what a saved model was built for: resuming it under another of these is refused
#: (another observation, another set of costs), where algo options may change on resume
MODEL_SETTINGS = ("env", "method", "drop_rules", "observe_automaton")


@dataclass(frozen=True)
class Settings:
    """A run's effective training settings (preset plus overrides)."""

    n_envs: int
    vec_env: str
    normalize: dict[str, Any]
    algo: dict[str, Any]


def base_env(name: str, seed: int | None = None):
    """The bare, self-labelling environment called ``name``."""
    return ENVS[name].make(seed)


def fallback_action(env_name: str, env=None):
    """The fixed safe action of ppo-mask: stop (Zones), brake (driving), step left (grid world)."""
    if env is None:
        env = base_env(env_name)
    return ENVS[env_name].fallback(env)


def rules_of(config: RunConfig):
    """The spec's rules without ``config.drop_rules``, with ``config.limits`` overriding limits."""
    from ltlmon import load_spec

    rules = load_spec(resolve_spec(config.spec)).rules
    unknown = sorted((set(config.limits) | set(config.drop_rules)) - {r.name for r in rules})
    if unknown:
        raise ValueError(f"limits or drops given for unknown rules {unknown}; rules: {[r.name for r in rules]}")
    kept = [r for r in rules if r.name not in config.drop_rules]
    if not kept:
        raise ValueError("every rule of the spec was dropped")
    return [replace(r, limit=float(config.limits[r.name])) if r.name in config.limits else r for r in kept]


def dropped_rules(config: RunConfig):
    """The spec's rules that ``config.drop_rules`` leaves out of training (in spec order):
    what an ablation's evaluation still measures."""
    from ltlmon import load_spec

    return [r for r in load_spec(resolve_spec(config.spec)).rules if r.name in config.drop_rules]


def make_env(config: RunConfig, rank: int = 0, evaluation: bool = False, rules=None):
    """One environment for ``config`` with its own :class:`LTLCostWrapper` (and shield).
    With ``evaluation`` the costs are the monitors' true costs whatever the method
    trained on (ppo-lag trains on memoryless costs but is judged, like every method, by
    the rules)."""
    from stable_baselines3.common.monitor import Monitor

    from .shield import MaskWrapper, ShieldWrapper
    from .wrapper import LTLCostWrapper

    method = METHODS[config.method]
    env = base_env(config.env, seed=config.seed + rank)
    env = LTLCostWrapper(env, rules or rules_of(config), observe_automaton=config.observes_automaton(),
                         memoryless=method.memoryless_costs and not evaluation)
    if method.shield == "shield":
        env = ShieldWrapper(env, seed=config.seed + rank, fallback=fallback_action(config.env, env),
                            **config.shield)
    elif method.shield == "mask":
        env = MaskWrapper(env, fallback=fallback_action(config.env, env), **config.shield)
    env.reset(seed=config.seed + rank)
    return Monitor(env)


def _labelled_env(config: RunConfig, rank: int):
    from stable_baselines3.common.monitor import Monitor

    # The built-in envs report their labels in info themselves (ltlmon_rl.registry.EnvEntry),
    # so no LabelInfoWrapper: its extra layer cost ~9 us of a ~70 us Zones step.
    env = base_env(config.env, seed=config.seed + rank)
    env.reset(seed=config.seed + rank)
    return Monitor(env)


def make_vec_env(config: RunConfig, settings: "Settings | None" = None, normalize: bool = True):
    """The training VecEnv of ``config`` (see the module docstring), normalised per the
    preset unless ``normalize`` is false.  ``VecNormalize`` sees the environment's own
    observations; the monitors' one-hot states are appended after it, unscaled."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    from .vec_wrapper import VecLTLCostWrapper

    settings = settings or config.settings()
    method = METHODS[config.method]
    rules = rules_of(config)
    cls = SubprocVecEnv if settings.vec_env == "subproc" and settings.n_envs > 1 else DummyVecEnv
    if method.shield:  # the shields look ahead on each env's own monitors
        venv = cls([lambda rank=rank: make_env(config, rank, rules=rules) for rank in range(settings.n_envs)])
    else:
        venv = cls([lambda rank=rank: _labelled_env(config, rank) for rank in range(settings.n_envs)])
    norm = settings.normalize
    if normalize and (norm["observations"] or norm["reward"]):
        venv = VecNormalize(venv, norm_obs=norm["observations"], norm_reward=norm["reward"],
                            clip_obs=norm["clip_obs"], clip_reward=norm["clip_reward"],
                            gamma=settings.algo.get("gamma", 0.99))
    if not method.shield:
        # outside VecNormalize: the one-hot automaton state reaches the policy as it is (a
        # rarely visited state would otherwise be scaled to +-clip_obs), and the costs are
        # the monitors' own
        venv = VecLTLCostWrapper(venv, rules, observe_automaton=config.observes_automaton(),
                                 memoryless=method.memoryless_costs, info_dicts=False)
    return venv


def build_model(config: RunConfig, env=None):
    """A fresh :class:`~ltlmon_rl.algos.PPOLagrangian` for ``config`` on its training VecEnv
    (:func:`make_vec_env`, or ``env``), as :func:`train` builds it."""
    config.validate()
    settings = config.settings()
    return _algorithm(config, settings, env if env is not None else make_vec_env(config, settings))


#: options of PPOLagrangian that the training entry points set themselves
_SET_BY_TRAINING = {"policy", "env", "rules", "lagrangian", "verbose", "_init_setup_model", "tensorboard_log"}


#: options that also take one value per rule, as ``{rule: value}`` or a list in rule order
_PER_RULE = {"lambda_lr", "lambda_init"}


def algo_options() -> dict[str, Any]:
    """The options ``--algo KEY=VALUE`` accepts (PPOLagrangian's and SB3 PPO's keyword
    arguments) with their defaults (``inspect.Parameter.empty`` where there is none)."""
    import inspect

    from stable_baselines3 import PPO

    from .algos import PPOLagrangian

    options: dict[str, Any] = {}
    for cls in (PPO, PPOLagrangian):
        for name, parameter in inspect.signature(cls.__init__).parameters.items():
            if parameter.kind is parameter.KEYWORD_ONLY or parameter.kind is parameter.POSITIONAL_OR_KEYWORD:
                options[name] = parameter.default
    return {k: v for k, v in options.items() if k != "self" and k not in _SET_BY_TRAINING}


def check_algo_options(algo: dict[str, Any]) -> None:
    """Reject unknown algorithm options (with a close-match hint) and values of the wrong
    kind for a numeric or boolean option, before any env is built."""
    import difflib

    known = algo_options()
    for key, value in algo.items():
        if key not in known:
            close = difflib.get_close_matches(key, known, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; options: {', '.join(sorted(known))}"
            raise ValueError(f"unknown algorithm option {key!r}{hint}")
        default = known[key]
        if key in _PER_RULE and isinstance(value, (dict, list)):
            continue     # one value per rule: checked against the rules when the model is built
        if isinstance(default, bool) and not isinstance(value, bool):
            raise ValueError(f"algorithm option {key}: expected true or false, not {value!r}")
        if isinstance(default, (int, float)) and not isinstance(default, bool) and (
                isinstance(value, bool) or not isinstance(value, (int, float))):
            raise ValueError(f"algorithm option {key}: expected a number, not {value!r}")


def _algorithm(config: RunConfig, settings: Settings, env):
    from .algos import PPOLagrangian

    kwargs = dict(settings.algo)
    kwargs.setdefault("seed", config.seed)
    try:
        return PPOLagrangian("MlpPolicy", env, lagrangian=METHODS[config.method].lagrangian, verbose=0, **kwargs)
    except TypeError as error:  # an unknown --algo option: name it
        raise ValueError(f"bad algorithm option: {error}") from None


class _Progress:
    """A quiet progress line every 10% of the run (no tqdm dependency)."""

    def __init__(self, total: int, start: int):
        from stable_baselines3.common.callbacks import BaseCallback

        outer = self

        class Callback(BaseCallback):
            def _on_step(self) -> bool:
                outer.report(self.num_timesteps)
                return True

        self.total, self.start_steps, self.start = total, start, time.time()
        self.next = start + (total - start) / 10
        self.callback = Callback()

    def report(self, steps: int) -> None:
        if steps >= self.next:
            rate = (steps - self.start_steps) / max(time.time() - self.start, 1e-9)
            print(f"  {steps}/{self.total} steps ({100 * steps / self.total:.0f}%), {rate:.0f} steps/s", flush=True)
            self.next += (self.total - self.start_steps) / 10


def save_run(model, path: Path) -> Path:
    """Save ``model`` to ``path`` and, when its env normalises, the statistics: as one unit
    (:mod:`ltlmon_rl.atomic`).  The zip, its ``ltlmon.json`` and the statistics (a member,
    :data:`ltlmon_rl.normalization.MEMBER`) are written under a temporary name that is
    renamed into place last, so that a kill at any moment leaves the previous save or the
    complete new one; the statistics' file beside the zip (``normalize.json``, what older
    readers look for) is replaced just before."""
    from stable_baselines3.common.vec_env import unwrap_vec_normalize

    from .atomic import atomic_path
    from .model_io import write_stats_member
    from .normalization import save_stats, stats_of

    path.parent.mkdir(parents=True, exist_ok=True)
    normalizer = unwrap_vec_normalize(model.get_env())
    with atomic_path(path, suffix=".zip") as partial:      # SB3 would add .zip to another suffix
        model.save(partial)
        if normalizer is not None:
            write_stats_member(partial, stats_of(normalizer))
            save_stats(normalizer, _stats_of(path))
    return path


def checkpoint_path(directory: Path, steps: int) -> Path:
    """Where the checkpoint of ``steps`` lies in ``directory`` (what :func:`resume_source` looks for)."""
    return directory / f"model_{steps}_steps.zip"


def _checkpoint_callback(every: int, directory: Path):
    """Saves ``model_<N>_steps.zip`` and, with normalisation, ``normalize_<N>_steps.json`` every ``every`` steps."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Checkpoint(BaseCallback):
        def __init__(self):
            super().__init__()
            self.next = None

        def _on_step(self) -> bool:
            if self.next is None:
                self.next = (self.num_timesteps // every + 1) * every
            if self.num_timesteps >= self.next:
                save_run(self.model, checkpoint_path(directory, self.num_timesteps))
                self.next += every
            return True

    return Checkpoint()


def train(config: RunConfig, out: str | Path, resume: bool = False, checkpoint_every: int = 0,
          threads: int = 1, quiet: bool = False, tensorboard: bool = False, callback=None,
          unsafe_load: bool = False):
    """Train ``config`` into the run directory ``out``; returns the model.

    ``tensorboard``: also write TensorBoard logs (off by default: importing it costs
    about 1.3 s of CPU, 7% of a 60k-step Zones run).  ``callback``: an extra SB3
    callback (e.g. a timer).  ``resume`` loads the newest save without unpickling
    (:func:`ltlmon_rl.model_io.load_model`) unless ``unsafe_load``.  The run directory
    is locked while training (:mod:`ltlmon_rl.run_lock`): a second trainer of the same
    directory is refused."""
    config.validate()
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: not a directory")
    out.mkdir(parents=True, exist_ok=True)
    with run_lock(out):
        return _train(config, out, resume, checkpoint_every, threads, quiet, tensorboard, callback, unsafe_load)


def _train(config: RunConfig, out: Path, resume: bool, checkpoint_every: int, threads: int, quiet: bool,
           tensorboard: bool, callback, unsafe_load: bool):
    import torch
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import unwrap_vec_normalize

    from .model_io import load_model, saved_stats
    from .normalization import load_stats

    from .atomic import remove_partials, write_json_atomic

    settings = config.settings()
    torch.set_num_threads(threads)  # 2 threads made SB3 PPO ~5x slower on 2 cores
    for folder in (out, out / "checkpoints"):      # what a killed save left (we hold the lock: no writer)
        remove_partials(folder, ("model", "normalize", "config.json", "settings.json"))
    source, skipped = None, []
    if resume:
        needs_stats = bool(settings.normalize["observations"] or settings.normalize["reward"])
        source = resume_source(out, unsafe=unsafe_load, needs_stats=needs_stats, skipped=skipped)
        for reason in skipped:      # the newest readable, complete save wins; the others say why not
            print(f"--resume: skipping {reason}", file=sys.stderr, flush=True)
        if source is None:
            raise FileNotFoundError(f"--resume: {out} has no " + ("readable, complete " if skipped else "")
                                    + "model.zip or checkpoint to resume from")
    if resume and (out / "config.json").exists():
        changed = differing_settings(read_config_data(out), config, MODEL_SETTINGS)
        if changed:
            raise ValueError(f"--resume: {out} was trained with other settings ({', '.join(changed)} "
                             "differ); give the same ones, or train into another directory")
    write_json_atomic(out / "config.json", asdict(config))
    write_json_atomic(out / "settings.json", asdict(settings))
    env = make_vec_env(config, settings)
    model_path = out / "model.zip"
    done = 0
    if resume and source is not None:
        model = load_model(source, env, config, settings=settings, unsafe=unsafe_load)
        done = model.num_timesteps
        normalizer = unwrap_vec_normalize(env)
        if normalizer is not None:
            stats = saved_stats(source)
            if stats is None:
                raise FileNotFoundError(f"{_stats_of(source)}: the normalisation statistics of {source.name} are "
                                        "missing; cannot resume a normalised run without them")
            load_stats(normalizer, *stats)
        if not quiet:
            print(f"resuming from {source.name} at {done} steps")
    else:
        model = build_model(config, env)
    formats = ["csv", "tensorboard"] if tensorboard else ["csv"]
    earlier = _logged_rows(out / "progress.csv", done) if done else []
    model.set_logger(configure(str(out), formats))
    _replay(model.logger, earlier)
    rollout = model.n_steps * model.n_envs
    total = done + max(0, math.ceil((config.steps - done) / rollout)) * rollout
    if not quiet and total != config.steps and total > done:
        print(f"  the budget rounds up to whole rollouts of {rollout} steps: {total} steps")
    callbacks = [callback] if callback is not None else []
    if checkpoint_every:
        callbacks.append(_checkpoint_callback(checkpoint_every, out / "checkpoints"))
    if not quiet:
        callbacks.append(_Progress(total, done).callback)
    if config.steps > done:
        try:
            model.learn(config.steps - done, callback=CallbackList(callbacks), reset_num_timesteps=not done)
        except KeyboardInterrupt:
            # keep what was learned: a checkpoint that --resume continues from (the partial
            # rollout's steps are counted but were not trained on)
            saved = save_run(model, checkpoint_path(out / "checkpoints", model.num_timesteps))
            env.close()
            raise TrainingInterrupted(saved, model.num_timesteps) from None
    save_run(model, model_path)
    env.close()
    return model


class TrainingInterrupted(Exception):
    """Training was interrupted (Ctrl-C); ``path`` is the checkpoint saved at ``steps``."""

    def __init__(self, path: Path, steps: int):
        super().__init__(f"interrupted at {steps} steps; saved {path}; continue with --resume")
        self.path, self.steps = path, steps


def read_progress(path: Path) -> list[dict[str, float]]:
    """The rows of an SB3 ``progress.csv`` as floats, each row holding only the columns
    logged in it (SB3 leaves a cell empty when a key was not recorded that rollout);
    none when there is no log.  A cell that is no number (the last line of a log cut off by
    a kill) is left out."""
    import csv

    def number(value: Any) -> float | None:
        try:
            return float(value)
        except (TypeError, ValueError):
            return None

    if not path.exists():
        return []
    with path.open(newline="") as fh:
        rows = [{k: number(v) for k, v in row.items() if isinstance(k, str) and v not in ("", None)}
                for row in csv.DictReader(fh)]
    return [{k: v for k, v in row.items() if v is not None} for row in rows]


def _logged_rows(path: Path, up_to: int) -> list[dict[str, float]]:
    """The rows of an earlier ``progress.csv`` up to step ``up_to`` (SB3's logger truncates
    the file when a resumed run configures it)."""
    return [r for r in read_progress(path) if "time/total_timesteps" in r and r["time/total_timesteps"] <= up_to]


def _replay(logger: Any, rows: list[dict[str, float]]) -> None:
    """Write ``rows`` into the logger's CSV file first, so that a resumed run's log keeps
    its history even if it is interrupted again."""
    from stable_baselines3.common.logger import CSVOutputFormat

    for output in logger.output_formats:
        if isinstance(output, CSVOutputFormat):
            for row in rows:
                output.write(row, {})
            output.file.flush()


def _stats_of(model: Path) -> Path:
    """Where the normalisation statistics saved with ``model`` live beside it: ``normalize.json``
    beside ``model.zip``, ``normalize_<N>_steps.json`` beside ``model_<N>_steps.zip``
    (the zip holds them too: :func:`ltlmon_rl.model_io.saved_stats`)."""
    from .model_io import stats_beside

    return stats_beside(model)


def resume_source(out: Path, unsafe: bool = False, needs_stats: bool = False,
                  skipped: list[str] | None = None) -> Path | None:
    """The saved model of ``out`` with the most steps that is readable and complete
    (:func:`ltlmon_rl.model_io.check_saved`: its ``ltlmon.json`` there unless ``unsafe``, its
    normalisation statistics with ``needs_stats``): ``model.zip`` or a checkpoint (a run
    extended beyond a finished budget that crashed has a newer checkpoint).  Each save
    passed over is added to ``skipped`` as ``"<file>: <why>"``; None when none will do."""
    from .model_io import IncompleteSave, check_saved, saved_steps

    out = Path(out)
    candidates = sorted((out / "checkpoints").glob("model_*_steps.zip")) if (out / "checkpoints").is_dir() else []
    if (out / "model.zip").exists():
        candidates.append(out / "model.zip")
    readable = []
    for path in candidates:
        try:
            readable.append((saved_steps(path), path))
        except IncompleteSave as reason:
            if skipped is not None:
                skipped.append(_relative_reason(out, path, reason))
    # the most steps first; at equal steps a checkpoint before model.zip, as before
    readable.sort(key=lambda item: (-item[0], item[1].name == "model.zip"))
    for _, path in readable:
        try:
            check_saved(path, needs_state=not unsafe, needs_stats=needs_stats)
        except IncompleteSave as reason:
            if skipped is not None:
                skipped.append(_relative_reason(out, path, reason))
            continue
        return path
    return None


def _relative_reason(out: Path, path: Path, reason: Exception) -> str:
    """``checkpoints/model_128_steps.zip: <why>`` from an error that names the full path."""
    text = str(reason)
    name = str(path.relative_to(out)) if path.is_relative_to(out) else str(path)
    return name + text[len(str(path)):] if text.startswith(str(path)) else f"{name}: {text}"
