"""Containment-based simplification: operands of a top-level ``&`` or ``|`` (or of one
under a top-level ``F`` or ``G``) that another operand makes redundant, found with
automata (as Spot's simplifier does with its containment checks).

``A & B`` is ``B`` when ``L(B) ⊆ L(A)``, and ``A | B`` is ``B`` when ``L(A) ⊆ L(B)``.
Inclusion is decided exactly, ``L(f) ⊆ L(g)`` iff ``L(f) ∩ L(!g)`` is empty, on the
raw tableaux of ``f`` and ``!g`` (no reductions: the emptiness check needs any
automaton, not a small one).  The syntactic rules of
:mod:`ltlmon.logic.simplify` miss such pairs where the implication is semantic, e.g.
``G(a -> F b) & ((X a U b) | X(!a R (!a | !b))) = G(a -> F b)``.

Junctions below the top level (:func:`drop_nested_redundant_operands`) get the same
rule, for pairs of temporal operands where the one to drop has no atom of its own.

Only formulas up to :data:`MAX_SIZE` nodes with at most :data:`MAX_OPERANDS`
operands are tried, and a tableau above :data:`MAX_STATES` states gives up on that
pair (the operand is kept): each pair costs two tableaux and a product.  A pair is
not tried where the smaller side reads a first letter that the other does not
(:meth:`_Inclusion.first_letters_within`, a BDD implication): on the literature set
that leaves 16 of the 41 nested pairs, and the top-level checks take a third less time.
"""

from __future__ import annotations

from collections.abc import Callable

from ..automata.automaton import Automaton
from ..automata.guards import FALSE, Alphabet, Guard
from ..errors import TooLarge
from ..logic import formula as fm
from ..logic.formula import Formula
from ..logic.nnf import negate
from .product import intersection_is_empty
from .tableau import Tableau, tableau_tgba

MAX_SIZE = 80
MAX_OPERANDS = 6
MAX_STATES = 64


def included(f: Formula, g: Formula, alphabet: Alphabet) -> bool | None:
    """``L(f) ⊆ L(g)`` for NNF formulas over ``alphabet``; None when a tableau is too large."""
    return _Inclusion(alphabet).included(f, g)


class _Inclusion:
    """Inclusion checks over one alphabet, each operand's tableau and its negation's
    built once (a junction of k operands asks up to k(k-1) pairs)."""

    def __init__(self, alphabet: Alphabet):
        self.alphabet = alphabet
        self.tableaux: dict[Formula, Automaton | None] = {}
        self.expansion = Tableau(alphabet)

    def first_letters_within(self, f: Formula, g: Formula) -> bool:
        """Whether each letter that a term of ``f`` reads first, some term of ``g`` reads:
        necessary for ``L(f) ⊆ L(g)`` where ``f``'s terms lead to non-empty states, and
        cheaper than the automata (``p & X p ⊆ !p & X !p`` fails here)."""
        return _reads(self.expansion.terms(f)).implies(_reads(self.expansion.terms(g)))

    def tableau(self, f: Formula) -> Automaton | None:
        if f not in self.tableaux:
            try:
                self.tableaux[f] = tableau_tgba(f, self.alphabet, merge_successors=False, limit=MAX_STATES)
            except TooLarge:
                self.tableaux[f] = None
        return self.tableaux[f]

    def included(self, f: Formula, g: Formula) -> bool | None:
        left, right = self.tableau(f), self.tableau(negate(g))
        if left is None or right is None:
            return None
        return intersection_is_empty(left, right)


def _reads(terms) -> Guard:
    """The letters that some of ``terms`` reads."""
    letters = FALSE
    for guard, _, _ in terms:
        letters = letters | guard
    return letters


