"""Action shields built from the rules' monitors (the paper's PPO-Shielding
and PPO-Mask baselines).

Both look ahead on a copy of the environment together with its
:class:`ltlmon_rl.LTLCostWrapper` (monitors included): they step the copy
with the proposed action, then ``horizon - 1`` steps with the fallback
action (default horizon 1: one step), and read the predicted cost.  When
that cost is positive:

* :class:`ShieldWrapper` replaces it by the candidate action with the lowest
  predicted cost (all actions of a discrete space; for a Box, the zero
  action and ``samples`` random actions), keeping the proposal on ties:
  with ``choice="first"`` the first candidate predicted to cost nothing (for a
  Box the zero action, a stop, wherever stopping is safe), with
  ``choice="nearest"`` the one nearest the proposal among the cheapest (for a Box
  the Euclidean distance, for a discrete space the candidates' order; looked
  ahead nearest first, up to the first free one), so that a policy steering into
  a zone is turned aside rather than stopped;
* :class:`MaskWrapper` replaces it by a fixed fallback action (braking,
  stopping).

Interventions are counted in ``info["shield_interventions"]`` (per episode)
and flagged in ``info["shield_intervened"]``.

With ``punish`` (shielding with punishment, after Alshiekh et al., AAAI 2018)
the shield also says what the vetoed proposals would have cost:
``info["shield_cost"]``, per rule in rule order, is the predicted cost of the
proposal it replaced on this step, charged once per rule and episode (the
first veto that predicts a cost of that rule; later vetoes are free, as a rule
with ``on_violation = "stay"`` costs once per episode).  A learner charged it
(:class:`ltlmon_rl.VecLTLCostWrapper`'s ``extra_costs``) pays for leaning on the
shield even though the shield keeps the real costs near zero.

The copy is made once (``copy.deepcopy``) and, before every prediction,
brought to the real environment's state layer by layer: layers with
``snapshot()``/``restore()`` (:class:`~ltlmon_rl.envs.zones.ZonesEnv`,
:class:`~ltlmon_rl.LTLCostWrapper` with a self-labelling env) load a
snapshot, and gymnasium's bookkeeping wrappers (time limit, order and
passive checks) copy their counters.  A chain with any other layer is
deep-copied for every prediction, which is exact too but costs a few
milliseconds for a MuJoCo environment.  Such a fresh copy, once stepped
with the action finally chosen, *is* that step of the environment: the
shield adopts it as its environment instead of stepping the real one again
(with a longer horizon, a copy of it taken after its first step; not where the
environment renders), which
halves the simulation on highway-env (where a copy takes 4 ms and a step
19).  The copy stepped further only predicts, as the persistent twin of a
snapshotting chain always does: layers with ``predict_only()``
(:class:`~ltlmon_rl.envs.driving.DrivingLabels`, :class:`~ltlmon_rl.envs.zones.ZonesEnv`)
then skip their observations (the larger part of a highway-env step; the lidar
of a Zones one).

Shortcut: an environment whose ``labels_fixed_for(steps, propositions,
action)`` says that its labels cannot change, nor the episode end, within
the remaining steps (:meth:`ltlmon_rl.envs.zones.ZonesEnv.labels_fixed_for`,
from a bound on the robot's speed) needs them not simulated: their cost is
that of the current labels held (:meth:`ltlmon_rl.LTLCostWrapper.cost_of_holding`),
the same number.  It is tried before the lookahead (for any action) and
after each simulated step (for the fallback action, usually a stop, so the
twin rarely steps more than a few times).  Only chains whose other layers
are the cost wrapper of a self-labelling env and gymnasium bookkeeping take it.
"""

from __future__ import annotations

import copy
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

from .wrapper import LTLCostWrapper
from .wrapper import layers as _layers


