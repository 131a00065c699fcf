"""A run's settings: :class:`RunConfig` (what ``config.json`` holds), the effective
:class:`Settings` (preset plus overrides, ``settings.json``), and reading them back checked.

A run is a :class:`RunConfig`: environment, method, spec, budget, seed, and
a training preset (:func:`ltlmon_rl.registry.load_preset`: number of envs,
vectorisation, observation/reward normalisation, PPO hyperparameters) with
per-run overrides.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ..registry import ENVS, METHODS, default_spec, load_preset
from .algo_options import check_algo_options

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