"""Synchronous product (intersection) of generalised Büchi automata."""

from __future__ import annotations

from ..automata.automaton import Automaton, Edge
from ..automata.explore import Exploration
from ..automata.guards import FALSE, Guard


def product(a: Automaton, b: Automaton) -> Automaton:
    """An automaton for L(a) ∩ L(b); acceptance sets of ``b`` come after those of ``a``.

    Both automata must have the same alphabet (same atoms in the same order).
    """
    if a.alphabet != b.alphabet:
        raise ValueError(f"product of automata over different atoms: {a.atoms} and {b.atoms}")
    shift = a.num_sets
    states = Exploration([(a.initial, b.initial)])
    edges: list[list[Edge]] = []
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
                    row.append(Edge(states.number((e.dst, dst)), Guard(g), e.marks | marks))
        edges.append(row)
    return Automaton(a.alphabet, edges, num_sets=a.num_sets + b.num_sets)
