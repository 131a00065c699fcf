"""Subset construction over guard truth tables.

Used by the minimal weak deterministic Büchi automata of obligation formulas
(:mod:`ltlmon.algorithms.wdba`) and by the LTL3 monitors.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..automata.automaton import Automaton
from ..automata.guards import Alphabet
from ..errors import TooLarge


def split_letters(guards: list[int], full: int) -> list[tuple[int, tuple[int, ...]]]:
    """Partition the letters ``full`` into classes that no guard separates.

    Returns ``(class, indices of the guards that contain it)`` for every
    non-empty class.
    """
    parts: list[tuple[int, tuple[int, ...]]] = [(full, ())]
    for i, g in enumerate(guards):
        refined = []
        for part, members in parts:
            inside = part & g
            if inside:
                refined.append((inside, members + (i,)))
                outside = part & ~g
                if outside:
                    refined.append((outside, members))
            else:
                refined.append((part, members))
        parts = refined
    return parts


@dataclass
class SubsetAutomaton:
    """A complete deterministic automaton whose states are sets of states of ``source``.

    ``delta[s]`` lists ``(guard, t)`` pairs with pairwise disjoint guards
    covering every letter; the empty set, when reachable, is a state too.
    """

    alphabet: Alphabet
    subsets: list[frozenset[int]]
    delta: list[list[tuple[int, int]]]

    def num_states(self) -> int:
        return len(self.subsets)


def subset_construction(aut: Automaton, limit: int | None = None,
                        start: frozenset[int] | None = None) -> SubsetAutomaton:
    """The reachable part of the powerset automaton of ``aut`` (acceptance ignored)."""
    full = aut.alphabet.full
    first = start if start is not None else frozenset((aut.initial,))
    index = {first: 0}
    subsets = [first]
    delta: list[list[tuple[int, int]]] = []
    i = 0
    while i < len(subsets):
        edges = [e for q in sorted(subsets[i]) for e in aut.edges[q]]
        successors: dict[frozenset[int], int] = {}
        for part, members in split_letters([e.guard for e in edges], full):
            target = frozenset(edges[m].dst for m in members)
            successors[target] = successors.get(target, 0) | part
        row = []
        for target, guard in successors.items():
            j = index.get(target)
            if j is None:
                if limit is not None and len(subsets) >= limit:
                    raise TooLarge(f"more than {limit} subsets")
                j = index[target] = len(subsets)
                subsets.append(target)
            row.append((guard, j))
        delta.append(row)
        i += 1
    return SubsetAutomaton(aut.alphabet, subsets, delta)
