"""Bottom-up evaluation over formula DAGs without recursion.

Formulas nest thousands deep (``X[1000] a``, long ``F[a..b]`` chains), past
Python's recursion limit; the printer, the syntactic classes and the bounded
windows each memoise a value per node, computed from its children's.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, MutableMapping
from typing import TypeVar

N = TypeVar("N", bound=Hashable)
V = TypeVar("V")


def fill_bottom_up(root: N, memo: MutableMapping[N, V], children: Callable[[N], Iterable[N]],
                   compute: Callable[[N], V]) -> V:
    """``memo[root]``, computing first, in post-order, every node below ``root`` not in
    ``memo`` yet: ``compute(node)`` is called once each children of ``node`` are in
    ``memo``, and its result stored there."""
    value = memo.get(root)
    if value is not None:
        return value
    stack = [root]
    while stack:
        node = stack[-1]
        if node in memo:
            stack.pop()
            continue
        missing = [c for c in children(node) if c not in memo]
        if missing:
            stack.extend(missing)
            continue
        stack.pop()
        memo[node] = compute(node)
    return memo[root]
