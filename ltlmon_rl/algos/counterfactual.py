"""Counterfactual monitor experience: each step's labels replayed from the monitor states the
environment was not in.

A rule's monitor can be stepped from any of its states on any letter
(:meth:`ltlmon.VectorCostModel.step_from`).  So one environment transition
``(s, q) -> (s', q')`` on the letter ``l`` also says what would have happened
from every other monitor state ``p``: the cost ``c(p, l)`` and the next state
``delta(p, l)``, with the same ``s -> s'``, because the labels depend on the
environment alone.  Toro Icarte et al. (JAIR 2022) call this counterfactual
experience for reward machines (CRM); here it feeds the cost critic, the part of
PPO-Lagrangian that has to learn what a monitor state costs, from few violations.

One step of a rollout gives ``sum_k (n_k - 1)`` extra rows for rules of ``n_k``
states: the observation with rule ``k``'s one-hot block set to ``p``, and the
one-step target ``c_k(p, l) + gamma * V_c^k(s', delta_k(p, l))`` (no bootstrap
where the episode ended, as for the real cost returns).  The target assumes the
policy would have taken the logged action in state ``p`` as well: exact for a
policy that ignores the monitor state, an approximation otherwise (an off-policy
learner's Q-targets need no such assumption).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ltlmon import VectorCostModel

from .env_chain import StateLayout


@dataclass
class CounterfactualRows:
    """The extra rows of one rollout: observations, next observations, the one rule each
    row teaches (``rule``), its cost and whether to bootstrap (``not_done``)."""

    obs: np.ndarray
    next_obs: np.ndarray
    rule: np.ndarray
    cost: np.ndarray
    not_done: np.ndarray

    def __len__(self) -> int:
        return len(self.rule)


def counterfactual_rows(model: VectorCostModel, layout: StateLayout, obs: np.ndarray, next_obs: np.ndarray,
                        letters: np.ndarray, done: np.ndarray) -> CounterfactualRows:
    """Every transition ``obs -> next_obs`` on ``letters`` (one per row; ``done``: the
    episode ended with it) replayed from every other state of each rule's monitor."""
    actual = layout.states(obs)
    parts: list[tuple[np.ndarray, ...]] = []
    for k, size in enumerate(layout.sizes):
        for p in range(size):
            rows = np.flatnonzero(actual[:, k] != p)
            if not len(rows):
                continue
            states = actual[rows].copy()
            states[:, k] = p
            costs, nxt = model.step_from(states, letters[rows], ended=done[rows])
            parts.append((layout.with_state(obs[rows], k, np.full(len(rows), p)),
                          layout.with_state(next_obs[rows], k, nxt[:, k]),
                          np.full(len(rows), k), costs[:, k], ~done[rows]))
    if not parts:
        width = obs.shape[1]
        empty = np.zeros((0, width), dtype=obs.dtype)
        return CounterfactualRows(empty, empty, np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0, dtype=bool))
    obs_cf, next_cf, rule, cost, not_done = (np.concatenate(x) for x in zip(*parts))
    return CounterfactualRows(obs_cf, next_cf, rule, cost.astype(np.float32), not_done)
