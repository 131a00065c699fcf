"""Checking a finite trace against a set of rules, one line at a time.

A trace is JSON lines: each non-blank line is one letter, a list of the true
atoms (``["green"]``) or an object atom → bool (``{"green": true, "blue":
false}``).  :func:`check_trace` steps a :class:`~ltlmon.runtime.costs.CostModel`
through the lines as they are read (constant memory, whatever the length),
and at the end applies the end-of-trace charge of the ``at_end = "charge"``
rules (:meth:`CostModel.finish`).  Every bad line is an
:class:`~ltlmon.errors.InputError` naming the line: invalid JSON, a value
that is not a letter, a duplicate key, an unknown atom (with a close-match
hint) or, unless the model has ``missing_as_false``, an object lacking an
atom that a rule reads.

Traces repeat a few letters many times, so each distinct line is parsed and
encoded once (up to :data:`CACHE_LINES` lines of at most
:data:`CACHE_LINE_BYTES`, so the cache stays under a few MB whatever the
input): a step is then a dict lookup and the model's step.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from ..algorithms.monitor import Verdict
from ..errors import InputError, LetterError
from ..io.textfile import decode
from .costs import CostModel, CostStep, Rule

CACHE_LINES = 4096  # distinct lines remembered...
CACHE_LINE_BYTES = 256  # ...if this short (a letter over a dozen atoms is): at most about 2 MB


@dataclass
class RuleReport:
    """What one rule did over a trace.

    ``violations``: how many times the rule was violated (a ``"reset"`` rule
    restarts after each, so it can be violated again; a ``"stay"`` rule at
    most once), the end-of-trace charge included; ``first``/``last``: the
    steps of the first and last violation during the trace (``None`` if
    none; the end-of-trace charge is not a step); ``cost``: the rule's total
    cost; ``verdict``: the LTL3 verdict after the last step, of the steps
    since the rule's last restart; ``charged_at_end``: the finite trace
    violates an ``at_end = "charge"`` rule (LTLf) and nothing was charged for
    it before.
    """

    rule: Rule
    violations: int = 0
    first: int | None = None
    last: int | None = None
    cost: float = 0.0
    verdict: Verdict = Verdict.UNDECIDED
    charged_at_end: bool = False

    @property
    def restarted(self) -> bool:
        """The rule was violated and restarted: its verdict judges only the steps since."""
        return self.rule.on_violation == "reset" and self.last is not None


@dataclass
class TraceReport:
    """The result of :func:`check_trace`: the number of steps and one report per rule."""

    steps: int
    rules: list[RuleReport]

    @property
    def violated(self) -> list[str]:
        """Names of the rules violated at least once."""
        return [r.rule.name for r in self.rules if r.violations]

    @property
    def total_cost(self) -> float:
        """The sum of the rules' costs."""
        return sum(r.cost for r in self.rules)


def read_letter(line: str) -> list[str] | dict[str, bool]:
    """One trace line as a letter; raises :class:`ValueError` with the reason."""
    try:
        value = json.loads(line, object_pairs_hook=_no_duplicates)
    except json.JSONDecodeError as err:
        raise ValueError(f"invalid JSON at column {err.colno}: {err.msg}") from None
    except RecursionError:
        raise ValueError("invalid letter: JSON nested too deeply") from None
    if isinstance(value, list) and all(isinstance(x, str) for x in value):
        return value
    if isinstance(value, dict) and all(isinstance(v, bool) for v in value.values()):
        return value
    raise ValueError("a trace line is a JSON list of true atoms or an object atom -> true/false")


def _no_duplicates(pairs: list[tuple[str, object]]) -> dict[str, object]:
    result = dict(pairs)
    if len(result) != len(pairs):
        seen: set[str] = set()
        twice = next(k for k, _ in pairs if k in seen or seen.add(k))
        raise ValueError(f"atom {twice!r} appears twice in one object")
    return result


def check_trace(model: CostModel, lines: Iterable[tuple[int, bytes | str]], source: str,
                on_step: Callable[[int, CostStep], None] | None = None) -> TraceReport:
    """Step ``model`` (from its current state) through the numbered ``lines`` of the
    trace called ``source`` (UTF-8 bytes, as :func:`ltlmon.io.textfile.read_raw_lines`
    gives them, or text); blank lines are skipped.  ``on_step(step, result)``, if given,
    sees every step's :class:`CostStep` (slower: for verbose output)."""
    reports = [RuleReport(rule) for rule in model.rules]
    detailed = on_step is not None or any(rule.pending for rule in model.rules)
    codes: dict[bytes | str, int] = {}
    encode = model.encoder.encode
    step = 0
    for number, line in lines:
        code = codes.get(line)
        if code is None:
            code = _encode(encode, line, source, number)
            # line 1 may start with a BOM, no other may: not cached
            if number > 1 and len(line) <= CACHE_LINE_BYTES and len(codes) < CACHE_LINES:
                codes[line] = code
        if code < 0:  # a blank line
            continue
        step += 1
        if detailed:  # pending costs, or every step shown
            result = model.step(code)
            if on_step is not None:
                on_step(step, result)
            for report, cost in zip(reports, result.costs.values()):
                report.cost += cost
            events = [k for k, rule in enumerate(model.rules) if rule.name in result.violations]
        else:
            events = model.step_events(code)
        for k in events:
            report = reports[k]
            report.violations += 1
            report.last = step
            if report.first is None:
                report.first = step
            if not detailed:
                report.cost += report.rule.weight
    for report, monitor in zip(reports, model.monitors):
        report.verdict = monitor.verdict
    if step:
        end = model.finish()
        for report in reports:
            if report.rule.name in end.violations:
                report.violations += 1
                report.cost += end.costs[report.rule.name]
                report.charged_at_end = True
    return TraceReport(step, reports)


def _encode(encode: Callable[[object], int], line: bytes | str, source: str, number: int) -> int:
    """The letter code of one trace line, -1 for a blank line; an :class:`InputError` if bad."""
    text = decode(line, source, number) if isinstance(line, bytes) else line
    if not text.strip():
        return -1
    try:
        return encode(read_letter(text))
    except (ValueError, LetterError) as err:  # LetterError is a ValueError too
        raise InputError(str(err), source, number) from None