# Gymnasium wrappers whose per-episode state is bookkeeping that a shallow copy of
# their attributes carries over (counters, flags, the checker's last step data).
_BOOKKEEPING = (gym.wrappers.TimeLimit, gym.wrappers.OrderEnforcing, gym.wrappers.PassiveEnvChecker)
_NOT_STATE = ("env", "_saved_kwargs")


def _snapshots(env: gym.Env) -> list[Any] | None:
    """Per-layer state of ``env``'s chain, or None if some layer cannot be snapshotted."""
    states = []
    for layer in _layers(env):
        if isinstance(layer, _BOOKKEEPING):
            states.append({k: v for k, v in vars(layer).items() if k not in _NOT_STATE})
        elif callable(getattr(layer, "snapshot", None)) and callable(getattr(layer, "restore", None)):
            state = layer.snapshot()
            if state is None:
                return None
            states.append(state)
        else:
            return None
    return states


def _restore(twin: gym.Env, states: list[Any]) -> None:
    for layer, state in zip(_layers(twin), states, strict=True):
        if isinstance(layer, _BOOKKEEPING):
            vars(layer).update(state)
        else:
            layer.restore(state)


class _LookaheadWrapper(gym.Wrapper):
    def __init__(self, env: gym.Env, fallback: Any = None, horizon: int = 1, punish: bool = False):
        super().__init__(env)
        costs = _cost_wrapper(env)
        if costs is None:
            raise TypeError("a shield needs an environment wrapped in LTLCostWrapper")
        if not isinstance(horizon, int) or horizon < 1:
            raise ValueError(f"horizon must be a positive number of steps, not {horizon!r}")
        space = self.action_space
        if fallback is None:
            fallback = 0 if isinstance(space, gym.spaces.Discrete) else np.zeros(space.shape, dtype=space.dtype)
        if not space.contains(np.asarray(fallback, dtype=space.dtype) if isinstance(space, gym.spaces.Box)
                              else fallback):
            raise ValueError(f"fallback action {fallback!r} is not in the action space {space}")
        self.fallback = fallback
        self.horizon = horizon
        self.punish = punish
        self.interventions = 0
        self._rules = len(costs.rules)
        self._punished = np.zeros(self._rules, dtype=bool)   # rules charged a veto this episode
        self._twin: gym.Env | None = None
        self._shortcut = _shortcut_layers(env)
        self._twin_shortcut: tuple | None = None
        # a rendering env is not adopted: highway-env's deep copies leave the viewer behind
        self._may_adopt = getattr(env.unwrapped, "render_mode", None) is None

    def predicted_cost(self, action: Any) -> float:
        """The cost the wrapped environment would report for ``action`` followed by
        ``horizon - 1`` steps of the fallback action (summed; nothing real is stepped)."""
        return float(self._lookahead(action)[0].sum())

    def predicted_costs(self, action: Any) -> np.ndarray:
        """:meth:`predicted_cost` per rule, in the cost wrapper's rule order."""
        return self._lookahead(action)[0]

    def _lookahead(self, action: Any) -> tuple[np.ndarray, _Stepped | None]:
        """``predicted_costs(action)``, and, where the lookahead ran on a fresh deep copy,
        that copy right after its first step: that step of the environment, for
        :meth:`step` to adopt."""
        if self._shortcut is not None:
            cost = _cost_if_labels_fixed(*self._shortcut, self.horizon, None)
            if cost is not None:
                return cost, None
        states = _snapshots(self.env)
        if states is None:
            twin = copy.deepcopy(self.env)
            shortcut = None
        else:
            if self._twin is None:
                self._twin = copy.deepcopy(self.env)
                self._twin_shortcut = _shortcut_layers(self._twin)
                _predict_only(self._twin)         # it only ever predicts
            twin, shortcut = self._twin, self._twin_shortcut
            _restore(twin, states)
        adopt = states is None and self._may_adopt
        total, stepped = np.zeros(self._rules), None
        for step in range(self.horizon):
            result = twin.step(action if step == 0 else self.fallback)
            _, _, terminated, truncated, info = result
            total = total + info["cost_vector"]
            if terminated or truncated:
                break
            rest = self.horizon - step - 1
            if rest and shortcut is not None:
                held = _cost_if_labels_fixed(*shortcut, rest, self.fallback)
                if held is not None:
                    return total + held, None
            if step == 0 and rest and states is None:
                if adopt:   # the state after the proposed step, for step() to adopt
                    stepped = _Stepped(action, copy.deepcopy(twin), result)
                _predict_only(twin)       # the twin goes on for its costs only
        if step == 0 and adopt:           # stepped once: the twin itself is that step
            stepped = _Stepped(action, twin, result)
        return total, stepped

    def reset(self, **kwargs):
        self.interventions = 0
        self._punished[:] = False
        obs, info = self.env.reset(**kwargs)
        info["shield_interventions"] = 0
        return obs, info

    def replacement(self, action: Any, cost: float,
                    stepped: _Stepped | None = None) -> tuple[Any, _Stepped | None]:  # pragma: no cover
        """The action to take instead of ``action`` (whose predicted cost, summed over the
        rules, is ``cost`` and lookahead ``stepped``), and the chosen action's stepped copy
        where there is one."""
        raise NotImplementedError

    def step(self, action):
        chosen = action
        intervened = False
        costs, stepped = self._lookahead(action)
        cost = float(costs.sum())
        if cost > 0:
            chosen, stepped = self.replacement(action, cost, stepped)
            intervened = not np.array_equal(np.asarray(chosen), np.asarray(action))
        self.interventions += intervened
        charged = None
        if self.punish:
            charged = np.where(intervened & ~self._punished, costs, 0.0)
            self._punished |= charged > 0
        if stepped is not None and stepped.action is chosen:
            # the copy took this very step: it becomes the environment (see the module docstring)
            self.env = stepped.env
            if self._shortcut is not None:
                self._shortcut = _shortcut_layers(self.env)
            obs, reward, terminated, truncated, info = stepped.result
        else:
            obs, reward, terminated, truncated, info = self.env.step(chosen)
        info["shield_intervened"] = intervened
        info["shield_interventions"] = self.interventions
        if charged is not None:
            info["shield_cost"] = charged
        return obs, reward, terminated, truncated, info


