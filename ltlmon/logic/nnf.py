"""Negation normal form: negations only on atoms, no ``->``, ``<->`` or ``xor``.

NNF keeps ``X F G U R W M``, which are closed under negation:
``!X a = X !a``, ``!F a = G !a``, ``!(a U b) = !a R !b``, ``!(a W b) = !a M !b``;
and the past operators, closed under negation too:
``!Y a = Z !a``, ``!O a = H !a``, ``!(a S b) = !a T !b``.
"""

from __future__ import annotations

from . import formula as fm
from .formula import Formula

_DUAL = {fm.F_OP: fm.G, fm.G_OP: fm.F, fm.U_OP: fm.R, fm.R_OP: fm.U, fm.W_OP: fm.M, fm.M_OP: fm.W,
         fm.Y_OP: fm.Z, fm.Z_OP: fm.Y, fm.O_OP: fm.H, fm.H_OP: fm.O, fm.S_OP: fm.T, fm.T_OP: fm.S}


def nnf(f: Formula) -> Formula:
    """An equivalent formula in negation normal form."""
    return Converter().convert(f, False)


def negate(f: Formula) -> Formula:
    """The negation of ``f``, in negation normal form."""
    return Converter().convert(f, True)


class Converter:
    """NNF conversion with a memo kept between calls, for callers that negate
    many formulas sharing subformulas (the simplifier negates every operand of
    a long bounded chain, each containing the previous one)."""

    def __init__(self) -> None:
        self.memo: dict[tuple[Formula, bool], Formula] = {}

    def convert(self, f: Formula, negated: bool) -> Formula:
        """``f`` (``negated``: ``!f``) in negation normal form."""
        known = self.memo.get((f, negated))
        if known is not None:       # (the simplifier asks again for most of its negations)
            return known
        # Explicit stack instead of recursion: long X chains nest deeply.
        stack = [(f, negated, False)]
        while stack:
            node, neg, ready = stack.pop()
            key = (node, neg)
            if key in self.memo:
                continue
            needed = self._needs(node, neg)
            missing = [k for k in needed if k not in self.memo]
            if missing and not ready:
                stack.append((node, neg, True))
                stack.extend((c, n, False) for c, n in missing)
                continue
            self.memo[key] = self._build(node, neg)
        return self.memo[(f, negated)]

    @staticmethod
    def _needs(node: Formula, neg: bool) -> list[tuple[Formula, bool]]:
        op, kids = node.op, node.children
        if op == fm.NOT:
            return [(kids[0], not neg)]
        if op == fm.IMPLIES:
            return [(kids[0], not neg), (kids[1], neg)] if neg else [(kids[0], True), (kids[1], False)]
        if op in (fm.EQUIV, fm.XOR):
            return [(k, n) for k in kids for n in (False, True)]
        return [(k, neg) for k in kids]

    def _build(self, node: Formula, neg: bool) -> Formula:
        op, kids = node.op, node.children
        get = self.memo.__getitem__
        if op == fm.TRUE_OP:
            return fm.FALSE if neg else fm.TRUE
        if op == fm.FALSE_OP:
            return fm.TRUE if neg else fm.FALSE
        if op == fm.AP:
            return fm.Not(node) if neg else node
        if op == fm.NOT:
            return get((kids[0], not neg))
        if op == fm.AND:
            parts = [get((k, neg)) for k in kids]
            return fm.Or(*parts) if neg else fm.And(*parts)
        if op == fm.OR:
            parts = [get((k, neg)) for k in kids]
            return fm.And(*parts) if neg else fm.Or(*parts)
        if op == fm.IMPLIES:
            a, b = kids
            if neg:  # !(a -> b) = a & !b
                return fm.And(get((a, False)), get((b, True)))
            return fm.Or(get((a, True)), get((b, False)))
        if op in (fm.EQUIV, fm.XOR):
            a, b = kids
            pa, na, pb, nb = get((a, False)), get((a, True)), get((b, False)), get((b, True))
            equal = fm.Or(fm.And(pa, pb), fm.And(na, nb))
            differ = fm.Or(fm.And(pa, nb), fm.And(na, pb))
            positive = equal if op == fm.EQUIV else differ
            negative = differ if op == fm.EQUIV else equal
            return negative if neg else positive
        if op == fm.X_OP:
            return fm.X(get((kids[0], neg)))
        parts = [get((k, neg)) for k in kids]
        ctor = _DUAL[op] if neg else fm.CONSTRUCTORS[op]
        return ctor(*parts)
