"""An experiment config (TOML): environment, spec, budget, seeds and methods, checked on load (see
:mod:`ltlmon_rl.experiments`)."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ltlmon import read_text

from ..registry import METHODS
from ..runs.build import rules_of
from ..runs.config import RunConfig
from ..runs.paths import check_plain_name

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


