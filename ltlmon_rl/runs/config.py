"""The run schema: :class:`RunConfig` (what ``config.json`` holds), the effective
:class:`Settings` (preset plus overrides, ``settings.json``), and reading them back checked.

A run is a :class:`RunConfig`: environment, method, spec, budget, seed, and
a training preset (:func:`ltlmon_rl.registry.load_preset`: number of envs,
vectorisation, observation/reward normalisation, PPO hyperparameters) with
per-run overrides.

Each field of :class:`RunConfig` describes itself once, in its :class:`Option`
(``dataclasses.field(metadata=...)``): its ``config.json`` types, its key in an
experiment config (TOML, and at which level), its ``ltlmon-rl train`` flag and help,
whether it identifies a run (a run directory made with another value is another run)
and whether it is a model setting (a saved model was built for it: resume refuses a
change).  From it come the CLI's flags (:func:`add_run_arguments`, :func:`config_from_args`),
the checks of ``config.json`` (:func:`read_config_data`) and of an experiment's
TOML (:data:`TOML_KEYS`), the sweep's settings check (:data:`IDENTITY`), resume's
(:data:`MODEL_SETTINGS`) and the run cache's key (:func:`identity_values`).  A value
left unset that means "the method's choice" (``observe_automaton``) is compared by
its effective value (:func:`effective_value`) everywhere.
"""

from __future__ import annotations

import argparse
import hashlib
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from ..registry import ENVS, METHODS, default_preset, default_spec, load_preset, resolve_spec
from .algo_options import check_algo_options
from .provenance import KEYS as PROVENANCE_KEYS

VEC_ENVS = ("dummy", "subproc")
#: the options of VecNormalize a run may set
NORMALIZE_OPTIONS = ("observations", "reward", "clip_obs", "clip_reward")


@dataclass(frozen=True)
class Option:
    """What one :class:`RunConfig` field is, outside Python: see the module docstring.

    ``types``: its JSON types in ``config.json`` (None: may be null; TOML has no null).
    ``toml``: its key in an experiment config, ``level`` where (``"experiment"``: the
    experiment's top level, ``"method"``: a ``[[methods]]`` entry, ``"both"``: the top
    level, overridden per method; None: not settable there).  ``flag``: its
    ``ltlmon-rl train`` flag, ``cli``: how the flag reads (``"value"``, ``"choice"``,
    ``"key=value"``, ``"append"``, ``"bool"``), ``help``, ``metavar``, ``cli_default``.
    ``least``: the smallest value of a count.  ``identifies``: part of a run's identity
    (the sweep refuses a run directory made with another value; the budget ``steps`` may
    grow, the vectorisation may change).  ``model``: the saved model was built for it.
    ``by_contents``: a path, keyed in the run cache by its file's contents."""

    types: tuple[type | None, ...]
    toml: str | None = None
    level: str | None = None
    flag: str | None = None
    cli: str = "value"
    help: str | None = None
    metavar: str | None = None
    cli_default: Any = None
    choices: Callable[[], Any] | None = None
    least: int | None = None
    identifies: bool = False
    model: bool = False
    by_contents: bool = False


def _option(default: Any = None, factory: Any = None, **meta: Any) -> Any:
    option = Option(**meta)
    if factory is not None:
        return field(default_factory=factory, metadata={"option": option})
    return field(default=default, metadata={"option": option})


