"""Translations run with Python's cyclic garbage collector paused.

A translation allocates hundreds of thousands of objects (formulas, tableau terms,
BDD-backed guards, edges) that stay alive until it returns and that form no
reference cycles to reclaim.  The collector still walks them all at every full
collection its allocation counters trigger: on rv-counter n = 10 (10,248 states)
four full collections found nothing and cost 35% of the translation (0.77 s with
the collector, 0.48 s without; the same peak memory; measured in one process, one
formula).  :func:`collector_paused` wraps the builders that ``translate`` and the monitors call
(``omega_automaton``, ``monitor_automaton``, ``minimal_dfa``); it is
reentrant (only the outermost call re-enables) and leaves a collector that the
caller disabled alone.  (The collector is process-wide: other threads go without
it while a translation runs.)
"""

from __future__ import annotations

import functools
import gc
from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable)


def collector_paused(fn: F) -> F:
    """``fn`` run with the cyclic garbage collector disabled (see the module docstring)."""

    @functools.wraps(fn)
    def paused(*args, **kwargs):
        if not gc.isenabled():
            return fn(*args, **kwargs)
        gc.disable()
        try:
            return fn(*args, **kwargs)
        finally:
            gc.enable()

    return paused  # type: ignore[return-value]
