"""What both formula parsers check and build beyond the grammar's shape: reserved words,
bounds, the size cap, quoted atoms and the expansion of bounded operators.

Shared by Lark's transformer (:mod:`ltlmon.logic.parser`) and the hand-written fast path
(:mod:`ltlmon.logic.quick_parser`), so that the two build the same formulas.
"""

from __future__ import annotations

from typing import Any

from . import formula as fm
from .formula import Formula

# Operator letters that are no atom names (quote them to use them as atoms).  The
# past operators (NuSMV's Y Z O H S T) are operators only when they stand alone.
RESERVED_ATOMS = frozenset({"U", "R", "V", "W", "M", "xor", "S", "T", "Y", "Z", "O", "H"})
MAX_BOUND = 10_000
#: the largest formula the parser builds, in nodes written out (:attr:`Formula.size`: a shared
#: subformula counts at each of its occurrences, as in the formula's text, which printing
#: writes and the tableau and progression walk).  Bounded operators are expanded when parsed
#: and nested ones multiply: ``G[0..10000] a`` has 30001 nodes, ``G[0..1000] F[0..1000] a``
#: about 3 million (refused).  A window's size is computed from its bounds before it is built.
MAX_SIZE = 1_000_000


class SemanticError(Exception):
    """A rule of this module broken at ``token`` (a Lark token, or the quick parser's operator
    name); :func:`ltlmon.logic.parser.parse` turns it into an LTLSyntaxError."""

    def __init__(self, message: str, token: Any):
        super().__init__(message)
        self.message = message
        self.token = token


def unquote(token_text: str) -> str:
    """The atom name a quoted atom ``"..."`` writes: the quotes dropped, ``\\x`` read as ``x``."""
    body = token_text[1:-1]
    out, i = [], 0
    while i < len(body):
        if body[i] == "\\" and i + 1 < len(body):
            i += 1
        out.append(body[i])
        i += 1
    return "".join(out)


def expanded_size(low: int, high: int | None, operand: int) -> int:
    """:attr:`Formula.size` of what :func:`window` builds over an operand of ``operand``
    nodes: ``low`` steps, then ``high - low`` links ``f | X(...)`` (each the operand, a step
    and a junction); ``[low..]``: ``low`` steps over the unbounded operator."""
    if high is None:
        return low + 1 + operand
    return low + operand + (high - low) * (operand + 2)


def check_size(size: int, what: str, op: Any | None) -> None:
    """Refuse, at the operator ``op``, a formula of more than :data:`MAX_SIZE` nodes
    (``op`` None: an inner call whose size was checked already)."""
    if size > MAX_SIZE and op is not None:
        raise SemanticError(f"{what} has {size} nodes written out, more than the supported maximum {MAX_SIZE} "
                            "(bounded operators expand into nested steps, and nested ones multiply: use "
                            "smaller bounds)", op)


def nest_steps(f: Formula, n: int, step=fm.X, op: Any | None = None) -> Formula:
    """``f`` under ``n`` steps (``X[n] f``; ``Y[n] f`` with ``step=fm.Y``)."""
    check_size(n + f.size, f"{op}[{n}]", op)
    for _ in range(n):
        f = step(f)
    return f


#: the windows ``F[n..m]``, ``G[n..m]``, ``O[n..m]``, ``H[n..m]``: (unbounded operator, junction,
#: step).  A past window steps back: ``O`` with strong yesterday (some position of the window,
#: which must exist), ``H`` with weak yesterday (every position of the window that exists).
WINDOWS = {"F": (fm.F, fm.Or, fm.X), "G": (fm.G, fm.And, fm.X), "O": (fm.O, fm.Or, fm.Y),
           "H": (fm.H, fm.And, fm.Z)}


def window(kind: str, bounds: tuple[int, int | None], f: Formula, op: Any | None = None) -> Formula:
    """The window ``kind[n..m] f`` (``kind`` one of :data:`WINDOWS`): ``F[n..m] f`` is
    ``X^n (f | X(f | ... X f))`` with m-n nested X, ``G`` the same with ``&``, ``[n..]`` the
    unbounded operator under n steps.  Refused at the operator ``op``, before anything is
    built, above :data:`MAX_SIZE` nodes."""
    unbounded, combine, step = WINDOWS[kind]
    low, high = bounds
    check_size(expanded_size(low, high, f.size), f"{op}[{low}..{'' if high is None else high}]", op)
    if high is None:
        return nest_steps(unbounded(f), low, step)
    body = f
    for _ in range(high - low):
        body = combine(f, step(body))
    return nest_steps(body, low, step)
