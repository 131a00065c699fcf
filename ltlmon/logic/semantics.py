"""Reference semantics: does the lasso word ``prefix · loop^ω`` satisfy a formula?

This module is the judge of every translation in ltlmon, so it is written to
be obviously correct rather than fast, and shares no code with the
translators.  A lasso word has ``n = len(prefix) + len(loop)`` distinct
positions; position ``n - 1`` is followed by position ``len(prefix)``.  Each
subformula is evaluated to a truth vector over those positions; ``U``-like
operators are least fixpoints and ``R``-like operators greatest fixpoints of
their one-step unfolding, computed by Kleene iteration.

:func:`holds_finite` is the finite-trace (LTLf) judge, by the quantifier
definitions of De Giacomo & Vardi (IJCAI 2013) rather than by unfolding.

Past operators look back from each position to the first one, by their
quantifier definitions (:func:`_past`): ``Y a`` (yesterday) holds where
there is a previous position and ``a`` held there, ``Z a`` (weak yesterday)
also at the first position, ``O a`` where ``a`` held at some position up to
this one, ``H a`` at every one, ``a S b`` where ``b`` held at some position
and ``a`` at every one after it up to this one, ``a T b`` (triggered) is
``!(!a S !b)``.  On a lasso word a past value depends on the absolute
position, not on the position in the loop, so :func:`holds` first unrolls
the loop until the truth values of every past subformula repeat at the same
place in the loop: from there on the word, past values included, is periodic.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from . import formula as fm
from .formula import Formula
from .parser import as_formula
from .syntactic import future_inside_past

Letter = Iterable[str] | Mapping[str, bool]


def _letter_set(letter: Letter) -> frozenset[str]:
    if isinstance(letter, Mapping):
        return frozenset(name for name, value in letter.items() if value)
    if isinstance(letter, str):
        raise TypeError(f"a letter is a set of atom names, not the string {letter!r}")
    return frozenset(letter)


def holds(formula: Formula | str, prefix: Sequence[Letter], loop: Sequence[Letter]) -> bool:
    """Whether ``prefix · loop^ω`` satisfies ``formula``.

    Letters are sets of the atoms that are true (a mapping atom → bool is also
    accepted).  ``loop`` must not be empty.
    """
    f = as_formula(formula)
    if len(loop) == 0:
        raise ValueError("the loop of a lasso word must not be empty")
    head = [_letter_set(x) for x in prefix]
    cycle = [_letter_set(x) for x in loop]
    if not f.has_past:
        return _evaluate(f, head + cycle, len(head))[f][0]
    word, loop_start, past = _unrolled(f, head, cycle)
    return _evaluate(f, word, loop_start, past)[f][0]


def _past(op: str, a, b, i: int) -> bool:
    """The past operator ``op`` at position ``i``, by its definition; ``a(j)``,
    ``b(j)``: the operands' values at position ``j``."""
    if op == fm.Y_OP:
        return i > 0 and a(i - 1)
    if op == fm.Z_OP:
        return i == 0 or a(i - 1)
    if op == fm.O_OP:
        return any(a(j) for j in range(i + 1))
    if op == fm.H_OP:
        return all(a(j) for j in range(i + 1))
    if op == fm.S_OP:  # b at some j <= i, a at every position after j up to i
        return any(b(j) and all(a(k) for k in range(j + 1, i + 1)) for j in range(i + 1))
    if op == fm.T_OP:  # dual: b at every j <= i unless a held at some k in (j, i]
        return all(b(j) or any(a(k) for k in range(j + 1, i + 1)) for j in range(i + 1))
    raise ValueError(f"not a past operator: {op!r}")  # pragma: no cover


def _unrolled(f: Formula, head: list, cycle: list) -> tuple[list, int, dict[Formula, list[bool]]]:
    """``head · cycle^ω`` unrolled into an equivalent lasso whose past values are
    periodic: ``(word, loop start, values of every past subformula per position)``."""
    bad = future_inside_past(f)
    if bad is not None:
        raise ValueError(f"a future operator inside the past operator of {bad}: past operators "
                         "must look back on propositional or past formulas")
    pasts = [g for g in f.subformulas() if g.op in fm.PAST_OPS]
    word: list = list(head)
    values: dict[tuple[Formula, int], bool] = {}

    def at(g: Formula, i: int) -> bool:  # propositional and past subformulas only
        key = (g, i)
        if key not in values:
            op, kids = g.op, g.children
            if op in fm.PAST_OPS:
                values[key] = _past(op, lambda j: at(kids[0], j), lambda j: at(kids[-1], j), i)
            else:
                values[key] = _propositional(g, word[i], lambda k: at(k, i))
        return values[key]

    # The values of the past subformulas at a position and its letter fix every
    # later value; at the start of each copy of the loop the letter is the same.
    seen: dict[tuple[bool, ...], int] = {}
    while True:
        start = len(word)
        word.extend(cycle)
        signature = tuple(at(g, start) for g in pasts)
        if signature in seen:
            del word[start:]
            break
        seen[signature] = start
    return word, seen[signature], {g: [at(g, i) for i in range(len(word))] for g in pasts}


def _propositional(g: Formula, letter: frozenset[str], at) -> bool:
    op, kids = g.op, g.children
    if op == fm.TRUE_OP:
        return True
    if op == fm.FALSE_OP:
        return False
    if op == fm.AP:
        return g.name in letter
    if op == fm.NOT:
        return not at(kids[0])
    if op == fm.AND:
        return all(at(k) for k in kids)
    if op == fm.OR:
        return any(at(k) for k in kids)
    if op == fm.XOR:
        return at(kids[0]) != at(kids[1])
    if op == fm.IMPLIES:
        return not at(kids[0]) or at(kids[1])
    if op == fm.EQUIV:
        return at(kids[0]) == at(kids[1])
    raise ValueError(f"not propositional: {g}")  # pragma: no cover


