"""Finite-trace LTL (LTLf, De Giacomo & Vardi, IJCAI 2013): a DFA by progression.

On a finite trace ``X`` is the *strong* next (false at the last position) and
``!X !a`` the weak next; ``F``/``U``/``M`` need their eventuality inside the
trace, ``G``/``R``/``W`` may be cut short by its end.  Bounded operators are
nested strong ``X``, so ``X[n] a`` needs ``n`` more positions, ``F[i..j] a``
needs ``a`` at a position in ``[i, j]`` that exists, and ``G[i..j] a`` needs
every position up to ``j`` to exist (the weak reading is ``!F[i..j] !a``).

Construction: formula progression (Bacchus & Kabanza 1998; the LTLf
automaton of De Giacomo & Vardi with the end-of-trace test of its
``δ(·, ε)``).  The formula is put in a negation normal form that keeps a
weak next ``N`` (:mod:`ltlmon.algorithms.ltlf_nnf`).  A DFA state is the
obligation on the rest of the trace: a positive boolean combination, kept as
a DNF (a set of cubes), of elements ``S(φ)`` ("the rest is non-empty and
satisfies φ") and ``W(φ)`` ("the rest is empty or satisfies φ").  Reading a
letter progresses both to the one-step unfolding of ``φ`` (``a U b = b | (a
& X(a U b))``, ``a R b = b & (a | N(a R b))``, ...); the trace may end in a
state with a cube of ``W`` elements only.

What keeps the exploration small is *absorption modulo implication*: in a
cube, an element implied by another is dropped; a cube that implies another
cube of the DNF is dropped (:meth:`~ltlmon.algorithms.ltlf_nnf.Nodes.implies`
decides implication between elements).  Both keep the obligation's meaning,
so states stay exact, and equivalent obligations more often get one name:
after two requests of ``G(req -> F[0..n] ack)`` the two pending deadlines
are one (the earlier implies the later), so the construction meets n + 2
obligations where plain absorption meets 2^n.  Elements are subformulas of
the NNF, so there are finitely many DNFs and the construction terminates;
the caller minimises the result.  Letters are never enumerated: a node's
progression is computed once for all letters, as a partition of them
(guards) by the obligation left.
"""

from __future__ import annotations

from ..automata.dfa import DFA
from ..automata.explore import Exploration
from ..automata.guards import FALSE, TRUE, Alphabet, Guard
from ..logic import formula as fm
from ..logic.formula import Formula
from ..logic.parser import as_formula
from .collector import collector_paused
from .ltlf_nnf import AND, G, LIT, N, OR, U, M, W, X, F, Nodes
from .ltlf_nnf import FALSE as FALSE_NODE
from .ltlf_nnf import TRUE as TRUE_NODE
from .minimize import minimize_moore, quotient
from .past import abstract_past, moore_product

Cube = frozenset  # of elements: node id * 2 + 1 for S(node), node id * 2 for W(node)
Dnf = frozenset  # of cubes; frozenset() is false, {frozenset()} is true
TRUE_DNF: Dnf = frozenset({frozenset()})
FALSE_DNF: Dnf = frozenset()

Partition = dict  # Dnf -> Guard: the letters on which an obligation progresses to that Dnf


