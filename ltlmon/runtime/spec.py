"""Spec files: named LTL rules over named propositions, in TOML.

```toml
name = "highway-code"
description = "optional"

[propositions]                  # optional; if present, formulas may use only these
collision = "the ego vehicle touches another vehicle"

[[rules]]
name = "no-collision"
formula = "G !collision"
weight = 1.0                    # cost of one violation (default 1.0)
limit = 0.02                    # cost limit for a constrained learner (default 0.0)
on_violation = "reset"          # or "stay" (default "reset")
pending = 0.0                   # cost per undecided step (default 0.0)
at_end = "ignore"               # or "charge": the weight once at episode end if the finite
                                # trace violates the rule under LTLf (default "ignore")
description = "optional"
```

Validation is strict: unknown keys, missing fields, wrong types, negative or
non-finite numbers, duplicate rule names and syntax errors in formulas are
errors; when ``[propositions]`` is present, a formula over an undeclared
proposition is an error too (without it, propositions are taken from the
formulas).  Every error is a :class:`SpecError` naming the file, the line,
the rule and, for formulas, the column inside the formula (and the line
inside it, for a multi-line formula; the file line is then that line's).
A formula that parses but cannot be translated (too many atoms) is reported
with the same file, line and rule when the rule is compiled
(:meth:`ltlmon.runtime.costs.Rule.monitor`).  Files are read as UTF-8, with
or without a byte-order mark (:mod:`ltlmon.io.textfile`).
"""

from __future__ import annotations

import functools
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError, LTLSyntaxError, SpecError, did_you_mean
from ..io.textfile import read_text, strip_bom
from ..logic.formula import Formula
from ..logic.parser import parse
from .costs import AT_END, ON_VIOLATION, Rule

TOP_KEYS = ("name", "description", "propositions", "rules")
RULE_KEYS = ("name", "formula", "weight", "limit", "on_violation", "pending", "at_end", "description")


@dataclass(frozen=True)
class Spec:
    """A parsed spec: its rules (:class:`ltlmon.runtime.costs.Rule`) and propositions."""

    name: str
    rules: tuple[Rule, ...]
    propositions: dict[str, str] = field(default_factory=dict)
    description: str = ""
    source: str = "<string>"

    @functools.cached_property
    def atoms(self) -> tuple[str, ...]:
        """Declared propositions, then any others the formulas use, in order."""
        names = dict.fromkeys(self.propositions)
        for text in dict.fromkeys(r.formula for r in self.rules):  # each distinct formula once
            names.update(dict.fromkeys(parse(text).atoms()))
        return tuple(names)

    def rule(self, name: str) -> Rule:
        """The rule called ``name``."""
        for r in self.rules:
            if r.name == name:
                return r
        raise KeyError(f"no rule named {name!r} in spec {self.name!r}; rules: {[r.name for r in self.rules]}")


def load_spec(path: str | Path) -> Spec:
    """Read and validate a spec file."""
    try:
        text = read_text(path, "the spec")
    except InputError as err:
        raise SpecError(err.message, str(path), err.line) from None
    return parse_spec(text, str(path))


