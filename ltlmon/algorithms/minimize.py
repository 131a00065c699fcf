"""Minimisation of complete deterministic automata with state outputs.

Moore's partition refinement: start from the partition by output, split
classes by the class reached on every letter, until stable.  Guards are
canonical BDDs, so "the class reached on every letter" is a map from class
to the union of the guards leading there (a state's *signature*).

Only the signatures that can have changed are recomputed: those of the
predecessors of states that moved to a new class (a work-list, as in
Hopcroft's algorithm).  Refining every state in rounds would take one round
per state on the long chains of counter states that bounded operators give
(``X[1000] a``), quadratic in all.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable, Sequence

from ..automata.guards import FALSE, Guard


def minimize_moore(delta: Sequence[Sequence[tuple[Guard, int]]], output: Sequence[Hashable]) -> list[int]:
    """Class number of every state in the coarsest output-respecting congruence.

    ``delta[q]`` is a list of ``(guard, successor)`` pairs with disjoint guards
    covering all letters; ``output[q]`` is what state ``q`` emits.  Classes are
    numbered in order of their first state.
    """
    classes = _renumber(list(output))
    members: list[set[int]] = [set() for _ in range(max(classes, default=-1) + 1)]
    for q, c in enumerate(classes):
        members[c].add(q)
    into: list[list[int]] = [[] for _ in delta]
    for q, row in enumerate(delta):
        for _, t in row:
            into[t].append(q)

    def signature(q: int) -> frozenset[tuple[int, object]]:
        by_class: dict[int, object] = {}    # (BDD nodes: they hash and compare without a Python call)
        for guard, t in delta[q]:
            c = classes[t]
            g = by_class.get(c)
            by_class[c] = guard.node if g is None else g | guard.node
        return frozenset(by_class.items())

    # Invariant: in every class, the states not marked dirty share one signature.
    dirty: dict[int, set[int]] = {c: set(ms) for c, ms in enumerate(members)}
    while dirty:
        c, marked = dirty.popitem()
        groups: dict[frozenset[tuple[int, object]], list[int]] = {}
        for q in marked:
            groups.setdefault(signature(q), []).append(q)
        clean = next((q for q in members[c] if q not in marked), None)
        if clean is not None:
            groups.pop(signature(clean), None)  # those stay with the clean states
        else:
            groups.pop(max(groups, key=lambda s: len(groups[s])))  # the largest group stays
        moved = []
        for group in groups.values():
            new = len(members)
            members.append(set(group))
            for q in group:
                members[c].discard(q)
                classes[q] = new
            moved.extend(group)
        for q in moved:
            for p in into[q]:
                dirty.setdefault(classes[p], set()).add(p)
    return _renumber(classes)


def _renumber(keys: list[Hashable]) -> list[int]:
    ids: dict[Hashable, int] = {}
    return [ids.setdefault(k, len(ids)) for k in keys]


def quotient(delta: Sequence[Sequence[tuple[Guard, int]]], output: Sequence, classes: Sequence[int]
             ) -> tuple[list[list[tuple[Guard, int]]], list, list[int]]:
    """The machine of ``classes`` (from :func:`minimize_moore`): ``(delta, output,
    representatives)``, its states numbered in breadth-first order from the initial
    state's class (unreachable classes dropped), each one's guards to a class merged;
    ``representatives[i]`` is a state of the original machine in class ``i``."""
    order = {classes[0]: 0}
    representative = [0]
    queue = deque([0])
    while queue:
        q = queue.popleft()
        for _, t in delta[q]:
            c = classes[t]
            if c not in order:
                order[c] = len(order)
                representative.append(t)
                queue.append(t)
    new_delta: list[list[tuple[Guard, int]]] = []
    for q in representative:
        merged: dict[int, Guard] = {}
        for guard, t in delta[q]:
            d = order[classes[t]]
            merged[d] = merged.get(d, FALSE) | guard
        new_delta.append([(g, d) for d, g in merged.items()])
    return new_delta, [output[q] for q in representative], representative
