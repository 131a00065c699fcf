"""Bounded operators recognised in their expansion.

The parser expands ``X[n] f`` into n nested ``X``, ``F[a..b] f`` into
``X^a (f | X(f | ... X f))`` and ``G[a..b] f`` into the same chain with ``&``
(b - a nested ``X``).  :class:`Windows` reads such a chain back as a *window*
``(kind, lo, hi, body)``, in constant time per node (each node's window
follows from its children's), so that implication between bounded formulas
(``F[0..3] b`` implies ``F[0..7] b``) is decided on the bounds instead of by
walking chains thousands of ``X`` deep.

Only the operator names are imported, so that any module of the logic layer
can use this one.
"""

from __future__ import annotations

from typing import NamedTuple

from .operators import AND, OR, X_OP
from .traversal import fill_bottom_up


class Window(NamedTuple):
    """``kind`` ``"F"``: ``body`` holds at some step of ``lo..hi``; ``"G"``: at
    every step of ``lo..hi``; ``"X"``: at step ``lo == hi`` (both at once)."""

    kind: str
    lo: int
    hi: int
    body: object


_NONE = Window("", -1, -1, None)  # memoised "not a window"


def _chain_step(node) -> tuple:
    """The one node whose window ``node``'s window is read from (none or one)."""
    nxt = _chain_next(node)
    return () if nxt is None else (nxt,)


class Windows:
    """Windows of formulas, memoised (formulas are interned: one entry per node)."""

    def __init__(self) -> None:
        self.memo: dict[object, Window] = {}

    def of(self, f) -> Window | None:
        """The window of ``f``, or None when ``f`` is neither an ``X`` formula nor
        a chain of ``F[a..b]`` or ``G[a..b]``."""
        # children first, without recursion: chains nest thousands deep
        w = fill_bottom_up(f, self.memo, _chain_step, self._window)
        return None if w is _NONE else w

    def _window(self, node) -> Window:
        op = node.op
        if op == X_OP:
            child = node.children[0]
            inner = self.memo[child]
            if inner is _NONE:
                return Window("X", 1, 1, child)
            return Window(inner.kind, inner.lo + 1, inner.hi + 1, inner.body)
        if op in (OR, AND) and node.children[-1].op == X_OP:
            kind = "F" if op == OR else "G"
            *rest, last = node.children
            step = self.memo[last]  # the window of X(chain of one step less)
            if step.lo == 1 and step.kind in (kind, "X") and _operands(step.body, op) == rest:
                return Window(kind, 0, step.hi, step.body)
            body = last.children[0]  # f | X f, with f a chain of other bounds
            if _operands(body, op) == rest:
                return Window(kind, 0, 1, body)
        return _NONE


def _chain_next(node):
    """The child a window of ``node`` depends on: the last operand, an ``X``."""
    if node.op == X_OP:
        return node.children[0]
    if node.op in (OR, AND) and node.children[-1].op == X_OP:
        return node.children[-1]
    return None


def _operands(f, op: str) -> list:
    """``f`` as the list of operands it contributes to an ``op`` junction
    (junctions are flattened when they are built)."""
    return list(f.children) if f.op == op else [f]


def window_implies(x: Window, y: Window, implies) -> bool:
    """Whether ``x`` implies ``y``, given ``implies`` for their bodies (sound, not complete)."""
    if not implies(x.body, y.body):
        return False
    if y.kind in ("F", "X"):
        if x.kind in ("F", "X"):
            return y.lo <= x.lo and x.hi <= y.hi  # the step x picks is one y allows
        return x.lo <= y.hi and y.lo <= x.hi  # G: some step of x's range is in y's
    # y is G over lo..hi: x must assert body at all those steps
    return x.kind in ("G", "X") and x.lo <= y.lo and y.hi <= x.hi
