"""Printing formulas in Spot's syntax.

The output is valid input for both :func:`ltlmon.parse` and Spot, and parses
back to the same formula.  Layout: ``G(a -> F b)``, ``GF a``, ``G !collision``.  As Spot does, every binary operator nested in
another operator is parenthesised, so the text never relies on precedence
between binary operators.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from .operators import AP, FALSE_OP, NARY_OPS, PAST_OPS, TRUE_OP, UNARY_OPS
from .traversal import fill_bottom_up

if TYPE_CHECKING:  # pragma: no cover
    from .formula import Formula

BARE_ATOM = re.compile(r"[A-Za-z_.][A-Za-z0-9_.]*\Z")
_KEYWORDS = frozenset({"U", "R", "V", "W", "M", "xor", "Y", "Z", "O", "H", "S", "T"})


def atom_needs_quotes(name: str) -> bool:
    """Whether ``name`` must be double-quoted to be read back as one atom."""
    return (
        not BARE_ATOM.match(name)
        or name[0] in "FGX"
        or name in _KEYWORDS
        or name.lower() in ("true", "false")
    )


def quote_atom(name: str) -> str:
    """``name`` as it must be written in a formula (quoted when needed)."""
    if atom_needs_quotes(name):
        escaped = name.replace("\\", "\\\\").replace('"', '\\"')
        return f'"{escaped}"'
    return name


def to_spot(f: Formula, memo: dict[Formula, str] | None = None) -> str:
    """Render ``f`` in Spot's LTL syntax.

    ``memo`` (formula -> text) is read and filled: a caller that prints many
    formulas sharing subformulas (the tableau names every state) passes the
    same dictionary each time, so that each node is rendered once.
    """
    memo = {} if memo is None else memo
    return fill_bottom_up(f, memo, lambda node: node.children, lambda node: _render(node, memo))


def _render(node: Formula, memo: dict[Formula, str]) -> str:
    op = node.op
    if op == TRUE_OP:
        return "true"
    if op == FALSE_OP:
        return "false"
    if op == AP:
        return quote_atom(node.name)
    if op in UNARY_OPS:
        child = node.children[0]
        text = _operand(child, memo)
        # "F green", "G !collision", but "GF a" and "X(a U b)": a space only
        # where it helps reading; Spot reads both forms.  A past operator is a
        # letter only when it stands alone ("Yes" is an atom): always "Y a", "G Y a".
        if op in PAST_OPS:
            return op + text if text.startswith("(") else f"{op} {text}"
        if child.op in PAST_OPS and op != "!":
            return f"{op} {text}"
        if op != "!" and not (child.op in UNARY_OPS and child.op != "!") and not text.startswith("("):
            return f"{op} {text}"
        return op + text
    sep = f" {op} "
    return sep.join(_operand(c, memo) for c in node.children)


def _operand(child: Formula, memo: dict[Formula, str]) -> str:
    text = memo[child]
    if child.op in NARY_OPS or (len(child.children) == 2):
        return f"({text})"
    return text