@dataclass
class RunConfig:
    """Everything needed to rebuild a run's environments and algorithm.

    ``preset``: a shipped preset name or a TOML path (default: the env's).
    ``n_envs``, ``vec_env``, ``normalize`` and ``algo`` override the preset's
    values (``algo`` and ``normalize`` key by key).  Each field's :class:`Option`
    says what it is to the CLI, the experiment configs, resume and the sweep.
    """

    env: str = field(metadata={"option": Option(
        (str,), toml="env", level="experiment", flag="--env", cli="choice", choices=lambda: ENVS,
        cli_default="zones", identifies=True, model=True)})
    method: str = field(metadata={"option": Option(
        (str,), toml="method", level="method", flag="--method", cli="choice", choices=lambda: METHODS,
        cli_default="ppo-ltl", identifies=True, model=True)})
    spec: str = _option("", types=(str,), toml="spec", level="both", flag="--spec",
                        help="spec file or shipped spec name (default: the environment's shipped spec)",
                        identifies=True, by_contents=True)
    steps: int = _option(20_000, types=(int,), toml="steps", level="experiment", flag="--steps", least=1,
                         help="environment steps (default 20000)", cli_default=20_000)
    seed: int = _option(0, types=(int,), flag="--seed", least=0, cli_default=0, identifies=True)  # TOML: seeds
    n_envs: int | None = _option(None, types=(int, None), toml="n_envs", level="experiment", flag="--n-envs",
                                 least=1, help="parallel environments (default: the preset's)")
    algo: dict[str, Any] = _option(factory=dict, types=(dict,), toml="algo", level="method", flag="--algo",
                                   cli="key=value", identifies=True,
                                   help="PPOLagrangian option, e.g. --algo n_steps=512 --algo lambda_lr=0.1 "
                                        "(repeatable)")
    limits: dict[str, float] = _option(factory=dict, types=(dict,), toml="limits", level="method", flag="--limit",
                                       cli="key=value", metavar="RULE=LIMIT", identifies=True,
                                       help="override a rule's cost limit d_k (repeatable)")
    drop_rules: list[str] = _option(factory=list, types=(list,), toml="drop", level="method", flag="--drop",
                                    cli="append", metavar="RULE", identifies=True, model=True,
                                    help="leave a rule out (ablations; repeatable)")
    shield: dict[str, Any] = _option(factory=dict, types=(dict,), toml="shield", level="method", flag="--shield",
                                     cli="key=value", identifies=True,
                                     help="ppo-shield / ppo-mask option: horizon=STEPS (lookahead), samples=N "
                                          "(shield candidates), choice=first|nearest (which safe candidate)")
    observe_automaton: bool | None = _option(
        None, types=(bool, None), toml="observe_automaton", level="method", flag="--observe-automaton", cli="bool",
        identifies=True, model=True,
        help="whether the monitors' states join the observation (default: the method's choice; "
             "--no-observe-automaton ablates PPO-LTL's memory)")
    preset: str | None = _option(None, types=(str, None), flag="--preset", by_contents=True,
                                 help="training preset: a shipped name (zones, driving, gridworld) or a TOML file "
                                      "(default: the environment's)")
    vec_env: str | None = _option(None, types=(str, None), flag="--vec-env", cli="choice", choices=lambda: VEC_ENVS,
                                  help="dummy (one process) or subproc (default: the preset's)")
    normalize: dict[str, Any] = _option(factory=dict, types=(dict,), flag="--normalize", cli="key=value",
                                        help="VecNormalize option: observations=false, reward=false, clip_obs=5 "
                                             "(repeatable)")

    def __post_init__(self) -> None:
        if not self.spec and self.env in ENVS:
            self.spec = str(default_spec(self.env))

    def validate(self) -> None:
        if self.env not in ENVS:
            raise ValueError(f"unknown env {self.env!r}; expected one of {', '.join(ENVS)}")
        if self.method not in METHODS:
            raise ValueError(f"unknown method {self.method!r}; expected one of {', '.join(METHODS)}")
        for name, option in OPTIONS.items():
            value = getattr(self, name)
            if option.least is not None and value is not None and value < option.least:
                what = "positive" if option.least == 1 else f"{option.least} or more"
                raise ValueError(f"{name} must be {what}, not {value}")
        if self.vec_env is not None and self.vec_env not in VEC_ENVS:
            raise ValueError(f"unknown vec_env {self.vec_env!r}; expected one of {', '.join(VEC_ENVS)}")
        allowed = set(METHODS[self.method].shield_options)
        unknown = sorted(set(self.shield) - allowed)
        if unknown:
            raise ValueError(f"shield options {unknown} do not apply to {self.method}"
                             + (f"; it takes {sorted(allowed)}" if allowed else ""))
        unknown = sorted(set(self.normalize) - set(NORMALIZE_OPTIONS))
        if unknown:
            raise ValueError(f"unknown normalize options {unknown}; expected {', '.join(NORMALIZE_OPTIONS)}")
        if self.observe_automaton is not None and not isinstance(self.observe_automaton, bool):
            raise ValueError(f"observe_automaton must be true or false, not {self.observe_automaton!r}")
        if self.observe_automaton and METHODS[self.method].shield and not METHODS[self.method].punished:
            # a shield's monitors live inside each env, under VecNormalize, which would scale the one-hot
            raise ValueError(f"observe_automaton does not apply to {self.method} (its monitors sit under the "
                             "observation normalisation)")
        check_algo_options(self.algo, METHODS[self.method].algorithm)
        # an option that another makes meaningless is an error, not silently ignored
        method = self.settings().algo.get("lambda_method", "gradient")
        if method == "pid" and "lambda_lr" in self.algo:
            raise ValueError('algorithm option lambda_lr does not apply with lambda_method = "pid" (the PID '
                             "multipliers follow pid_gains)")
        if method != "pid" and "pid_gains" in self.algo:
            raise ValueError(f'algorithm option pid_gains applies only with lambda_method = "pid", not {method!r}')

    def observes_automaton(self) -> bool:
        """Whether the policy sees the monitors' states: the method's choice unless overridden."""
        return effective_value(asdict(self), "observe_automaton")

    def settings(self) -> "Settings":
        """The preset with this run's overrides applied."""
        preset = load_preset(self.preset or default_preset(self.env, self.method))
        normalize = {"observations": False, "reward": False, "clip_obs": 10.0, "clip_reward": 10.0,
                     **preset.get("normalize", {}), **self.normalize}
        return Settings(n_envs=int(self.n_envs or preset.get("n_envs", 1)),
                        vec_env=self.vec_env or preset.get("vec_env", "dummy"),
                        normalize=normalize, algo={**preset.get("algo", {}), **self.algo})


