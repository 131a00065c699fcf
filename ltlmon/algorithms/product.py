"""Synchronous product (intersection) of generalised Büchi automata."""

from __future__ import annotations

from collections.abc import Iterator

from ..automata.automaton import Automaton, Edge, _has_accepting_cycle
from ..automata.explore import Exploration
from ..automata.guards import FALSE, Guard


def product(a: Automaton, b: Automaton) -> Automaton:
    """An automaton for L(a) ∩ L(b); acceptance sets of ``b`` come after those of ``a``.

    Both automata must have the same alphabet (same atoms in the same order).
    """
    edges = [[Edge(t, Guard(g), m) for t, g, m in row] for row in _rows(a, b)]
    return Automaton(a.alphabet, edges, num_sets=a.num_sets + b.num_sets)


def intersection_is_empty(a: Automaton, b: Automaton) -> bool:
    """Whether L(a) ∩ L(b) is empty: ``product(a, b).is_empty()``, without building the
    product's edges (the WDBA checks and the containment checks only ask this)."""
    out: list[dict[int, int]] = []
    for row in _rows(a, b):
        marks: dict[int, int] = {}
        for t, _, m in row:
            marks[t] = marks.get(t, 0) | m
        out.append(marks)
    return not _has_accepting_cycle(out, [[] for _ in out], (1 << (a.num_sets + b.num_sets)) - 1)


def _rows(a: Automaton, b: Automaton) -> Iterator[list[tuple[int, object, int]]]:
    """The reachable product's states in order of discovery (state 0: the initial pair),
    each as its edges ``(target, BDD node, marks)``, the marks of ``b`` after ``a``'s."""
    if a.alphabet != b.alphabet:
        raise ValueError(f"product of automata over different atoms: {a.atoms} and {b.atoms}")
    shift = a.num_sets
    states = Exploration([(a.initial, b.initial)])
    empty = FALSE.node
    for _, (p, q) in states:
        row = []
        # BDD nodes, not guards, for the pairs of edges: most pairs read no common letter
        # (the WDBA checks' products with complete automata), and need no guard object
        right = [(f.guard.node, f.dst, f.marks << shift) for f in b.edges[q]]
        for e in a.edges[p]:
            left = e.guard.node
            for node, dst, marks in right:
                g = left & node
                if g != empty:
                    row.append((states.number((e.dst, dst)), g, e.marks | marks))
        yield row
