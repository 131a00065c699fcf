"""What the constrained learners read off an environment chain: the cost wrapper, its rules,
and where the monitors' one-hot states sit in the observation (:class:`StateLayout`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class StateLayout:
    """Where the monitors' one-hot states sit in a flat observation: after ``env_size``
    entries of the environment's own, one block of ``sizes[k]`` entries per rule."""

    env_size: int
    sizes: tuple[int, ...]

    @property
    def offsets(self) -> np.ndarray:
        """Column of each rule's block."""
        return self.env_size + np.cumsum((0,) + self.sizes[:-1])

    def states(self, obs: np.ndarray) -> np.ndarray:
        """Each row's monitor states, shape ``(n, rules)``, read off the one-hot blocks."""
        return np.stack([obs[:, o:o + n].argmax(axis=1) for o, n in zip(self.offsets, self.sizes)], axis=1)

    def with_state(self, obs: np.ndarray, rule: int, states: np.ndarray) -> np.ndarray:
        """A copy of ``obs`` whose block of ``rule`` is the one-hot of ``states`` (one per row)."""
        out = obs.copy()
        start = int(self.offsets[rule])
        out[:, start:start + self.sizes[rule]] = 0.0
        out[np.arange(len(obs)), start + states] = 1.0
        return out



def cost_wrapper_of(env: Any):
    """The :class:`~ltlmon_rl.VecLTLCostWrapper` in ``env``'s VecEnv chain, or None."""
    layer = env
    while layer is not None:
        if getattr(type(layer), "is_ltl_cost_wrapper", False):
            return layer
        layer = getattr(layer, "venv", None)
    return None


def observed_layout(env: Any) -> StateLayout:
    """Where the monitors' one-hot states sit in the observations of ``env``, whose cost wrapper (a
    :class:`~ltlmon_rl.VecLTLCostWrapper` in a VecEnv chain, or a
    :class:`~ltlmon_rl.LTLCostWrapper` in each sub-env) appends the monitors' one-hot states."""
    wrapper = cost_wrapper_of(env)
    if wrapper is not None:
        observed, sizes = wrapper.observe_automaton, tuple(wrapper.monitor_sizes)
    else:
        try:
            if hasattr(env, "get_attr"):
                observed, sizes = env.get_attr("observe_automaton")[0], env.get_attr("monitor_sizes")[0]
            else:
                observed, sizes = env.get_wrapper_attr("observe_automaton"), env.get_wrapper_attr("monitor_sizes")
        except AttributeError:
            observed, sizes = False, ()
        sizes = tuple(sizes)
    if not observed:
        raise ValueError("reading the monitors' states from the observation (automaton_features other "
                         "than 'onehot', counterfactual_costs) needs them observed: observe the automaton "
                         "(the method's default for ppo-ltl, observe_automaton = true otherwise)")
    return StateLayout(int(env.observation_space.shape[0]) - sum(sizes), sizes)


def rules_of_env(env: Any):
    """The rules of the cost wrapper around ``env``: a :class:`~ltlmon_rl.VecLTLCostWrapper`
    in a VecEnv chain, or a :class:`~ltlmon_rl.LTLCostWrapper` in each sub-env or gymnasium env."""
    wrapper = cost_wrapper_of(env)
    if wrapper is not None:
        return tuple(wrapper.rules)
    try:
        if hasattr(env, "get_attr"):
            return tuple(env.get_attr("rules")[0])
        return tuple(env.get_wrapper_attr("rules"))
    except AttributeError:
        raise ValueError("PPOLagrangian needs environments wrapped in ltlmon_rl.LTLCostWrapper or "
                         "ltlmon_rl.VecLTLCostWrapper, or rules=...") from None
