"""Syntactic classes of NNF formulas.

* eventual (``f ≡ F f``) and universal (``f ≡ G f``) formulas, and the
  suspendable ones that are both (``GF a``, ``FG a``): their truth does not
  depend on any finite prefix;
* the syntactic Manna-Pnueli classes of Černá & Pelánek (MFCS 2003): safety,
  guarantee and obligation.
"""

from __future__ import annotations

from . import formula as fm
from .formula import Formula


def is_eventual(f: Formula) -> bool:
    """Syntactic check that ``f`` is equivalent to ``F f`` (a "pure eventuality")."""
    op, kids = f.op, f.children
    if op in (fm.TRUE_OP, fm.FALSE_OP, fm.F_OP):
        return True
    if op in (fm.AND, fm.OR):
        return all(is_eventual(k) for k in kids)
    if op in (fm.X_OP, fm.G_OP):
        return is_eventual(kids[0])
    if op in (fm.U_OP, fm.M_OP):
        return is_eventual(kids[1]) and (op == fm.U_OP or is_eventual(kids[0]))
    return False


def is_universal(f: Formula) -> bool:
    """Syntactic check that ``f`` is equivalent to ``G f`` (a "pure invariant")."""
    op, kids = f.op, f.children
    if op in (fm.TRUE_OP, fm.FALSE_OP, fm.G_OP):
        return True
    if op in (fm.AND, fm.OR):
        return all(is_universal(k) for k in kids)
    if op in (fm.X_OP, fm.F_OP):
        return is_universal(kids[0])
    if op in (fm.R_OP, fm.W_OP):
        return is_universal(kids[1]) and (op == fm.R_OP or is_universal(kids[0]))
    return False


def is_suspendable(f: Formula) -> bool:
    """Both eventual and universal: ``f ≡ X f``, its truth ignores any finite prefix."""
    return is_eventual(f) and is_universal(f)


def is_syntactic_safety(f: Formula) -> bool:
    """NNF ``f`` built from literals with & | X G R W only."""
    return all(n.op not in (fm.F_OP, fm.U_OP, fm.M_OP) for n in f.subformulas())


def is_syntactic_guarantee(f: Formula) -> bool:
    """NNF ``f`` built from literals with & | X F U M only."""
    return all(n.op not in (fm.G_OP, fm.R_OP, fm.W_OP) for n in f.subformulas())


def is_syntactic_obligation(f: Formula) -> bool:
    """NNF ``f`` is a positive Boolean combination, under X, of safety and guarantee formulas."""
    if is_syntactic_safety(f) or is_syntactic_guarantee(f):
        return True
    if f.op in (fm.AND, fm.OR, fm.X_OP):
        return all(is_syntactic_obligation(k) for k in f.children)
    return False
