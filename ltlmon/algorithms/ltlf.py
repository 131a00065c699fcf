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
weak next ``N`` (``!X a = N !a``, unlike LTL's ``!X a = X !a``).  A DFA state
is the obligation on the rest of the trace: a positive boolean combination,
kept as an absorbed DNF (a set of cubes), of elements ``S(φ)`` ("the rest is
non-empty and satisfies φ") and ``W(φ)`` ("the rest is empty or satisfies
φ").  Reading a letter progresses both to the one-step unfolding of ``φ``
(``a U b = b | (a & X(a U b))``, ``a R b = b & (a | N(a R b))``, ...); the
trace may end in a state with a cube of ``W`` elements only.  Elements are
subformulas of the NNF, so there are finitely many absorbed DNFs and the
construction terminates; :func:`ltlmon.algorithms.monitor.monitor_automaton` minimises
the result.  Letters are never enumerated: a node's progression is computed
once for all letters, as a partition of them (guards) by the obligation left.
"""

from __future__ import annotations

from ..automata.explore import Exploration
from ..automata.guards import TRUE, Alphabet, Guard
from ..logic import formula as fm
from ..logic.formula import Formula

# NNF node kinds; a node is (kind, *args) with args node ids or, for literals, (bit, positive).
_TRUE, _FALSE, _LIT, _AND, _OR, _X, _N, _F, _G, _U, _R, _W, _M = range(13)

Cube = frozenset  # of elements: node id * 2 + 1 for S(node), node id * 2 for W(node)
Dnf = frozenset  # of cubes; frozenset() is false, {frozenset()} is true
TRUE_DNF: Dnf = frozenset({frozenset()})
FALSE_DNF: Dnf = frozenset()


class _Nodes:
    """Hash-consed NNF nodes with strong (``X``) and weak (``N``) next."""

    def __init__(self) -> None:
        self.nodes: list[tuple] = []
        self.ids: dict[tuple, int] = {}
        self.true = self.add((_TRUE,))
        self.false = self.add((_FALSE,))

    def add(self, node: tuple) -> int:
        i = self.ids.get(node)
        if i is None:
            i = self.ids[node] = len(self.nodes)
            self.nodes.append(node)
        return i

    def junction(self, kind: int, parts: list[int]) -> int:
        unit, zero = (self.true, self.false) if kind == _AND else (self.false, self.true)
        flat: list[int] = []
        for p in parts:
            node = self.nodes[p]
            if p == zero:
                return zero
            if p == unit:
                continue
            flat.extend(node[1:] if node[0] == kind else (p,))
        flat = sorted(set(flat))
        if not flat:
            return unit
        return flat[0] if len(flat) == 1 else self.add((kind, *flat))

    def convert(self, f: Formula, bit: dict[str, int]) -> int:
        """The NNF node of ``f`` (iterative: bounded operators nest deeply)."""
        pos: dict[Formula, int] = {}
        neg: dict[Formula, int] = {}
        add = self.add

        def AND(*parts: int) -> int:
            return self.junction(_AND, list(parts))

        def OR(*parts: int) -> int:
            return self.junction(_OR, list(parts))

        for node in f.subformulas():  # children first
            op, kids = node.op, node.children
            p = [pos[k] for k in kids]
            n = [neg[k] for k in kids]
            if op == fm.TRUE_OP:
                pos[node], neg[node] = self.true, self.false
            elif op == fm.FALSE_OP:
                pos[node], neg[node] = self.false, self.true
            elif op == fm.AP:
                pos[node], neg[node] = add((_LIT, bit[node.name], True)), add((_LIT, bit[node.name], False))
            elif op == fm.NOT:
                pos[node], neg[node] = n[0], p[0]
            elif op == fm.AND:
                pos[node], neg[node] = AND(*p), OR(*n)
            elif op == fm.OR:
                pos[node], neg[node] = OR(*p), AND(*n)
            elif op == fm.IMPLIES:
                pos[node], neg[node] = OR(n[0], p[1]), AND(p[0], n[1])
            elif op in (fm.EQUIV, fm.XOR):
                same, differ = OR(AND(p[0], p[1]), AND(n[0], n[1])), OR(AND(p[0], n[1]), AND(n[0], p[1]))
                pos[node], neg[node] = (same, differ) if op == fm.EQUIV else (differ, same)
            elif op == fm.X_OP:  # the negation of a strong next is a weak next
                pos[node], neg[node] = add((_X, p[0])), add((_N, n[0]))
            elif op == fm.F_OP:
                pos[node], neg[node] = add((_F, p[0])), add((_G, n[0]))
            elif op == fm.G_OP:
                pos[node], neg[node] = add((_G, p[0])), add((_F, n[0]))
            else:  # U R W M, each dual to another on finite traces as on infinite ones
                kind, dual = {fm.U_OP: (_U, _R), fm.R_OP: (_R, _U), fm.W_OP: (_W, _M), fm.M_OP: (_M, _W)}[op]
                pos[node], neg[node] = add((kind, p[0], p[1])), add((dual, n[0], n[1]))
        return pos[f]


def _and(a: Dnf, b: Dnf) -> Dnf:
    if not a or not b:
        return FALSE_DNF
    if a == TRUE_DNF:
        return b
    if b == TRUE_DNF:
        return a
    return _absorb({x | y for x in a for y in b})


def _or(a: Dnf, b: Dnf) -> Dnf:
    if a == TRUE_DNF or b == TRUE_DNF:
        return TRUE_DNF
    return _absorb(set(a) | set(b))


def _absorb(cubes) -> Dnf:
    """Drop W(φ) next to S(φ) in a cube (S implies W), then cubes implied by others."""
    tidy = []
    for c in cubes:
        weak_implied = [e for e in c if not e & 1 and e | 1 in c]
        tidy.append(c.difference(weak_implied) if weak_implied else c)
    if len(tidy) == 1:
        return frozenset(tidy)
    unique = set(tidy)
    # c is implied by k (so c | k == k) when each element of k is implied by one of c
    return frozenset(c for c in unique
                     if not any(k is not c and len(k) <= len(c) and _implies(c, k) for k in unique))


def _implies(c: frozenset, k: frozenset) -> bool:
    return all(e in c or (not e & 1 and e | 1 in c) for e in k)


Partition = dict  # Dnf -> Guard: the letters on which an obligation progresses to that Dnf


def _combine(left: Partition, right: Partition, op) -> Partition:
    """The partition of ``op(x, y)`` for ``x`` from ``left`` and ``y`` from ``right``."""
    out: Partition = {}
    for d1, g1 in left.items():
        for d2, g2 in right.items():
            g = g1 & g2
            if g:
                d = op(d1, d2)
                out[d] = out[d] | g if d in out else g
    return out


class _Progression:
    """One-step progression of NNF nodes, for all letters at once: ``step(node)``
    partitions the letters by the obligation left on the rest of the trace."""

    def __init__(self, nodes: _Nodes, alphabet: Alphabet) -> None:
        self.nodes = nodes.nodes
        self.true, self.false = nodes.true, nodes.false
        self.alphabet = alphabet
        self.memo: dict[int, Partition] = {}

    def element(self, node: int, strong: bool) -> Dnf:
        if node == self.true:
            return TRUE_DNF if not strong else frozenset({frozenset({node * 2 + 1})})
        if node == self.false and strong:
            return FALSE_DNF
        return frozenset({frozenset({node * 2 + strong})})

    def step(self, node: int) -> Partition:
        """The obligation on the rest of the trace for ``node`` to hold at a
        position, per set of letters read there."""
        hit = self.memo.get(node)
        if hit is not None:
            return hit
        kind, *args = self.nodes[node]
        if kind == _TRUE:
            out = {TRUE_DNF: TRUE}
        elif kind == _FALSE:
            out = {FALSE_DNF: TRUE}
        elif kind == _LIT:
            bit, positive = args
            atom = self.alphabet.var(bit.bit_length() - 1)
            out = {TRUE_DNF: atom if positive else ~atom, FALSE_DNF: ~atom if positive else atom}
        elif kind in (_AND, _OR):
            op, out = (_and, {TRUE_DNF: TRUE}) if kind == _AND else (_or, {FALSE_DNF: TRUE})
            for a in args:
                out = _combine(out, self.step(a), op)
        elif kind == _X:
            out = {self.element(args[0], True): TRUE}
        elif kind == _N:
            out = {self.element(args[0], False): TRUE}
        elif kind == _F:
            out = _combine(self.step(args[0]), {self.element(node, True): TRUE}, _or)
        elif kind == _G:
            out = _combine(self.step(args[0]), {self.element(node, False): TRUE}, _and)
        else:
            a, b = (self.step(x) for x in args)
            again = {self.element(node, kind in (_U, _M)): TRUE}  # U and M are eventualities: strong
            if kind in (_U, _W):  # b | (a & next)
                out = _combine(b, _combine(a, again, _and), _or)
            else:  # R, M: b & (a | next)
                out = _combine(b, _combine(a, again, _or), _and)
        self.memo[node] = out
        return out

    def successor(self, state: Dnf) -> Partition:
        out: Partition = {FALSE_DNF: TRUE}
        for cube in state:
            part: Partition = {TRUE_DNF: TRUE}
            for e in cube:
                part = _combine(part, self.step(e >> 1), _and)
            out = _combine(out, part, _or)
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
    empty trace.
    """
    nodes = _Nodes()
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