class _Stepped(NamedTuple):
    """A deep copy of the environment chain after one step with ``action``, and that step's result."""

    action: Any
    env: gym.Env
    result: tuple


def _shortcut_layers(env: gym.Env) -> tuple[Any, LTLCostWrapper, list[gym.wrappers.TimeLimit]] | None:
    """``(base env, cost wrapper, time limits)`` when ``env``'s chain allows the
    constant-label shortcut: the base env offers ``labels_fixed_for``, one cost
    wrapper labels from it, every other layer is bookkeeping.  None otherwise."""
    *wrappers, base = _layers(env)
    if not callable(getattr(base, "labels_fixed_for", None)):
        return None
    costs = [w for w in wrappers if isinstance(w, LTLCostWrapper)]
    others = [w for w in wrappers if not isinstance(w, (LTLCostWrapper, *_BOOKKEEPING))]
    if len(costs) != 1 or others or costs[0].snapshot() is None:   # snapshot None: not self-labelling
        return None
    return base, costs[0], [w for w in wrappers if isinstance(w, gym.wrappers.TimeLimit)]


def _cost_if_labels_fixed(base: Any, costs: LTLCostWrapper, limits: list[gym.wrappers.TimeLimit],
                          horizon: int, action: Any) -> np.ndarray | None:
    """The per-rule costs of ``horizon`` more lookahead steps (``action`` each, None: any)
    without simulating them, when ``base`` guarantees the labels the rules read for the
    steps the lookahead would take (until the horizon or the time limit); else None."""
    left = min((t._max_episode_steps - t._elapsed_steps for t in limits), default=horizon)
    if left < 1 or not base.labels_fixed_for(min(horizon, left), costs.model.atoms, action):
        return None
    return costs.cost_of_holding(min(horizon, left), episode_ends=left <= horizon)