def _evaluate(f: Formula, word: list[frozenset[str]], loop_start: int,
              past: dict[Formula, list[bool]] | None = None) -> dict[Formula, list[bool]]:
    n = len(word)
    succ = [i + 1 for i in range(n - 1)] + [loop_start]
    values: dict[Formula, list[bool]] = dict(past or {})

    def fixpoint(step, init: bool) -> list[bool]:
        current = [init] * n
        while True:
            # Backward sweep: most values settle in the first pass.
            nxt = current[:]
            for i in range(n - 1, -1, -1):
                nxt[i] = step(i, nxt)
            if nxt == current:
                return current
            current = nxt

    for node in f.subformulas():
        if node in values:  # a past subformula, valued on the unrolled word
            continue
        op, kids = node.op, node.children
        a = values[kids[0]] if kids else None
        b = values[kids[1]] if len(kids) > 1 else None
        if op == fm.TRUE_OP:
            val = [True] * n
        elif op == fm.FALSE_OP:
            val = [False] * n
        elif op == fm.AP:
            val = [node.name in letter for letter in word]
        elif op == fm.NOT:
            val = [not x for x in a]
        elif op == fm.AND:
            val = [all(values[k][i] for k in kids) for i in range(n)]
        elif op == fm.OR:
            val = [any(values[k][i] for k in kids) for i in range(n)]
        elif op == fm.XOR:
            val = [x != y for x, y in zip(a, b)]
        elif op == fm.IMPLIES:
            val = [(not x) or y for x, y in zip(a, b)]
        elif op == fm.EQUIV:
            val = [x == y for x, y in zip(a, b)]
        elif op == fm.X_OP:
            val = [a[succ[i]] for i in range(n)]
        elif op == fm.F_OP:
            val = fixpoint(lambda i, v: a[i] or v[succ[i]], False)
        elif op == fm.G_OP:
            val = fixpoint(lambda i, v: a[i] and v[succ[i]], True)
        elif op == fm.U_OP:
            val = fixpoint(lambda i, v: b[i] or (a[i] and v[succ[i]]), False)
        elif op == fm.W_OP:
            val = fixpoint(lambda i, v: b[i] or (a[i] and v[succ[i]]), True)
        elif op == fm.R_OP:
            val = fixpoint(lambda i, v: b[i] and (a[i] or v[succ[i]]), True)
        elif op == fm.M_OP:
            val = fixpoint(lambda i, v: b[i] and (a[i] or v[succ[i]]), False)
        else:  # pragma: no cover - every operator is handled above
            raise ValueError(f"unknown operator {op!r}")
        values[node] = val
    return values


def holds_finite(formula: Formula | str, trace: Sequence[Letter]) -> bool:
    """Whether the finite, non-empty ``trace`` satisfies ``formula`` under LTLf.

    LTLf (De Giacomo & Vardi 2013): positions ``0 .. n-1``; ``X a`` is the
    strong next (there is a next position and ``a`` holds there), ``F``,
    ``G``, ``U``, ``R``, ``W``, ``M`` quantify over the positions of the trace
    only.  Bounded operators are nested ``X`` and so strong too.  Past
    operators look back from each position (see the module).  The empty
    trace has no LTLf semantics: ValueError.
    """
    f = as_formula(formula)
    word = [_letter_set(x) for x in trace]
    if not word:
        raise ValueError("LTLf is defined on non-empty traces; this trace is empty")
    n = len(word)
    memo: dict[tuple[Formula, int], bool] = {}

    def at(g: Formula, i: int) -> bool:
        key = (g, i)
        if key not in memo:
            memo[key] = _at(g, i)
        return memo[key]

    def _at(g: Formula, i: int) -> bool:
        op, kids = g.op, g.children
        later = range(i, n)
        if op == fm.TRUE_OP:
            return True
        if op == fm.FALSE_OP:
            return False
        if op == fm.AP:
            return g.name in word[i]
        if op == fm.NOT:
            return not at(kids[0], i)
        if op == fm.AND:
            return all(at(k, i) for k in kids)
        if op == fm.OR:
            return any(at(k, i) for k in kids)
        a, b = kids[0], kids[-1]
        if op == fm.XOR:
            return at(a, i) != at(b, i)
        if op == fm.IMPLIES:
            return not at(a, i) or at(b, i)
        if op == fm.EQUIV:
            return at(a, i) == at(b, i)
        if op == fm.X_OP:
            return i + 1 < n and at(a, i + 1)
        if op == fm.F_OP:
            return any(at(a, j) for j in later)
        if op == fm.G_OP:
            return all(at(a, j) for j in later)
        if op == fm.U_OP:  # b at some j, a before it
            return any(at(b, j) and all(at(a, k) for k in range(i, j)) for j in later)
        if op == fm.W_OP:  # a U b, or a at every position left
            return (any(at(b, j) and all(at(a, k) for k in range(i, j)) for j in later)
                    or all(at(a, j) for j in later))
        if op == fm.R_OP:  # b at every j unless a held at some k < j
            return all(at(b, j) or any(at(a, k) for k in range(i, j)) for j in later)
        if op == fm.M_OP:  # a & b at some j, b before it
            return any(at(a, j) and at(b, j) and all(at(b, k) for k in range(i, j)) for j in later)
        if op in fm.PAST_OPS:  # past operands may hold future operators here
            return _past(op, lambda j: at(a, j), lambda j: at(b, j), i)
        raise ValueError(f"unknown operator {op!r}")  # pragma: no cover

    return at(f, 0)
