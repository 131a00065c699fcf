"""An experiment config (TOML): environment, spec, budget, seeds and methods, checked on load (see
:mod:`ltlmon_rl.experiments`)."""

from __future__ import annotations

import copy
import tomllib
from dataclasses import MISSING, dataclass, fields
from pathlib import Path
from typing import Any

from ltlmon import read_text

from ..registry import METHODS, resolve_spec
from ..runs.build import rules_of
from ..runs.config import OPTIONS, TOML_KEYS, RunConfig
from ..runs.paths import check_plain_name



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


#: the keys of a ``[[methods]]`` entry that set a run's field (TOML key -> RunConfig field), from the schema
METHOD_KEYS: dict[str, str] = {key: name for key, (name, level, _) in TOML_KEYS.items() if level in ("method", "both")}
#: the fields of the experiment's top level that set every run's (TOML key -> RunConfig field)
EXPERIMENT_RUN_KEYS: dict[str, str] = {key: name for key, (name, level, _) in TOML_KEYS.items()
                                       if level in ("experiment", "both")}
_DEFAULTS = {f.name: f for f in fields(RunConfig)}
#: what an ablation row leaves out; the other settings of a row say how it is trained
ABLATION_SETTINGS = ("drop_rules", "observe_automaton")


def _default(name: str) -> Any:
    f = _DEFAULTS[name]
    return f.default_factory() if f.default_factory is not MISSING else f.default


class MethodEntry:
    """One ``[[methods]]`` row: its label and the :class:`~ltlmon_rl.runs.config.RunConfig` fields it
    sets (by field name: ``drop_rules`` is the entry's ``drop``); an unset field reads as
    RunConfig's default (``spec``: ``""``, the experiment's)."""

    def __init__(self, label: str, method: str, **settings: Any):
        unknown = sorted(set(settings) - set(METHOD_KEYS.values()))
        if unknown:
            raise TypeError(f"MethodEntry: {unknown[0]!r} is not a setting of a method entry; "
                            f"expected {', '.join(METHOD_KEYS.values())}")
        self.label = label
        self.settings = {"method": method, **settings}

    @classmethod
    def from_toml(cls, table: dict[str, Any]) -> "MethodEntry":
        """An entry from its (checked) TOML table."""
        values = {METHOD_KEYS[key]: value for key, value in table.items() if key != "label"}
        return cls(table["label"], **values)

    def __getattr__(self, name: str) -> Any:
        if name in METHOD_KEYS.values():
            return self.__dict__["settings"].get(name, _default(name))
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MethodEntry) and (self.label, self.settings) == (other.label, other.settings)

    def __repr__(self) -> str:
        return f"MethodEntry({self.label!r}, {', '.join(f'{k}={v!r}' for k, v in self.settings.items())})"

    def spec_of(self, exp: "Experiment") -> str:
        return self.spec or exp.spec

    def is_ablation(self) -> bool:
        """Whether this PPO-LTL row leaves out an ingredient: a rule or the automaton state."""
        return bool(self.drop_rules) or self.observe_automaton is False

    def config(self, exp: "Experiment", seed: int = 0) -> RunConfig:
        """The run of this row for ``seed``: the experiment's settings, then the row's."""
        values = {name: getattr(exp, key) for key, name in EXPERIMENT_RUN_KEYS.items()}
        values |= {name: copy.deepcopy(value) for name, value in self.settings.items()}
        values["spec"] = str(resolve_spec(self.spec_of(exp)))     # as `ltlmon-rl train --spec` records it
        values["limits"] = {k: float(v) for k, v in values.get("limits", {}).items()}
        return RunConfig(seed=seed, **values)


_METHOD_TYPES: dict[str, tuple[type, ...]] = {"label": (str,)} | {key: TOML_KEYS[key][2] for key in METHOD_KEYS}
_EXPERIMENT_TYPES: dict[str, tuple[type, ...]] = {"name": (str,)} | {
    key: TOML_KEYS[key][2] for key in EXPERIMENT_RUN_KEYS} | {
    "seeds": (list,), "methods": (list,), "episodes": (int,), "checkpoint_every": (int,), "continue_from": (str,)}
_KIND_NAMES = {str: "a string", int: "an integer", dict: "a table", list: "a list", bool: "true or false"}
#: what the lists hold, and its name in an error
_LIST_ITEMS: dict[str, tuple[type, str]] = {"seeds": (int, "integers"), "drop": (str, "rule names")}
#: the least value of a count
_MINIMUM: dict[str, int] = {"episodes": 1, "checkpoint_every": 0} | {
    key: OPTIONS[name].least for key, name in EXPERIMENT_RUN_KEYS.items() if OPTIONS[name].least is not None}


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
        _check_table(data, _EXPERIMENT_TYPES, ("name", "env", "spec", "steps", "seeds", "methods"), str(path))
        if not data["methods"] or not data["seeds"]:
            raise ValueError(f"{path}: {'methods' if not data['methods'] else 'seeds'} is empty")
        for key, least in _MINIMUM.items():
            if key in data and data[key] < least:
                what = "positive" if least == 1 else f"{least} or more"
                raise ValueError(f"{path}: {key} must be {what}, not {data[key]}")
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
            _check_table(m, _METHOD_TYPES, ("label", "method"), f"{path}: methods[{i}]")
            check_plain_name(m["label"], "label", f"{path}: methods[{i}]", "the folder runs/<label>-s<seed>")
        labels = [m["label"] for m in data["methods"]]
        twice = sorted({label for label in labels if labels.count(label) > 1})
        if twice:
            raise ValueError(f"{path}: method label {twice[0]!r} is used twice (runs are stored by label)")
        methods = [MethodEntry.from_toml(m) for m in data.pop("methods")]
        exp = cls(methods=methods, **data)
        for m in methods:
            if m.method not in METHODS:
                raise ValueError(f"{path}: method {m.method!r} of {m.label!r} is not one of {', '.join(METHODS)}")
            try:  # rule names in limits and drop must exist, before hours of training start
                config = m.config(exp)
                config.validate()
                rules_of(config)
            except ValueError as error:
                raise ValueError(f"{path}: {m.label!r}: {error}") from None
        return exp


def split_labels(text: str, exp: "Experiment") -> list[str]:
    """The method labels in the comma-separated ``text`` (``--methods``): a label of ``exp``
    that itself holds commas is read whole; an unknown piece is kept for the caller to name."""
    known = {m.label for m in exp.methods}
    pieces = text.split(",")
    labels, i = [], 0
    while i < len(pieces):
        j = next((j for j in range(len(pieces), i, -1) if ",".join(pieces[i:j]) in known), i + 1)
        labels.append(",".join(pieces[i:j]))
        i = j
    return [label for label in labels if label]


def run_dir(out: Path, entry: MethodEntry, seed: int) -> Path:
    return out / "runs" / f"{entry.label}-s{seed}"