def _predict_only(env: gym.Env) -> None:
    """Tell the layers of a lookahead twin that it is stepped for its costs only."""
    for layer in _layers(env):
        if callable(getattr(layer, "predict_only", None)):
            layer.predict_only()


def _cost_wrapper(env: Any) -> LTLCostWrapper | None:
    return next((layer for layer in _layers(env) if isinstance(layer, LTLCostWrapper)), None)


#: how :class:`ShieldWrapper` picks among the safest candidates (see the module docstring)
CHOICES = ("first", "nearest")


def _distance(candidate: Any, action: Any) -> float:
    """Euclidean distance of two Box actions; 0 for discrete ones (their order decides)."""
    if np.ndim(action) == 0:
        return 0.0
    return float(np.linalg.norm(np.asarray(candidate, dtype=np.float64) - np.asarray(action, dtype=np.float64)))


class ShieldWrapper(_LookaheadWrapper):
    """Replace a violating action by the safest candidate (``choice``: the first one
    predicted to cost nothing, or the one nearest the proposal among the cheapest).

    ``horizon`` steps are looked ahead: the candidate, then ``fallback``
    (default: the zero action, or 0 for Discrete) for the remaining steps, so
    an action is judged by whether braking afterwards still avoids a violation.
    """

    def __init__(self, env: gym.Env, samples: int = 8, seed: int | None = None, *,
                 horizon: int = 1, fallback: Any = None, punish: bool = False, choice: str = "first"):
        super().__init__(env, fallback, horizon, punish)
        if choice not in CHOICES:
            raise ValueError(f"shield choice must be one of {', '.join(CHOICES)}, not {choice!r}")
        self.choice = choice
        self.samples = samples
        self.rng = np.random.default_rng(seed)

    def candidates(self, action: Any) -> list[Any]:
        space = self.action_space
        if isinstance(space, gym.spaces.Discrete):
            return [a for a in range(space.start, space.start + space.n) if a != action]
        if isinstance(space, gym.spaces.Box):
            zero = np.clip(np.zeros(space.shape, dtype=space.dtype), space.low, space.high)
            randoms = [self.rng.uniform(space.low, space.high).astype(space.dtype) for _ in range(self.samples)]
            return [zero] + randoms
        raise TypeError(f"ShieldWrapper supports Discrete and Box actions, not {space}")

    def replacement(self, action: Any, cost: float,
                    stepped: _Stepped | None = None) -> tuple[Any, _Stepped | None]:
        candidates = self.candidates(action)
        nearest = self.choice == "nearest"
        if nearest:
            # nearest first (a stable sort keeps the candidates' order on ties): the first
            # free one is then the nearest of the cheapest, and the rest need no lookahead
            # (on Zones a steered-aside robot is looked ahead 1-3 times instead of 9)
            distances = [_distance(c, action) for c in candidates]
            order = sorted(range(len(candidates)), key=distances.__getitem__)
            candidates = [candidates[i] for i in order]
        best, best_cost = action, cost     # a candidate must be strictly safer to replace it
        for candidate in candidates:
            predicted_costs, candidate_stepped = self._lookahead(candidate)
            predicted = float(predicted_costs.sum())
            if predicted < best_cost:      # (in distance order: the nearest of equals stays)
                best, best_cost, stepped = candidate, predicted, candidate_stepped
                if predicted == 0:
                    break
        return best, stepped


class MaskWrapper(_LookaheadWrapper):
    """Replace a violating action by ``fallback`` (default: the zero action, or 0 for
    Discrete); ``horizon`` as for :class:`ShieldWrapper`."""

    def __init__(self, env: gym.Env, fallback: Any = None, *, horizon: int = 1, punish: bool = False):
        super().__init__(env, fallback, horizon, punish)

    def replacement(self, action: Any, cost: float, stepped: _Stepped | None = None) -> tuple[Any, None]:
        return self.fallback, None