#: every field's :class:`Option`, in field order
OPTIONS: dict[str, Option] = {f.name: f.metadata["option"] for f in fields(RunConfig)}
#: the settings that identify a run directory (the sweep refuses one made with others)
IDENTITY = tuple(name for name, option in OPTIONS.items() if option.identifies)
#: what a saved model was built for: resuming it under another of these is refused
#: (another observation, another set of costs), where algo options may change on resume
MODEL_SETTINGS = tuple(name for name, option in OPTIONS.items() if option.model)
#: the JSON types of each key of a run's ``config.json`` (None: the key may be null)
CONFIG_TYPES: dict[str, tuple[type | None, ...]] = {name: option.types for name, option in OPTIONS.items()}
#: experiment-config key -> (field, level, TOML types) for the fields an experiment config sets
TOML_KEYS: dict[str, tuple[str, str, tuple[type, ...]]] = {
    option.toml: (name, option.level, tuple(t for t in option.types if t is not None))
    for name, option in OPTIONS.items() if option.toml}


def effective_value(values: dict[str, Any], key: str) -> Any:
    """The value of ``key`` in a run's settings ``values`` (a ``config.json``'s, or
    ``asdict`` of a :class:`RunConfig`) as it acts: ``observe_automaton`` left unset
    is the method's choice (None for an unknown method), so that leaving it out (as in
    run folders older than the option) equals naming the method's choice."""
    value = values.get(key)
    if key == "observe_automaton" and value is None and values.get("method") in METHODS:
        return METHODS[values["method"]].observe_automaton
    return value


def identity_values(config: "RunConfig") -> dict[str, Any]:
    """Every field of ``config`` as it acts (:func:`effective_value`), a path by its file's
    sha256 where the field is ``by_contents`` (``spec``, a preset file; a shipped preset by
    name): what the run cache keys a run by, beside its effective settings."""
    values = asdict(config)
    out: dict[str, Any] = {}
    for name, option in OPTIONS.items():
        value = effective_value(values, name)
        if option.by_contents and value:
            path = resolve_spec(value) if name == "spec" else Path(value)
            value = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else value
        out[name] = value
    return out


