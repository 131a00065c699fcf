"""A deterministic Büchi automaton for ``GF φ``, ``φ`` a syntactic guarantee, that keeps the
attempts in progress when one succeeds.

Each position starts an attempt to find a witness of ``φ``: a set of states of
``φ``'s tableau, stepped on every letter (a subset construction per attempt).  A
state of the result is the tuple of the attempts in progress, youngest first.  When
some attempt's set reaches a universal state (``true``: a witness ends here), the
edge carries the mark and that attempt is dropped with every older one; the younger
ones go on.  So successive marks come from attempts started at strictly increasing
positions: infinitely many marks mean infinitely many positions where ``φ`` holds,
and conversely (an attempt started at such a position reaches ``true``, since every
accepting run of a guarantee's tableau does).

The minimal-WDBA construction of :func:`ltlmon.algorithms.pipeline._gf_guarantee_dba`
restarts the search from the current letter on each mark and forgets the younger
attempts: ``GF(a <-> XX a)`` needs the last two letters, 4 states here (as Spot),
5 there.  This one can also be larger (the attempts' order is part of the state):
the pipeline keeps the smaller of the two.
"""

from __future__ import annotations

from ..automata.automaton import Automaton, Edge
from ..automata.explore import Exploration
from ..automata.guards import Alphabet, Guard
from ..errors import TooLarge
from ..logic.formula import Formula
from .powerset import _split_nodes
from .reduce import merge_edges, prune, simulation_reduce
from .tableau import tableau_tgba

Attempts = tuple[frozenset[int], ...]


def ordered_attempts_dba(phi: Formula, alphabet: Alphabet, limit: int) -> Automaton | None:
    """The automaton of the module docstring for ``GF phi`` (``phi`` a syntactic guarantee,
    in NNF), reduced; None where ``phi`` is unsatisfiable or the construction passes
    ``limit`` states."""
    try:
        nfa = tableau_tgba(phi, alphabet, merge_successors=False, limit=limit)
    except TooLarge:
        return None
    full = alphabet.full.node
    universal = {q for q, out in enumerate(nfa.edges)
                 if len(out) == 1 and out[0].dst == q and out[0].guard.node == full and out[0].marks == nfa.all_marks}
    if not universal:
        return None
    start = frozenset((nfa.initial,))
    states = Exploration([()], limit=limit, too_many=lambda n: TooLarge(f"more than {n} attempt tuples"))
    edges: list[list[Edge]] = []
    try:
        for _, attempts in states:
            edges.append(_row((start, *attempts), nfa, universal, states.number))
    except TooLarge:
        return None
    aut = Automaton(alphabet, edges, initial=0, num_sets=1)
    return simulation_reduce(prune(merge_edges(aut)))


def _row(attempts: Attempts, nfa: Automaton, universal: set[int], number) -> list[Edge]:
    """The edges of the result's state ``attempts[1:]`` (``attempts[0]`` is this step's new
    attempt): per class of letters that no guard of the attempts' states separates, one edge."""
    edges = [(q, e) for q in sorted(set().union(*attempts)) for e in nfa.edges[q]]
    row = []
    for part, members in _split_nodes([e.guard.node for _, e in edges], nfa.alphabet.full.node):
        step: dict[int, set[int]] = {}
        for m in members:
            q, e = edges[m]
            step.setdefault(q, set()).add(e.dst)
        after = [frozenset().union(*(step.get(q, ()) for q in attempt)) for attempt in attempts]
        done = next((k for k, s in enumerate(after) if s & universal), None)
        kept = after if done is None else after[:done]
        # dead attempts go; of equal ones the youngest stays (their futures are the same)
        row.append(Edge(number(tuple(dict.fromkeys(s for s in kept if s))), Guard(part), 0 if done is None else 1))
    return row