class _Progression:
    """One-step progression of NNF nodes, for all letters at once: ``step(node)``
    partitions the letters by the obligation left on the rest of the trace."""

    def __init__(self, nodes: Nodes, alphabet: Alphabet) -> None:
        self.nodes = nodes
        self.true, self.false = nodes.true, nodes.false
        self.alphabet = alphabet
        self.memo: dict[int, Partition] = {}
        self._element_implies: dict[tuple[int, int], bool] = {}
        self._absorbed: dict[frozenset, Dnf] = {}

    # -- obligations -------------------------------------------------------------------
    def implies(self, e: int, k: int) -> bool:
        """Whether element ``e`` implies element ``k`` (``S(a) ⊨ S(b)``, ``S(a) ⊨ W(b)``
        and ``W(a) ⊨ W(b)`` when ``a ⊨ b``; ``W(false)``, "the rest is empty", implies
        every ``W``; a ``W`` never implies an ``S``)."""
        if e == k:
            return True
        key = (e, k)
        hit = self._element_implies.get(key)
        if hit is None:
            if not e & 1 and k & 1:
                hit = False
            elif e == self.false * 2:
                hit = True
            else:
                hit = self.nodes.implies(e >> 1, k >> 1)
            self._element_implies[key] = hit
        return hit

    def _cube(self, elements) -> Cube | None:
        """The cube of ``elements`` without those another implies; None when
        contradictory ("the rest is empty" beside "the rest is non-empty")."""
        elements = set(elements)
        if self.false * 2 in elements and any(e & 1 for e in elements):
            return None
        if len(elements) > 1:
            # Drop an element that another kept element implies.  Each dropped one is
            # implied by what was kept when it went, so the cube keeps its meaning
            # (implication is only known one way at times: no pairwise rule is safe).
            kept = sorted(elements)
            for e in sorted(elements, reverse=True):
                if any(k != e and self.implies(k, e) for k in kept):
                    kept.remove(e)
            elements = kept
        return frozenset(elements)

    def _cube_implies(self, c: Cube, k: Cube) -> bool:
        return all(any(self.implies(e, x) for e in c) for x in k)

    def absorb(self, cubes) -> Dnf:
        """The DNF of ``cubes`` with each cube reduced and the cubes that imply
        another dropped (``c | k == k`` when ``c ⊨ k``)."""
        key = frozenset(cubes)
        hit = self._absorbed.get(key)
        if hit is not None:
            return hit
        tidy = {c for c in (self._cube(c) for c in key) if c is not None}
        if frozenset() in tidy:
            out = TRUE_DNF
        elif len(tidy) <= 1:
            out = frozenset(tidy)
        else:
            # Drop a cube that implies another kept cube (c | k == k), largest first.
            kept = sorted(tidy, key=lambda c: (len(c), sorted(c)))
            for c in reversed(list(kept)):
                if any(k is not c and self._cube_implies(c, k) for k in kept):
                    kept.remove(c)
            out = frozenset(kept)
        self._absorbed[key] = out
        return out

    def conj(self, a: Dnf, b: Dnf) -> Dnf:
        if not a or not b:
            return FALSE_DNF
        if a == TRUE_DNF:
            return b
        if b == TRUE_DNF:
            return a
        return self.absorb({x | y for x in a for y in b})

    def disj(self, a: Dnf, b: Dnf) -> Dnf:
        if a == TRUE_DNF or b == TRUE_DNF:
            return TRUE_DNF
        if not a:
            return b
        if not b:
            return a
        return self.absorb(a | b)

    def combine(self, left: Partition, right: Partition, op) -> Partition:
        """The partition of ``op(x, y)`` for ``x`` from ``left`` and ``y`` from ``right``."""
        out: Partition = {}
        for d1, g1 in left.items():
            for d2, g2 in right.items():
                g = g1 & g2
                if g:
                    d = op(d1, d2)
                    out[d] = out[d] | g if d in out else g
        return out

    # -- progression -------------------------------------------------------------------
    def element(self, node: int, strong: bool) -> Dnf:
        if node == self.true and not strong:
            return TRUE_DNF
        if node == self.false and strong:
            return FALSE_DNF
        return frozenset({frozenset({node * 2 + strong})})

    def step(self, node: int) -> Partition:
        """The obligation on the rest of the trace for ``node`` to hold at a
        position, per set of letters read there."""
        hit = self.memo.get(node)
        if hit is not None:
            return hit
        kind, *args = self.nodes.nodes[node]
        conj, disj, combine = self.conj, self.disj, self.combine
        if kind == TRUE_NODE:
            out = {TRUE_DNF: TRUE}
        elif kind == FALSE_NODE:
            out = {FALSE_DNF: TRUE}
        elif kind == LIT:
            bit, positive = args
            atom = self.alphabet.var(bit.bit_length() - 1)
            out = {TRUE_DNF: atom if positive else ~atom, FALSE_DNF: ~atom if positive else atom}
        elif kind in (AND, OR):
            op, out = (conj, {TRUE_DNF: TRUE}) if kind == AND else (disj, {FALSE_DNF: TRUE})
            for a in args:
                out = combine(out, self.step(a), op)
        elif kind == X:
            out = {self.element(args[0], True): TRUE}
        elif kind == N:
            out = {self.element(args[0], False): TRUE}
        elif kind == F:
            out = combine(self.step(args[0]), {self.element(node, True): TRUE}, disj)
        elif kind == G:
            out = combine(self.step(args[0]), {self.element(node, False): TRUE}, conj)
        else:
            a, b = (self.step(x) for x in args)
            again = {self.element(node, kind in (U, M)): TRUE}  # U and M are eventualities: strong
            if kind in (U, W):  # b | (a & next)
                out = combine(b, combine(a, again, conj), disj)
            else:  # R, M: b & (a | next)
                out = combine(b, combine(a, again, disj), conj)
        self.memo[node] = out
        return out

    def successor(self, state: Dnf) -> Partition:
        out: Partition = {FALSE_DNF: TRUE}
        for cube in state:
            part: Partition = {TRUE_DNF: TRUE}
            for e in sorted(cube):
                part = self.combine(part, self.step(e >> 1), self.conj)
            out = self.combine(out, part, self.disj)
        return out


def accepts_at_end(state: Dnf) -> bool:
    """Whether the trace may end with this obligation left: a cube of weak elements only."""
    return any(all(not e & 1 for e in cube) for cube in state)


