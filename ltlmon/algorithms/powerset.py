"""Subset construction over guards.

Used by the minimal weak deterministic Büchi automata of obligation formulas
(:mod:`ltlmon.algorithms.wdba`) and by the LTL3 monitors.
"""

from __future__ import annotations

from ..automata.automaton import Automaton
from ..automata.guards import FALSE, Guard
from ..automata.explore import Exploration
from ..automata.moore import MooreMachine
from ..errors import TooLarge


def split_letters(guards: list[Guard], full: Guard) -> list[tuple[Guard, tuple[int, ...]]]:
    """Partition the letters ``full`` into classes that no guard separates.

    Returns ``(class, indices of the guards that contain it)`` for every
    non-empty class.
    """
    return [(Guard(part), members) for part, members in _split_nodes([g.node for g in guards], full.node)]


def _split_nodes(guards: list, full) -> list[tuple[object, tuple[int, ...]]]:
    """:func:`split_letters` on BDD nodes (the subset construction splits thousands of rows)."""
    # The letters no guard read so far (``uncovered``) are kept apart, last: a
    # guard disjoint from all earlier ones (every row of a deterministic
    # automaton) only splits them, so such rows cost linear, not quadratic, time.
    empty = FALSE.node
    parts: list[tuple[object, tuple[int, ...]]] = []
    uncovered, covered = full, empty
    for i, g in enumerate(guards):
        if g & covered != empty:
            refined = []
            outside_g = ~g
            for part, members in parts:
                inside = part & g
                if inside == empty:
                    refined.append((part, members))
                    continue
                refined.append((inside, members + (i,)))
                if inside != part:      # (else nothing of the part is outside)
                    refined.append((part & outside_g, members))
            parts = refined
        inside = uncovered & g
        if inside != empty:
            parts.append((inside, (i,)))
            uncovered = uncovered & ~g
        covered = covered | g
    if uncovered != empty:
        parts.append((uncovered, ()))
    return parts


def subset_construction(aut: Automaton, limit: int | None = None,
                        start: frozenset[int] | None = None) -> MooreMachine:
    """The reachable part of the powerset automaton of ``aut`` (acceptance ignored):
    a complete deterministic machine whose output in each state is its subset of
    ``aut``'s states (the empty set, when reachable, is a state too).  More than
    ``limit`` subsets raise :class:`~ltlmon.errors.TooLarge`."""
    full = aut.alphabet.full.node
    first = start if start is not None else frozenset((aut.initial,))
    states = Exploration([first], limit=limit, too_many=lambda n: TooLarge(f"more than {n} subsets"))
    delta: list[list[tuple[Guard, int]]] = []
    for _, subset in states:
        # only the targets matter: split the letters by the guards into each target
        # (one guard per target instead of per edge; a deterministic row is one split);
        # on BDD nodes, a guard for each edge of the result
        into: dict[int, object] = {}
        for q in sorted(subset):
            for e in aut.edges[q]:
                g = into.get(e.dst)
                into[e.dst] = e.guard.node if g is None else g | e.guard.node
        targets = list(into)
        successors: dict[frozenset[int], object] = {}
        for part, members in _split_nodes(list(into.values()), full):
            target = frozenset(targets[m] for m in members)
            g = successors.get(target)
            successors[target] = part if g is None else g | part
        delta.append([(Guard(guard), states.number(target)) for target, guard in successors.items()])
    return MooreMachine(aut.alphabet, delta, states.keys)
