"""Minimal weak deterministic Büchi automata (WDBA) for obligation properties.

Construction (Dax, Eisinger & Klaedtke, ATVA 2007): subset-construct any
Büchi automaton of the property; an SCC of the subset automaton is accepting
when one of its cycles, read as a lasso word, is accepted by the source
automaton.  For obligation languages (Boolean combinations of safety and
guarantee properties) this is exact.  The result is made canonical with
Löding's colouring (FSTTCS 2001): colours never increase along edges and are
even exactly on accepting cycles; then Moore minimisation with "colour is
even" as output gives the minimal WDBA.

For a formula that is not syntactically an obligation, :func:`translate`
keeps the WDBA only after checking, with products against the automaton of
the negation, that it accepts the right language.
"""

from __future__ import annotations

from collections import deque
from functools import cached_property

from ..automata.automaton import Automaton, Edge, scc_numbers
from ..automata.guards import FALSE, Guard
from ..automata.moore import MooreMachine
from ..errors import TooLarge
from .minimize import minimize_moore
from .powerset import subset_construction
from .reduce import prune, scc_info, weak_accepting_sccs


class WeakDBA(MooreMachine):
    """A complete weak DBA: a :class:`MooreMachine` whose output says whether a state is accepting."""

    @property
    def accepting(self) -> list[bool]:
        return self.outputs

    def is_weak(self) -> bool:
        """Every SCC is entirely accepting or entirely rejecting."""
        scc_of = scc_numbers([[t for _, t in row] for row in self.delta])
        seen: dict[int, bool] = {}
        return all(seen.setdefault(c, self.accepting[q]) == self.accepting[q] for q, c in enumerate(scc_of))

    @cached_property
    def pruned_automaton(self) -> Automaton:
        """:meth:`to_automaton` with its useless states pruned, built once (the pipeline
        sizes a WDBA by it before its checks, then outputs it)."""
        return prune(self.to_automaton())

    def to_automaton(self, complement: bool = False) -> Automaton:
        """As a state-based Büchi automaton (of the complement language if asked)."""
        edges = []
        for q, row in enumerate(self.delta):
            mark = 1 if self.accepting[q] != complement else 0
            edges.append([Edge(t, g, mark) for g, t in row])
        return Automaton(self.alphabet, edges, num_sets=1, state_based=True)


def obligation_by_shape(aut: Automaton) -> bool | None:
    """Whether the language of ``aut``, a deterministic transition-based automaton, is an
    obligation, as its shape decides (None where it does not: ``aut`` is not
    deterministic, or state-based).

    False where a reachable SCC has both an accepting cycle and a rejecting one: the
    rejecting cycle lies inside an accepting loop (the SCC's edges all together), and in a
    deterministic automaton that makes the language not recognisable by a deterministic
    co-Büchi automaton (Landweber 1969), while obligations are recognised by deterministic
    weak automata, which are both (``GF a``, ``G(a -> F b)``).  True otherwise: every SCC's
    cycles then all accept or all reject, so ``aut`` is itself a weak DBA, and the WDBA of
    any automaton of its language is exact (Dax, Eisinger & Klaedtke)."""
    if aut.state_based or not aut.is_deterministic():
        return None
    if not aut.num_sets:      # every run accepts: a safety language
        return True
    aut = prune(aut)        # (only reachable states count)
    scc_of, accepting = scc_info(aut)
    return len(weak_accepting_sccs(aut, scc_of, accepting)) == sum(accepting)


def _cycle_word(sub: MooreMachine, scc: set[int], paths_from_start) -> tuple[list[int], list[int]]:
    """A lasso word that reaches a state of ``scc`` and then loops inside it."""
    s = min(scc)
    prefix = paths_from_start(s)
    # shortest cycle through s inside the SCC
    parent: dict[int, tuple[int, Guard]] = {}
    queue = deque()
    for guard, t in sub.delta[s]:
        if t in scc and t not in parent:
            parent[t] = (s, guard)
            queue.append(t)
    while s not in parent:
        u = queue.popleft()
        for guard, t in sub.delta[u]:
            if t in scc and t not in parent:
                parent[t] = (u, guard)
                queue.append(t)
    loop = []
    node = s
    while True:
        prev, guard = parent[node]
        loop.append(guard.some_letter())
        node = prev
        if node == s:
            break
    loop.reverse()
    return prefix, loop


def weak_dba(aut: Automaton, limit: int | None = None) -> WeakDBA | None:
    """The minimal WDBA of ``L(aut)`` if that language is an obligation one
    (otherwise a WDBA whose language must be checked).  None when the subset
    construction exceeds ``limit`` states."""
    try:
        sub = subset_construction(aut, limit=limit)
    except TooLarge:
        return None
    n = sub.num_states()
    succ = [list({t for _, t in row}) for row in sub.delta]
    # shortest letter paths from the start, for the lasso prefixes
    parent: dict[int, tuple[int, Guard]] = {0: (-1, FALSE)}
    queue = deque([0])
    while queue:
        u = queue.popleft()
        for guard, t in sub.delta[u]:
            if t not in parent:
                parent[t] = (u, guard)
                queue.append(t)

    def path_to(s: int) -> list[int]:
        letters = []
        while s != 0:
            u, guard = parent[s]
            letters.append(guard.some_letter())
            s = u
        letters.reverse()
        return letters

    # SCCs numbered sinks first, so every SCC is coloured after those it reaches
    scc_of = scc_numbers(succ)
    sccs: list[set[int]] = [set() for _ in range(max(scc_of, default=-1) + 1)]
    for q, c in enumerate(scc_of):
        sccs[c].add(q)
    colour_of_scc: list[int] = []
    for c, scc in enumerate(sccs):
        below = [colour_of_scc[scc_of[t]] for q in scc for t in succ[q] if scc_of[t] != c]
        m = max(below, default=-1)
        some = next(iter(scc))
        cyclic = len(scc) > 1 or some in succ[some]
        if not cyclic:
            colour_of_scc.append(max(m, 0))
            continue
        accepting = aut.accepts_letters(*_cycle_word(sub, scc, path_to))
        want = 0 if accepting else 1
        colour = max(m, 0)
        if colour % 2 != want:
            colour += 1
        colour_of_scc.append(colour)
    colours = [colour_of_scc[scc_of[q]] for q in range(n)]
    classes = minimize_moore(sub.delta, [c % 2 == 0 for c in colours])
    count = max(classes) + 1
    delta: list[list[tuple[int, int]] | None] = [None] * count
    accepting = [False] * count
    order = _bfs_order(classes, sub.delta)
    for q in range(n):
        c = order[classes[q]]
        if delta[c] is None:
            merged: dict[int, int] = {}
            for guard, t in sub.delta[q]:
                d = order[classes[t]]
                g = merged.get(d)
                merged[d] = guard if g is None else g | guard
            delta[c] = [(g, d) for d, g in merged.items()]
            accepting[c] = colours[q] % 2 == 0
    return WeakDBA(aut.alphabet, delta, accepting)


def _bfs_order(classes: list[int], delta) -> dict[int, int]:
    """Renumber classes so that the initial one is 0 and numbering follows BFS."""
    order = {classes[0]: 0}
    queue = deque([0])
    seen = {0}
    while queue:
        q = queue.popleft()
        for _, t in delta[q]:
            if classes[t] not in order:
                order[classes[t]] = len(order)
            if t not in seen:
                seen.add(t)
                queue.append(t)
    return order
