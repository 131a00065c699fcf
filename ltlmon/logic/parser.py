"""Parsing LTL formulas written in Spot's syntax (grammar: ``grammars/ltl.lark``).

Well-formed text is read by a hand-written parser (:mod:`ltlmon.logic.quick_parser`);
whatever it declines goes to Lark (:mod:`ltlmon.logic.lark_parser`), which defines the
language and reports every error with its position.
"""

from __future__ import annotations

from ..errors import LTLSyntaxError
from .formula import Formula
from .parse_rules import MAX_BOUND, MAX_SIZE, RESERVED_ATOMS  # noqa: F401  (re-exported)
from .lark_parser import lark_parse
from .quick_parser import quick_parse


def parse(text: str) -> Formula:
    """Parse an LTL formula in Spot's syntax.

    Raises :class:`ltlmon.LTLSyntaxError` with the position of the problem on
    malformed input.
    """
    if isinstance(text, Formula):
        return text
    if not isinstance(text, str):
        raise TypeError(f"parse() expects a string, not {type(text).__name__}")
    if not text.strip():
        raise LTLSyntaxError("empty formula", text, 1, 1)
    f = quick_parse(text)
    if f is None:
        f = lark_parse(text)
    if f.size > MAX_SIZE:   # windows within the cap joined by other operators: the whole formula
        raise LTLSyntaxError(f"the formula has {f.size} nodes written out, more than the supported maximum "
                             f"{MAX_SIZE} (bounded operators expand into nested steps: use smaller bounds)",
                             text, 1, 1)
    return f


def as_formula(f: Formula | str) -> Formula:
    """``f`` as a :class:`Formula`: text is parsed, a formula is returned as it is.

    Every function of ltlmon that takes a formula accepts its text too, through this.
    """
    if isinstance(f, Formula):
        return f
    if isinstance(f, str):
        return parse(f)
    raise TypeError(f"expected a formula or its text, not {type(f).__name__}")