# -- the ltlmon-rl train flags ------------------------------------------------------------
def parse_key_values(items: list[str] | None, flag: str) -> dict:
    """Repeated ``flag key=value`` options (values parsed as JSON when possible)."""
    options = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"{flag} expects key=value, not {item!r}")
        try:
            options[key] = json.loads(value)
        except json.JSONDecodeError:
            options[key] = value
    return options


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per :class:`RunConfig` field that has one (its :class:`Option`)."""
    for name, option in OPTIONS.items():
        kwargs: dict[str, Any] = {"dest": name}
        if option.help:
            kwargs["help"] = option.help
        if option.metavar:
            kwargs["metavar"] = option.metavar
        if option.cli == "choice":
            kwargs |= {"choices": option.choices(), "default": option.cli_default}
        elif option.cli == "key=value":
            kwargs |= {"action": "append", "metavar": option.metavar or "KEY=VALUE"}
        elif option.cli == "append":
            kwargs["action"] = "append"
        elif option.cli == "bool":
            kwargs |= {"action": argparse.BooleanOptionalAction, "default": None}
        else:
            kwargs["default"] = option.cli_default
            if int in option.types:
                kwargs["type"] = int
        parser.add_argument(option.flag, **kwargs)


def config_from_args(args: argparse.Namespace) -> "RunConfig":
    """The :class:`RunConfig` of ``ltlmon-rl train``'s flags (:func:`add_run_arguments`): counts
    checked against their least value (one line naming the flag), ``--spec`` resolved as given."""
    values: dict[str, Any] = {}
    for name, option in OPTIONS.items():
        value = getattr(args, name)
        if option.least is not None and value is not None and value < option.least:
            what = "positive" if option.least == 1 else f"{option.least} or more"
            raise ValueError(f"{option.flag} must be {what}, not {value}")
        if option.cli == "key=value":
            value = parse_key_values(value, option.flag)
        elif option.cli == "append":
            value = list(value or [])
        values[name] = value
    values["spec"] = str(resolve_spec(values["spec"])) if values["spec"] else ""
    values["limits"] = {k: float(v) for k, v in values["limits"].items()}
    return RunConfig(**values)


_JSON_NAMES = {str: "a string", int: "an integer", dict: "an object", list: "a list", bool: "true or false",
               None: "null"}


def read_config_data(run: str | Path) -> dict[str, Any]:
    """The checked contents of ``run``'s ``config.json``: a JSON object with ``env`` and
    ``method`` and only :class:`RunConfig`'s keys, each of its type, and where the code came
    from (:data:`ltlmon_rl.runs.provenance.KEYS`, checked and left out of what is returned);
    anything else is a ``ValueError`` naming the file and the key (a missing file:
    ``FileNotFoundError``)."""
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
    recorded = {key: data.pop(key) for key in PROVENANCE_KEYS if key in data}   # where the code came from
    for key, value in {**data, **recorded}.items():
        if key in PROVENANCE_KEYS:
            if value is not None and not isinstance(value, bool if key == "git_dirty" else str):
                raise ValueError(f"{path}: {key} must be {'true or false' if key == 'git_dirty' else 'a string'} "
                                 f"or null, not {value!r}")
            continue
        if key not in CONFIG_TYPES:
            raise ValueError(f"{path}: unknown key {key!r}; expected one of {', '.join(CONFIG_TYPES)}")
        kinds = CONFIG_TYPES[key]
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


def differing_settings(stored: dict[str, Any], config: RunConfig, keys: tuple[str, ...]) -> list[str]:
    """Which of ``keys`` differ between a run's stored ``config.json`` and ``config``, each
    compared by its effective value (:func:`effective_value`)."""
    wanted = asdict(config)
    return sorted(k for k in keys if effective_value(stored, k) != effective_value(wanted, k))


@dataclass(frozen=True)
class Settings:
    """A run's effective training settings (preset plus overrides)."""

    n_envs: int
    vec_env: str
    normalize: dict[str, Any]
    algo: dict[str, Any]