"""Synchronous product (intersection) of generalised Büchi automata."""

from __future__ import annotations

from ..automata.automaton import Automaton, Edge
from ..automata.explore import Exploration


def product(a: Automaton, b: Automaton) -> Automaton:
    """An automaton for L(a) ∩ L(b); acceptance sets of ``b`` come after those of ``a``.

    Both automata must have the same alphabet (same atoms in the same order).
    """
    if a.alphabet != b.alphabet:
        raise ValueError(f"product of automata over different atoms: {a.atoms} and {b.atoms}")
    shift = a.num_sets
    states = Exploration([(a.initial, b.initial)])
    edges: list[list[Edge]] = []
    for _, (p, q) in states:
        row = []
        for e in a.edges[p]:
            for f in b.edges[q]:
                g = e.guard & f.guard
                if not g:
                    continue
                row.append(Edge(states.number((e.dst, f.dst)), g, e.marks | f.marks << shift))
        edges.append(row)
    return Automaton(a.alphabet, edges, num_sets=a.num_sets + b.num_sets)