def ltlf_dfa(f: Formula, alphabet: Alphabet) -> tuple[list[list[tuple[Guard, int]]], list[bool | None]]:
    """The LTLf DFA of ``f`` over the letters of ``alphabet`` (bitmasks over its atoms).

    Returns ``(delta, accepting)``: ``delta[q]`` lists ``(guard, successor)``
    pairs with disjoint guards covering every letter, ordered (and states
    numbered) by the least letter of each guard, as a letter-by-letter
    exploration would; ``accepting[q]`` is whether a non-empty trace ending
    in ``q`` satisfies ``f`` under LTLf.  State 0 is the initial state, never
    re-entered, and its ``accepting`` is None: LTLf has no verdict on the
    empty trace.  Not minimal: the caller minimises.  Past operators: the
    future part's DFA in product with their observer (:mod:`.past`).
    """
    if f.has_past:
        abstraction = abstract_past(f, alphabet)
        return moore_product(abstraction, *ltlf_dfa(abstraction.future, abstraction.extended))
    if f.op == fm.AND and len(f.children) >= COMPOSE_AT:
        return _conjunction([_minimal_part(g, alphabet) for g in f.children])
    return _progression_dfa(f, alphabet)


# A top-level conjunction of this many operands or more is built compositionally:
# each operand's minimal DFA apart, then their product (as Spot's ltlf2dfa and Lydia
# do).  Progressing all operands at once combines every operand's partition in every
# state, which dominates on process models (10 Declare constraints: 7.1 s -> see
# benchmarks/results/finite_traces.txt).
COMPOSE_AT = 3


def _minimal_part(f: Formula, alphabet: Alphabet) -> tuple[list, list]:
    """The minimal DFA of one conjunct (state 0 initial, output None, never re-entered)."""
    delta, accepting = ltlf_dfa(f, alphabet)
    classes = minimize_moore(delta, [("start",) if a is None else a for a in accepting])
    delta, accepting, _ = quotient(delta, accepting, classes)
    return delta, accepting


def _conjunction(parts: list[tuple[list, list]]) -> tuple[list[list[tuple[Guard, int]]], list[bool | None]]:
    """The product of the conjuncts' DFAs (accepting where all are); a product state
    in which some conjunct sits in its rejecting sink is one shared rejecting sink."""
    sinks = [{q for q, row in enumerate(d) if o[q] is False and all(t == q for _, t in row)} for d, o in parts]
    dead = "dead"
    start = tuple(0 for _ in parts)
    states: Exploration = Exploration([start])
    delta: list[list[tuple[Guard, int]]] = []
    for _, key in states:
        if key == dead:
            delta.append([(TRUE, states.number(dead))])
            continue
        rows: list[tuple[Guard, tuple]] = [(TRUE, ())]
        to_sink = FALSE
        for (d, _), q, sink in zip(parts, key, sinks):
            grown = []
            for g, tail in rows:
                for h, t in d[q]:
                    gh = g & h
                    if not gh:
                        continue
                    if t in sink:
                        to_sink = to_sink | gh
                    else:
                        grown.append((gh, tail + (t,)))
            rows = grown
        merged: dict = {}
        for g, tail in rows:
            merged[tail] = merged[tail] | g if tail in merged else g
        if to_sink:
            merged[dead] = to_sink
        row = sorted(merged.items(), key=lambda item: item[1].some_letter())
        delta.append([(g, states.number(k)) for k, g in row])
    accepting: list[bool | None] = [None] + [
        False if k == dead else all(o[q] for (_, o), q in zip(parts, k)) for k in states.keys[1:]]
    return delta, accepting


def _progression_dfa(f: Formula, alphabet: Alphabet) -> tuple[list[list[tuple[Guard, int]]], list[bool | None]]:
    """:func:`ltlf_dfa` of a future formula, by progression (see the module)."""
    nodes = Nodes()
    root = nodes.convert(f, {a: 1 << i for i, a in enumerate(alphabet.atoms)})
    prog = _Progression(nodes, alphabet)
    states: Exploration[Dnf | None] = Exploration([None])  # None: the initial state
    delta: list[list[tuple[Guard, int]]] = []
    for _, state in states:
        partition = prog.step(root) if state is None else prog.successor(state)
        row = sorted(((g, d) for d, g in partition.items()), key=lambda item: item[0].some_letter())
        delta.append([(g, states.number(d)) for g, d in row])
    accepting: list[bool | None] = [None] + [accepts_at_end(s) for s in states.keys[1:]]
    return delta, accepting


@collector_paused
def minimal_dfa(formula: Formula | str) -> DFA:
    """The minimal complete DFA of ``formula`` under LTLf (strong ``X``), over
    the formula's atoms in order of appearance.

    LTLf gives the empty trace no verdict, so the initial state's acceptance
    is free as long as no non-empty trace returns to it: of the two minimal
    machines (empty trace rejected or accepted) the smaller is returned, the
    rejecting one on a tie.  MONA's DFAs (``ltlf2dfa``) accept or reject the
    empty trace by their own encoding, so their sizes can differ by that state.
    """
    f = as_formula(formula)
    alphabet = Alphabet(f.atoms())
    delta, accepting = ltlf_dfa(f, alphabet)
    best = None
    for empty in (False, True):
        outputs = [empty if a is None else a for a in accepting]
        classes = minimize_moore(delta, outputs)
        if best is None or max(classes) < max(best[0]):
            best = classes, outputs
    classes, outputs = best
    new_delta, new_outputs, _ = quotient(delta, outputs, classes)
    return DFA(alphabet, new_delta, [bool(a) for a in new_outputs], str(f))
