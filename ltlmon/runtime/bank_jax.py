"""Monitor banks and per-rule costs for JAX: pure functions, safe under ``jit`` and ``vmap``.

JAX arrays are immutable, so instead of a stateful :class:`~ltlmon.MonitorBank`
this module gives the tables as a pytree and the steps as functions of
``(tables, state, letters)`` that return the new state: what a training loop
compiled with ``jax.jit`` (or an env stepped with ``jax.vmap``, as MJX and Brax
do) calls without leaving the device::

    tables, costs = bank_jax.cost_tables(rules)
    carry = bank_jax.cost_init(tables, num_envs)
    carry, (cost, events, verdicts) = jax.jit(bank_jax.cost_step)(tables, costs, carry, letters)

The semantics are those of :class:`~ltlmon.VectorCostModel` (``tests`` check
them step for step): letters are bitmasks over the bank's atoms (or bool
labels ``[envs, atoms]``), a rule costs its weight on the step its monitor
becomes violated, ``on_violation = "reset"`` restarts the monitor,
:func:`cost_finish` gives the end-of-episode charges.  Unlike the numpy
class, nothing raises inside a compiled step: :func:`cost_finish` on a monitor
that read no letter gives code 0 (no verdict) instead of an error.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from .bank import _machines, bank_tables, coded_tables
from .costs import Rule, compile_rules


class Tables(NamedTuple):
    """A bank's flat tables on the device, over row codes ``4 * row + verdict`` as
    :class:`~ltlmon.MonitorBank` runs them (:func:`ltlmon.runtime.bank.coded_tables`):
    a step is one gather, the verdict is ``code & 3``."""

    next: Any
    finite: Any
    start: Any
    offset: Any
    width: Any
    projection: Any


class Costs(NamedTuple):
    """Per-rule charging policy."""

    weight: Any
    pending: Any
    reset_on_violation: Any
    charge_at_end: Any


class Carry(NamedTuple):
    """The running state of a cost bank: monitor row codes, and per (env, rule) whether
    it is violated (for "stay" rules), was charged since reset, read no letter yet."""

    rows: Any
    was_violated: Any
    charged: Any
    fresh: Any


def _jnp():
    import jax.numpy as jnp

    return jnp


def tables(specs: Sequence[Any]) -> Tables:
    """The tables of a bank of monitors (formulas, :class:`MonitorAutomaton` or monitors)."""
    return _to_device(bank_tables(_machines(specs)))


def _to_device(t: dict[str, Any]) -> Tables:
    if t["projection"] is None:
        raise ValueError(f"the JAX bank projects letters by table: at most 16 atoms, not {len(t['atoms'])}")
    jnp = _jnp()
    coded = coded_tables(t)
    return Tables(jnp.asarray(coded["next"]), jnp.asarray(coded["finite"]), jnp.asarray(coded["start"]),
                  jnp.asarray(t["offset"]), jnp.asarray(t["width"]), jnp.asarray(coded["projection"]))


def initial_rows(t: Tables, num_envs: int):
    """Every monitor of every environment in its initial state (row codes)."""
    jnp = _jnp()
    return jnp.broadcast_to(t.start, (num_envs, t.start.shape[0]))


def pack(labels):
    """Bool labels ``[envs, atoms]`` as bitmasks ``[envs]`` (atom ``i`` is bit ``i``)."""
    jnp = _jnp()
    return (labels.astype(jnp.int32) << jnp.arange(labels.shape[-1], dtype=jnp.int32)).sum(axis=-1)


def step(t: Tables, rows, letters):
    """``(rows, verdicts)`` after one letter per environment (bitmasks ``[envs]`` or
    bool labels ``[envs, atoms]``); ``rows`` are row codes (:func:`states` decodes them),
    verdict codes (int8) 0 undecided, 1 satisfied, 2 violated."""
    jnp = _jnp()
    if letters.ndim == 2:
        letters = pack(letters)
    # take with mode="clip": no bounds handling in the gather (the fastest form on the
    # CPU); letters are not checked inside a compiled step: they must lie in range
    rows = jnp.take(t.next, rows + jnp.take(t.projection, letters, axis=0, mode="clip"), mode="clip")
    return rows, (rows & 3).astype(jnp.int8)


def states(t: Tables, rows):
    """Each monitor's local state number (as :attr:`MonitorBank.states`)."""
    return ((rows >> 2) - t.offset) // t.width


def cost_tables(rules: Sequence[Rule]) -> tuple[Tables, Costs]:
    """The tables and the charging policy of ``rules`` (as a cost model builds them)."""
    jnp = _jnp()
    rules = list(getattr(rules, "rules", rules))
    t = _to_device(bank_tables(compile_rules(rules)))
    costs = Costs(jnp.asarray(np.asarray([r.weight for r in rules], dtype=np.float32)),
                  jnp.asarray(np.asarray([r.pending for r in rules], dtype=np.float32)),
                  jnp.asarray([r.on_violation == "reset" for r in rules]),
                  jnp.asarray([r.at_end == "charge" for r in rules]))
    return t, costs


def cost_init(t: Tables, num_envs: int) -> Carry:
    """A fresh episode in every environment."""
    jnp = _jnp()
    shape = (num_envs, t.offset.shape[0])
    return Carry(initial_rows(t, num_envs), jnp.zeros(shape, bool), jnp.zeros(shape, bool), jnp.ones(shape, bool))


def cost_reset(t: Tables, carry: Carry, mask) -> Carry:
    """A fresh episode in the environments where the bool ``mask`` ``[envs]`` is true."""
    m = mask[:, None]
    jnp = _jnp()
    return Carry(jnp.where(m, t.start, carry.rows), carry.was_violated & ~m, carry.charged & ~m, carry.fresh | m)


def cost_step(t: Tables, c: Costs, carry: Carry, letters) -> tuple[Carry, tuple[Any, Any, Any]]:
    """One step of every environment: ``(carry, (costs, events, verdicts))``, each
    ``[envs, rules]`` (float costs, bool violation events, verdict codes)."""
    jnp = _jnp()
    rows, verdicts = step(t, carry.rows, letters)
    violated = verdicts == 2
    events = violated & ~carry.was_violated
    costs = events * c.weight + (verdicts == 0) * c.pending
    restart = events & c.reset_on_violation
    rows = jnp.where(restart, t.start, rows)
    was_violated = (carry.was_violated | violated) & ~c.reset_on_violation
    return Carry(rows, was_violated, carry.charged | events, restart), (costs, events, verdicts)


def cost_finish(t: Tables, c: Costs, carry: Carry) -> tuple[Any, Any, Any]:
    """End-of-episode ``(costs, charged, verdicts)``, each ``[envs, rules]``: a
    ``"charge"`` rule's weight where the trace so far violates it under LTLf and no
    violation of it was charged since reset; LTLf codes 1 satisfied, 2 violated, 0
    none (a monitor that read no letter since its restart, or no LTLf output)."""
    jnp = _jnp()
    codes = jnp.where(carry.fresh, 0, jnp.take(t.finite, carry.rows, mode="clip")).astype(jnp.int8)
    charged = c.charge_at_end & ~carry.charged & (codes == 2)
    return charged * c.weight, charged, codes