def drop_redundant_operands(f: Formula, alphabet: Alphabet) -> Formula:
    """``f`` without the operands of its top-level ``&`` (``|``) that another operand
    implies (is implied by); ``f`` itself when nothing goes or it is too large to try.
    Under a top-level ``F`` over ``|`` (``G`` over ``&``), over which it distributes,
    the operands are compared under it: ``F(a | b)`` is ``F b`` when ``F a ⊆ F b``
    (the simplifier's ``F(G a | GF b)`` for ``FG a | GF b``), ``G(a & b)`` is ``G b``
    when ``G b ⊆ G a``."""
    if f.op == fm.F_OP and f.children[0].op == fm.OR:
        inner = _drop(f.children[0], alphabet, fm.F)
        return f if inner is f.children[0] else fm.F(inner)
    if f.op == fm.G_OP and f.children[0].op == fm.AND:
        inner = _drop(f.children[0], alphabet, fm.G)
        return f if inner is f.children[0] else fm.G(inner)
    return _drop(f, alphabet, None)


def drop_nested_redundant_operands(f: Formula, alphabet: Alphabet) -> Formula:
    """``f`` with :func:`drop_redundant_operands`'s rule applied to every junction below
    its top level whose operands are not all Boolean, innermost first: replacing a
    subformula by an equivalent one keeps ``f``'s language (Spot's simplifier checks
    containment at every junction too).  ``G(a -> X(X !b | (c U (!c U (c U (!b | d))))))``:
    ``X !b`` implies the ``U`` beside it, so goes (5 TGBA states, not 6).  ``f`` itself
    when nothing goes."""
    inclusion = None                # built for the first junction tried
    done: dict[Formula, Formula] = {}
    temporal: dict[Formula, bool] = {}     # of the original subformulas, bottom-up
    for g in f.subformulas():       # children first, without recursion (bounded chains are deep)
        kids = g.children
        if not kids:
            done[g], temporal[g] = g, False
            continue
        temporal[g] = g.op not in _BOOLEAN_OPS or any(temporal[k] for k in kids)
        new = [done[k] for k in kids]
        h = g if all(a is b for a, b in zip(new, kids)) else fm.rebuild(g, new)
        # (only pairs of temporal operands are tried: junctions with one or none are most)
        if (g is not f and h.op in (fm.AND, fm.OR) and h.size <= MAX_SIZE
                and sum(temporal[k] for k in kids) > 1):
            inclusion = inclusion or _Inclusion(alphabet)
            h = _drop(h, alphabet, None, inclusion, within=True)
        done[g] = h
    return done[f]


_BOOLEAN_OPS = frozenset({fm.AP, fm.NOT, fm.AND, fm.OR, fm.TRUE_OP, fm.FALSE_OP})


def _drop(f: Formula, alphabet: Alphabet, under: Callable[[Formula], Formula] | None,
          inclusion: "_Inclusion | None" = None, within: bool = False) -> Formula:
    """The operands of the junction ``f`` less those another makes redundant, compared
    as ``under(operand)`` (as they are when ``under`` is None); ``inclusion``: the
    checks to use (a fresh set when None); ``within``: try only the pairs of temporal
    operands where the one to drop has no atom that the other lacks (the usual case;
    the nested junctions are many, and the syntactic rules see to Boolean operands:
    ``a | F a``)."""
    if f.op not in (fm.AND, fm.OR) or f.size > MAX_SIZE or len(f.children) > MAX_OPERANDS:
        return f
    inclusion = inclusion or _Inclusion(alphabet)
    kept = list(f.children)
    atoms = {k: set(k.atoms()) for k in kept}
    for candidate in list(kept):
        for other in kept:
            # operands over disjoint atoms imply each other only when one is valid or
            # unsatisfiable on its own, which the syntactic rules have seen to already
            if other is candidate or atoms[other].isdisjoint(atoms[candidate]):
                continue
            if within and (not atoms[candidate] <= atoms[other] or candidate.is_boolean or other.is_boolean):
                continue
            # A & B: drop A when B ⊆ A;  A | B: drop A when A ⊆ B
            small, large = (other, candidate) if f.op == fm.AND else (candidate, other)
            if under is not None:
                small, large = under(small), under(large)
            # (a pair whose smaller side reads a first letter the other does not is not
            # tried: cheap, and lost only where that letter leads to an empty state)
            if not inclusion.first_letters_within(small, large):
                continue
            if inclusion.included(small, large):
                kept.remove(candidate)
                break
    if len(kept) == len(f.children):
        return f
    return fm.And(*kept) if f.op == fm.AND else fm.Or(*kept)
