"""Minimisation of complete deterministic automata with state outputs.

Moore's partition refinement: start from the partition by output, split
classes by the class reached on every letter, until stable.  Guards are
canonical BDDs, so "the class reached on every letter" is a map from class
to the union of the guards leading there.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

from ..automata.guards import FALSE, Guard


def minimize_moore(delta: Sequence[Sequence[tuple[Guard, int]]], output: Sequence[Hashable]) -> list[int]:
    """Class number of every state in the coarsest output-respecting congruence.

    ``delta[q]`` is a list of ``(guard, successor)`` pairs with disjoint guards
    covering all letters; ``output[q]`` is what state ``q`` emits.  Classes are
    numbered in order of their first state.
    """
    classes = _renumber(list(output))
    count = max(classes, default=-1) + 1
    while True:
        signatures = []
        for q, row in enumerate(delta):
            by_class: dict[int, Guard] = {}
            for guard, t in row:
                c = classes[t]
                by_class[c] = by_class.get(c, FALSE) | guard
            signatures.append((classes[q], frozenset(by_class.items())))
        refined = _renumber(signatures)
        new_count = max(refined, default=-1) + 1
        if new_count == count:
            return refined
        classes, count = refined, new_count


def _renumber(keys: list[Hashable]) -> list[int]:
    ids: dict[Hashable, int] = {}
    return [ids.setdefault(k, len(ids)) for k in keys]
