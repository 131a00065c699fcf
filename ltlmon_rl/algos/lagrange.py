"""Lagrange multipliers, one per rule, for constrained policy optimisation.

Two update rules behind one interface (``values``, ``update(J)``,
``state_dict()`` / ``load_state_dict()``), as OmniSafe splits its ``Lagrange``
and ``PIDLagrangian``:

* :class:`GradientLagrange`, projected dual ascent (the PPO-LTL paper)::

      lambda_k <- clip(lambda_k + lr_k * (J_k - d_k), 0, lambda_max)

  with a learning rate per rule;
* :class:`PIDLagrange`, the PID Lagrangian of Stooke, Achiam & Abbeel
  (ICML 2020), which damps the oscillations of plain ascent::

      e_k = J_k - d_k
      I_k <- max(0, I_k + e_k)                       (integral, no wind-up below 0)
      D_k = max(0, J_k - J_k_prev)                   (only rising costs push)
      lambda_k = clip(Kp * e_k + Ki * I_k + Kd * D_k, 0, lambda_max)

:func:`make_lagrange` builds either from the options PPOLagrangian takes.

Why the default ``lr`` is 0.5: with episode-level costs (``on_violation =
"stay"``: a rule costs its weight once per violating episode) J_k is the
fraction of violating episodes, so ``J_k - d_k`` is at most about 1, and a
1000-step Zones episode ends only about twice per 8 x 256-step rollout: 300
dual steps in 600k environment steps.  At 0.05 a rule violated in 30% of
episodes moves lambda by 0.015 per step, so lambda passes 1 (the point where
a unit of the rule's cost weighs as much as one standard deviation of the
reward advantage, see :func:`mixed_advantage`) only
after some 70 rollouts (140k steps), and the measured run of issue 12 ended at
1.6 after 500k steps.  At 0.5 it takes about 7 rollouts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

LAMBDA_METHODS = ("gradient", "pid")
DEFAULT_LAMBDA_LR = 0.5


def per_rule(value: float | Sequence[float] | Mapping[str, float], names: Sequence[str], what: str,
             default: float) -> np.ndarray:
    """One float per rule from a scalar, a sequence in rule order, or a ``{rule: value}``
    mapping (rules it leaves out get ``default``)."""
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - set(names))
        if unknown:
            raise ValueError(f"{what} given for unknown rules {unknown}; rules: {list(names)}")
        return np.asarray([float(value.get(n, default)) for n in names], dtype=np.float64)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return np.full(len(names), float(value))
    values = np.asarray(value, dtype=np.float64)
    if values.shape != (len(names),):
        raise ValueError(f"{what} needs one value per rule ({len(names)}), got {value!r}")
    return values


class Lagrange:
    """The multipliers ``values`` (numpy, one per rule), projected onto [0, lambda_max].

    Subclasses implement :meth:`update`; the state they keep between updates
    is listed in ``_state`` so that :meth:`state_dict` can save it.
    """

    _state: tuple[str, ...] = ("values",)

    def __init__(self, limits: Sequence[float], init: float | Sequence[float] = 0.0, lambda_max: float = 100.0):
        self.limits = np.asarray(limits, dtype=np.float64)
        if lambda_max <= 0:
            raise ValueError("lambda_max must be positive")
        self.lambda_max = float(lambda_max)
        init = np.broadcast_to(np.asarray(init, dtype=np.float64), self.limits.shape)
        self.values = np.clip(init, 0.0, self.lambda_max).copy()

    def _checked(self, costs: Sequence[float]) -> np.ndarray:
        costs = np.asarray(costs, dtype=np.float64)
        if costs.shape != self.limits.shape:
            raise ValueError(f"expected {len(self.limits)} costs, got shape {costs.shape}")
        return costs

    def update(self, costs: Sequence[float]) -> np.ndarray:
        """One dual step with the measured episode costs ``J`` (one per rule); returns ``values``."""
        raise NotImplementedError

    def state_dict(self) -> dict[str, Any]:
        """What :meth:`load_state_dict` needs to continue exactly (JSON-friendly lists)."""
        return {k: (None if getattr(self, k) is None else np.asarray(getattr(self, k)).tolist())
                for k in self._state}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        for k in self._state:
            setattr(self, k, None if state.get(k) is None else np.asarray(state[k], dtype=np.float64))


class GradientLagrange(Lagrange):
    """Projected gradient ascent on the dual, one learning rate ``lr`` per rule."""

    def __init__(self, limits: Sequence[float], lr: float | Sequence[float] = DEFAULT_LAMBDA_LR,
                 init: float | Sequence[float] = 0.0, lambda_max: float = 100.0):
        super().__init__(limits, init, lambda_max)
        self.lr = np.broadcast_to(np.asarray(lr, dtype=np.float64), self.limits.shape).copy()
        if (self.lr < 0).any():
            raise ValueError("lambda_lr must be non-negative")

    def update(self, costs: Sequence[float]) -> np.ndarray:
        error = self._checked(costs) - self.limits
        self.values = np.clip(self.values + self.lr * error, 0.0, self.lambda_max)
        return self.values


class PIDLagrange(Lagrange):
    """The PID Lagrangian (module docstring); gains shared by all rules."""

    _state = ("values", "integral", "previous")

    def __init__(self, limits: Sequence[float], kp: float = 0.1, ki: float = 0.01, kd: float = 0.01,
                 init: float | Sequence[float] = 0.0, lambda_max: float = 100.0):
        super().__init__(limits, init, lambda_max)
        self.kp, self.ki, self.kd = float(kp), float(ki), float(kd)
        self.integral = np.zeros(len(self.limits))
        self.previous: np.ndarray | None = None

    def update(self, costs: Sequence[float]) -> np.ndarray:
        costs = self._checked(costs)
        error = costs - self.limits
        self.integral = np.maximum(0.0, self.integral + error)
        rise = np.zeros_like(costs) if self.previous is None else np.maximum(0.0, costs - self.previous)
        self.values = np.clip(self.kp * error + self.ki * self.integral + self.kd * rise, 0.0, self.lambda_max)
        self.previous = costs
        return self.values


def make_lagrange(limits: Sequence[float], names: Sequence[str], method: str = "gradient",
                  lr: float | Sequence[float] | Mapping[str, float] = DEFAULT_LAMBDA_LR,
                  init: float | Sequence[float] | Mapping[str, float] = 0.0, lambda_max: float = 100.0,
                  pid_gains: Sequence[float] = (0.1, 0.01, 0.01)) -> Lagrange:
    """The multipliers of ``method`` ("gradient" or "pid") for rules ``names`` with ``limits``;
    ``lr`` and ``init`` may be per rule (a sequence in rule order or a {rule: value} mapping)."""
    if method not in LAMBDA_METHODS:
        raise ValueError(f"unknown multiplier update {method!r}; expected one of {', '.join(LAMBDA_METHODS)}")
    init_values = per_rule(init, names, "lambda_init", 0.0)
    if method == "pid":
        kp, ki, kd = pid_gains
        return PIDLagrange(limits, kp=kp, ki=ki, kd=kd, init=init_values, lambda_max=lambda_max)
    return GradientLagrange(limits, lr=per_rule(lr, names, "lambda_lr", DEFAULT_LAMBDA_LR), init=init_values,
                            lambda_max=lambda_max)


def mixed_advantage(reward_adv: np.ndarray, cost_adv: np.ndarray, lambdas: np.ndarray,
                    standardize: bool = True) -> np.ndarray:
    """``(A_r - sum_k lambda_k A_c^k) / (1 + sum_k lambda_k)``.

    ``reward_adv`` has any shape S, ``cost_adv`` shape S + (K,).  With
    ``standardize`` the reward advantages are shifted and scaled to mean 0 and
    standard deviation 1 over the batch, and each rule's cost advantages are
    only centred (OmniSafe's convention): a rule that was rarely violated in
    the rollout has cost advantages near 0 everywhere, and scaling them to unit
    variance would turn the cost critic's noise into a penalty as large as a
    real violation's.  Centred, lambda_k prices one unit of the rule's cost in
    standard deviations of the reward advantage.  Dividing by ``1 + sum lambda``
    keeps the policy-gradient step size bounded as the multipliers grow.
    """
    reward_adv = np.asarray(reward_adv, dtype=np.float64)
    cost_adv = np.asarray(cost_adv, dtype=np.float64)
    lambdas = np.asarray(lambdas, dtype=np.float64)
    if standardize:
        reward_adv = _standardize(reward_adv)
        cost_adv = cost_adv - cost_adv.mean(axis=tuple(range(cost_adv.ndim - 1)))
    return (reward_adv - (cost_adv * lambdas).sum(axis=-1)) / (1.0 + lambdas.sum())


def _standardize(x: np.ndarray) -> np.ndarray:
    std = x.std()
    return (x - x.mean()) / (std if std > 1e-8 else 1.0)


def gae(rewards: np.ndarray, values: np.ndarray, episode_starts: np.ndarray, last_values: np.ndarray,
        dones: np.ndarray, gamma: float, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Generalised advantage estimation over a rollout of shape (T, E, ...).

    Same convention as stable-baselines3: ``episode_starts[t]`` marks that the
    observation at t begins an episode; ``dones`` is for the step after the
    last one.  Truncated episodes must already have their bootstrap value
    added to the reward (SB3 does this for rewards; we do it for costs).
    Returns (advantages, returns).
    """
    T = rewards.shape[0]
    advantages = np.zeros_like(rewards, dtype=np.float64)
    last = np.zeros_like(rewards[0], dtype=np.float64)
    for t in reversed(range(T)):
        if t == T - 1:
            not_done = 1.0 - np.asarray(dones, dtype=np.float64)
            next_values = last_values
        else:
            not_done = 1.0 - np.asarray(episode_starts[t + 1], dtype=np.float64)
            next_values = values[t + 1]
        if rewards.ndim > not_done.ndim:  # broadcast over the rule axis
            not_done = not_done[..., None]
        delta = rewards[t] + gamma * next_values * not_done - values[t]
        last = delta + gamma * lam * not_done * last
        advantages[t] = last
    return advantages, advantages + values
