"""Synchronous product (intersection) of generalised Büchi automata."""

from __future__ import annotations

from ..automata.automaton import Automaton, Edge


def product(a: Automaton, b: Automaton) -> Automaton:
    """An automaton for L(a) ∩ L(b); acceptance sets of ``b`` come after those of ``a``.

    Both automata must have the same alphabet (same atoms in the same order).
    """
    if a.alphabet != b.alphabet:
        raise ValueError(f"product of automata over different atoms: {a.atoms} and {b.atoms}")
    shift = a.num_sets
    index = {(a.initial, b.initial): 0}
    order = [(a.initial, b.initial)]
    edges: list[list[Edge]] = []
    i = 0
    while i < len(order):
        p, q = order[i]
        row = []
        for e in a.edges[p]:
            for f in b.edges[q]:
                g = e.guard & f.guard
                if not g:
                    continue
                key = (e.dst, f.dst)
                j = index.get(key)
                if j is None:
                    j = index[key] = len(order)
                    order.append(key)
                row.append(Edge(j, g, e.marks | f.marks << shift))
        edges.append(row)
        i += 1
    return Automaton(a.alphabet, edges, num_sets=a.num_sets + b.num_sets)
