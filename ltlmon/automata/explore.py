"""The work-list of every construction that builds an automaton state by state.

A construction names its states by whatever keys it likes (pairs of states,
subsets, formulas, ...).  :class:`Exploration` numbers the keys in the order
they are first seen and hands them back in that order, those found while
iterating included (a breadth-first exploration), as Owl's memoizing
automata do; the construction only says what the successors of one state
are.  Used by the product, the tableau, the subset construction, the
monitor construction, degeneralisation and the LDBA construction.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Generic, TypeVar

from ..errors import TooLarge

K = TypeVar("K", bound=Hashable)

DEFAULT_STATE_BUDGET = 100_000
"""The most states any one construction may build unless :func:`state_budget` says
otherwise.  Some formulas need exponentially many (``G(a -> X[n] b)`` remembers the last
``n`` letters' ``a``: ``2**n`` monitor states, 65,537 at n = 16 in about a minute); past the
budget a build stops with :class:`~ltlmon.errors.TooLarge` instead of running for hours."""

_budget: ContextVar[int | None] = ContextVar("state_budget", default=DEFAULT_STATE_BUDGET)


@contextmanager
def state_budget(states: int | None) -> Iterator[None]:
    """Within the ``with`` block, every construction may build up to ``states`` states
    (``None``: no budget)::

        with ltlmon.state_budget(1_000_000):
            m = ltlmon.monitor("G(a -> X[18] b)")
    """
    if states is not None and (not isinstance(states, int) or isinstance(states, bool) or states < 1):
        raise ValueError(f"a state budget is a positive int or None, not {states!r}")
    token = _budget.set(states)
    try:
        yield
    finally:
        _budget.reset(token)


def over_budget(budget: int) -> TooLarge:
    """The error of a construction that went past the state budget."""
    return TooLarge(f"the automaton needs more than {budget} states, the state budget (raise it with "
                    f"`with ltlmon.state_budget(n):`, or --max-states n on the command line)")


class Exploration(Generic[K]):
    """States numbered in order of discovery, visited in that order.

    ``limit``: discovering a state beyond ``limit`` states raises
    ``too_many(limit)`` (the initial states are always admitted).  The state budget
    (:func:`state_budget`) caps every exploration, those with a larger ``limit`` or none.
    """

    def __init__(self, initial: Iterable[K] = (), limit: int | None = None,
                 too_many: Callable[[int], Exception] | None = None):
        self.index: dict[K, int] = {}
        self.keys: list[K] = []
        budget = _budget.get()
        if budget is not None and (limit is None or budget < limit):
            limit, too_many = budget, over_budget
        self.limit = limit
        self.too_many = too_many
        for key in initial:
            if key not in self.index:
                self.index[key] = len(self.keys)
                self.keys.append(key)

    def number(self, key: K) -> int:
        """The number of ``key``, a new one (queued for a visit) the first time it is seen."""
        i = self.index.get(key)
        if i is None:
            if self.limit is not None and len(self.keys) >= self.limit:
                raise (self.too_many or _too_many)(self.limit)
            i = self.index[key] = len(self.keys)
            self.keys.append(key)
        return i

    def __len__(self) -> int:
        return len(self.keys)

    def __iter__(self) -> Iterator[tuple[int, K]]:
        """``(number, key)`` of every state, those discovered during the iteration included."""
        i = 0
        while i < len(self.keys):
            yield i, self.keys[i]
            i += 1


def _too_many(limit: int) -> Exception:
    return TooLarge(f"more than {limit} states")