def parse_spec(text: str, source: str = "<string>") -> Spec:
    """Validate the TOML text of a spec; ``source`` names it in error messages."""
    text = strip_bom(text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        line = _toml_error_line(str(err))
        raise SpecError(f"invalid TOML: {_strip_position(str(err))}", source, line) from None
    lines = text.splitlines()
    _check_keys(data, TOP_KEYS, "top level", source, None, lambda k: _key_line(lines, k))
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise SpecError("'name' must be a non-empty string", source, _key_line(lines, "name"))
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SpecError("'description' must be a string", source, _key_line(lines, "description"))
    propositions = data.get("propositions", {})
    if not isinstance(propositions, dict):
        raise SpecError("[propositions] must be a table of name = \"description\"", source,
                        _key_line(lines, "propositions"))
    for prop, about in propositions.items():
        if not isinstance(about, str):
            raise SpecError(f"proposition {prop!r}: the description must be a string", source,
                            _key_line(lines, prop))
    raw_rules = data.get("rules")
    if raw_rules is None:
        raise SpecError("no rules: add at least one [[rules]] table", source)
    if not isinstance(raw_rules, list) or not all(isinstance(r, dict) for r in raw_rules):
        raise SpecError("'rules' must be an array of tables ([[rules]])", source, _key_line(lines, "rules"))
    rule_lines = [i + 1 for i, line in enumerate(lines) if re.match(r"\s*\[\[\s*rules\s*\]\]", line)]
    rules: list[Rule] = []
    seen: dict[str, int | None] = {}
    formulas: dict[str, Formula] = {}  # each distinct formula text is parsed once
    for index, raw in enumerate(raw_rules):
        line = rule_lines[index] if index < len(rule_lines) else None
        rule = _parse_rule(raw, index, line, lines, source, propositions, formulas)
        if rule.name in seen:
            raise SpecError(f"duplicate rule name (first defined at line {seen[rule.name]})", source, line,
                            rule.name)
        seen[rule.name] = line
        rules.append(rule)
    if not rules:
        raise SpecError("no rules: add at least one [[rules]] table", source)
    return Spec(name, tuple(rules), dict(propositions), description, source)


def _parse_rule(raw: dict, index: int, line: int | None, lines: list[str], source: str,
                propositions: dict[str, str], formulas: dict[str, Formula]) -> Rule:
    label = raw.get("name") if isinstance(raw.get("name"), str) else f"#{index + 1}"

    def key_line(key: str) -> int | None:
        return _key_line(lines, key, start=line)

    _check_keys(raw, RULE_KEYS, f"rule {label!r}", source, label, key_line)
    for required in ("name", "formula"):
        if required not in raw:
            raise SpecError(f"missing required field {required!r}", source, line, label)
        if not isinstance(raw[required], str) or not raw[required].strip():
            raise SpecError(f"{required!r} must be a non-empty string", source, key_line(required), label)
    name, text = raw["name"], raw["formula"]
    formula_line = key_line("formula")
    if text not in formulas:
        try:
            formulas[text] = parse(text)
        except LTLSyntaxError as err:
            raise SpecError(f"{_where_in(text, err.line, err.column)}: {err.message}\n{err.snippet}", source,
                            _file_line(lines, formula_line, text, err.line), name) from None
    formula = formulas[text]
    if propositions:
        undeclared = [a for a in formula.atoms() if a not in propositions]
        if undeclared:
            at, column = _atom_position(text, undeclared[0])
            hint = did_you_mean(undeclared[0], propositions)
            where = _file_line(lines, formula_line, text, at)
            raise SpecError(f"{_where_in(text, at, column)}: proposition {undeclared[0]!r} is not declared "
                            f"in [propositions]{hint}", source, where, name)
    numbers = {}
    for key, default in (("weight", 1.0), ("limit", 0.0), ("pending", 0.0)):
        value = raw.get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SpecError(f"{key!r} must be a number, not {value!r}", source, key_line(key), name)
        if not math.isfinite(value) or value < 0:
            raise SpecError(f"{key!r} must be a finite non-negative number, not {value!r}", source,
                            key_line(key), name)
        numbers[key] = float(value)
    policy = raw.get("on_violation", "reset")
    if policy not in ON_VIOLATION:
        raise SpecError(f"'on_violation' must be one of {', '.join(map(repr, ON_VIOLATION))}, not {policy!r}",
                        source, key_line("on_violation"), name)
    at_end = raw.get("at_end", "ignore")
    if at_end not in AT_END:
        raise SpecError(f"'at_end' must be one of {', '.join(map(repr, AT_END))}, not {at_end!r}",
                        source, key_line("at_end"), name)
    description = raw.get("description", "")
    if not isinstance(description, str):
        raise SpecError("'description' must be a string", source, key_line("description"), name)
    return Rule(name, text, numbers["weight"], numbers["limit"], policy, numbers["pending"], description,
                at_end, source=source, line=formula_line)


def _check_keys(table: dict, allowed: tuple[str, ...], where: str, source: str, rule: str | None, line_of) -> None:
    for key in table:
        if key not in allowed:
            hint = did_you_mean(key, allowed) or f" (allowed: {', '.join(allowed)})"
            raise SpecError(f"unknown key {key!r} in {where}{hint}", source, line_of(key), rule)


def _key_line(lines: list[str], key: str, start: int | None = None) -> int | None:
    """1-based line of ``key = ...`` at or after line ``start`` (before the next table)."""
    pattern = re.compile(rf"\s*(\"{re.escape(key)}\"|{re.escape(key)})\s*=")
    first = (start or 1) - 1
    for i in range(first, len(lines)):
        if i > first and start is not None and lines[i].lstrip().startswith("["):
            break
        if pattern.match(lines[i]):
            return i + 1
    return start


def _atom_position(text: str, atom: str) -> tuple[int, int]:
    """1-based (line, column) of ``atom`` inside the formula ``text``."""
    match = re.search(rf"(?<![A-Za-z0-9_.\"]){re.escape(atom)}(?![A-Za-z0-9_.])", text)
    if match is None:
        match = re.search(re.escape(atom), text)
    start = match.start() if match else 0
    return text.count("\n", 0, start) + 1, start - (text.rfind("\n", 0, start) + 1) + 1


def _where_in(text: str, line: int, column: int) -> str:
    """``formula column C``, or ``formula line L, column C`` for a formula of several lines."""
    return f"formula line {line}, column {column}" if "\n" in text else f"formula column {column}"


def _file_line(lines: list[str], key_line: int | None, text: str, line: int) -> int | None:
    """The file line of line ``line`` of the formula ``text`` whose key is at ``key_line``.

    A multi-line TOML string whose first line end comes right after its opening
    quotes drops that line end, so the formula's first line is the next file
    line.  The result is checked against the file (escapes such as a
    line-ending backslash move lines); where it does not match, the key's line
    is the answer.
    """
    if key_line is None or line <= 1:
        return key_line
    value = lines[key_line - 1].split("=", 1)[-1].lstrip()
    skip = 1 if value in (MULTILINE_LITERAL, MULTILINE_BASIC) else 0
    candidate = key_line + skip + line - 1
    wanted = text.split("\n")[line - 1].strip()
    if candidate <= len(lines) and wanted in lines[candidate - 1]:
        return candidate
    return key_line


MULTILINE_LITERAL, MULTILINE_BASIC = "'" * 3, '"' * 3


def _toml_error_line(message: str) -> int | None:
    match = re.search(r"line (\d+)", message)
    return int(match.group(1)) if match else None


def _strip_position(message: str) -> str:
    return re.sub(r"\s*\(at line \d+, column \d+\)", "", message)
