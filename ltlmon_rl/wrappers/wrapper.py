"""LTLCostWrapper: per-rule LTL costs and the product-MDP observation.

Each ``step`` labels the new state, steps every rule's LTL3 monitor with
those labels (``ltlmon.CostModel``: a rule costs its weight on the step
its verdict becomes violated, then restarts or stays, optionally a pending
cost per undecided step), and reports in ``info``:

* ``cost``: the sum of the rule costs (what constrained RL code usually reads);
* ``costs``: ``{rule: cost}``; ``verdicts``: ``{rule: "undecided" | "satisfied" | "violated"}``;
* ``automaton_states``: ``{rule: monitor state}``; ``violations``: rules violated at this step;
* ``labels``: the propositions of the new state;
* ``cost_vector``: the costs as a numpy array in rule order (what
  :class:`ltlmon_rl.algos.PPOLagrangian` reads);
* ``ltl_episode`` (on the last step of an episode only): ``{"costs": per-rule
  episode cost, "violated": per-rule bool}``, numpy arrays in rule order.

A rule with ``at_end = "charge"`` costs its weight on the last step of an
episode (termination or truncation) when the finite trace of the episode
violates it and no violation of it was charged before in the episode
(:meth:`ltlmon.CostModel.finish`); the rule is then listed in
``violations``.  In ``memoryless`` mode nothing is charged at the end: a
verdict on the whole episode needs the memory that mode leaves out.

Monitors restart on ``reset``; the initial state's labels are not read (the
first letter a monitor reads is the state after the first action).  With
``observe_automaton=True`` each monitor's state, one-hot, is appended to the
observation (a Box gets longer; a Dict gets an ``"automaton"`` key), so the
policy sees the product state.  A Box of any shape is flattened first.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from ltlmon import CostModel, Rule, Spec, load_spec

from .labelers import Labeler, SelfLabeler, make_labeler

AUTOMATON_KEY = "automaton"


def named_rules(spec: Spec | str | Path | Sequence[Rule]) -> tuple[str, tuple[Rule, ...]]:
    """The name and the rules of ``spec``: a spec file, a :class:`ltlmon.Spec`, or rules (named
    ``"rules"``); what every cost wrapper takes as its ``spec``."""
    if isinstance(spec, (str, Path)):
        spec = load_spec(spec)
    if isinstance(spec, Spec):
        return spec.name, spec.rules
    rules = tuple(spec)
    if not rules or not all(isinstance(r, Rule) for r in rules):
        raise TypeError("spec must be a spec file path, a Spec, or a non-empty sequence of ltlmon.Rule")
    return "rules", rules


def extended_space(space: gym.Space, onehot_size: int) -> gym.Space:
    """``space`` with ``onehot_size`` monitor-state entries in [0, 1] appended: a Box of
    any shape is flattened first; a Dict gets an ``"automaton"`` key."""
    extra = gym.spaces.Box(0.0, 1.0, (onehot_size,), dtype=np.float32)
    if isinstance(space, gym.spaces.Box):
        dtype = np.result_type(space.dtype, np.float32)
        low = np.concatenate([space.low.reshape(-1).astype(dtype), np.zeros(onehot_size, dtype)])
        high = np.concatenate([space.high.reshape(-1).astype(dtype), np.ones(onehot_size, dtype)])
        return gym.spaces.Box(low, high, dtype=dtype)
    if isinstance(space, gym.spaces.Dict):
        if AUTOMATON_KEY in space.spaces:
            raise ValueError(f"the observation Dict already has a key {AUTOMATON_KEY!r}")
        return gym.spaces.Dict({**space.spaces, AUTOMATON_KEY: extra})
    raise TypeError(f"observe_automaton needs a Box or a Dict observation space, not {space}")


def charge(model: CostModel, labels: Any, episode_ends: bool):
    """Step ``model`` on ``labels`` and add its end-of-episode charges when
    ``episode_ends``: ``(total, costs, verdicts, states, violations)`` as
    :meth:`ltlmon.CostModel.step_raw` returns them."""
    total, costs, verdicts, states, violations = model.step_raw(labels)
    if episode_ends:
        end = model.finish()
        for name in end.violations:
            costs[name] += end.costs[name]
            violations.append(name)
        total += end.total
    return total, costs, verdicts, states, violations


def layers(env: Any) -> list[Any]:
    """``env`` and every environment it wraps, outermost first."""
    chain = []
    while env is not None:
        chain.append(env)
        env = getattr(env, "env", None)
    return chain


class LabelInfoWrapper(gym.Wrapper):
    """Writes the labels of each new state into ``info["labels"]`` (after ``reset`` and
    each ``step``), so that a :class:`~ltlmon_rl.VecLTLCostWrapper` outside a VecEnv can
    monitor the sub-environments without calling into them."""

    def __init__(self, env: gym.Env, labeler: Labeler | Callable[[Any], Any] | None = None, *,
                 propositions: Iterable[str] | None = None):
        super().__init__(env)
        self.labeler = make_labeler(env, labeler, propositions)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        return obs, {**info, "labels": dict(self.labeler(self.env))}

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, {**info, "labels": self.labeler(self.env)}


def _cost_vector(costs: dict[str, float]) -> np.ndarray:
    """A step's per-rule costs (a dict in rule order) as an array, as ``info["cost_vector"]``."""
    return np.fromiter(costs.values(), dtype=np.float64, count=len(costs))


class LTLCostWrapper(gym.Wrapper):
    """Emit per-rule LTL costs in ``info`` and optionally observe the monitors' states.

    ``spec``: a spec file path, an :class:`ltlmon.Spec`, or a list of
    :class:`ltlmon.Rule`.  ``labeler``: None if the environment labels
    itself, else a labeler or a function ``fn(env) -> {proposition: bool}``
    (then give ``propositions``).  ``memoryless``: restart every monitor
    before each step, so a rule costs only when the current labels alone
    violate it (the raw per-step cost of the paper's PPO-Lagrangian
    baseline, without automaton memory); with ``observe_automaton`` too, the
    observation shows a second set of monitors that runs through the episode
    (the restarted ones would show nothing the labels do not), the states
    evaluation, which never restarts them, observes.  ``missing_as_false``:
    propositions a rule needs but the labels lack count as false.
    """

    def __init__(self, env: gym.Env, spec: Spec | str | Path | Sequence[Rule],
                 labeler: Labeler | Callable[[Any], Any] | None = None, *,
                 propositions: Iterable[str] | None = None, observe_automaton: bool = False,
                 memoryless: bool = False, missing_as_false: bool = False):
        super().__init__(env)
        self.spec_name, self.rules = named_rules(spec)
        self.labeler = make_labeler(env, labeler, propositions)
        # the labeler's other outputs are known atoms no rule reads; any other name in the labels is an error
        self.model = CostModel(self.rules, missing_as_false=missing_as_false,
                               propositions=self.labeler.propositions)
        missing = [a for a in self.model.atoms if a not in self.labeler.propositions]
        if missing and not missing_as_false:
            raise ValueError(f"the labeler does not provide the propositions {missing} that the rules of "
                             f"{self.spec_name!r} use; it provides {list(self.labeler.propositions)}")
        self.rule_names = tuple(r.name for r in self.rules)
        self.monitor_sizes = tuple(self.model.num_states[n] for n in self.rule_names)
        self.observe_automaton = observe_automaton
        self.memoryless = memoryless
        self._offsets = np.cumsum((0,) + self.monitor_sizes[:-1])
        self._onehot_size = int(sum(self.monitor_sizes))
        self._states = [0] * len(self.rules)
        self._index = {name: k for k, name in enumerate(self.rule_names)}
        self._episode_costs = np.zeros(len(self.rules))
        self._episode_violated = np.zeros(len(self.rules), dtype=bool)
        if observe_automaton:
            self.observation_space = extended_space(env.observation_space, self._onehot_size)
        self._observed = (CostModel(self.rules, missing_as_false=missing_as_false,
                                    propositions=self.labeler.propositions)
                          if memoryless and observe_automaton else None)

    def automaton_onehot(self) -> np.ndarray:
        """The one-hot encoding of every rule's monitor state, concatenated."""
        vec = np.zeros(self._onehot_size, dtype=np.float32)
        for offset, state in zip(self._offsets, self._states):
            vec[offset + state] = 1.0
        return vec

    def _observe(self, obs: Any) -> Any:
        if not self.observe_automaton:
            return obs
        onehot = self.automaton_onehot()
        if isinstance(obs, dict):
            return {**obs, AUTOMATON_KEY: onehot}
        return np.concatenate([np.asarray(obs, dtype=self.observation_space.dtype).reshape(-1), onehot])

    # -- lookahead -----------------------------------------------------------------
    def snapshot(self) -> tuple | None:
        """The wrapper's own state (monitors, observed automaton states) for
        :meth:`restore`, or None when the labeler may hold state of its own (only
        self-labelling envs are known to be stateless labelers)."""
        if not isinstance(self.labeler, SelfLabeler):
            return None
        observed = self._observed.snapshot() if self._observed is not None else None
        return (self.model.snapshot(), tuple(self._states), self._episode_costs.copy(),
                self._episode_violated.copy(), observed)

    def restore(self, snapshot: tuple) -> None:
        """Load a :meth:`snapshot` of this wrapper or of one built with the same rules."""
        model, states, episode_costs, episode_violated, observed = snapshot
        self.model.restore(model)
        if self._observed is not None:
            self._observed.restore(observed)
        self._states = list(states)
        self._episode_costs, self._episode_violated = episode_costs.copy(), episode_violated.copy()

    # -- gym API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.model.reset()
        if self._observed is not None:
            self._observed.reset()
        self._states = [0] * len(self.rules)
        self._episode_costs = np.zeros(len(self.rules))
        self._episode_violated = np.zeros(len(self.rules), dtype=bool)
        info = dict(info)
        info["labels"] = dict(self.labeler(self.env))
        info["automaton_states"] = dict(zip(self.rule_names, self._states))
        return self._observe(obs), info

    def _charge(self, labels: Any, episode_ends: bool):
        """Step the monitors on ``labels`` (restarted first when memoryless) and add
        the end-of-episode charges when ``episode_ends``: the cost model's
        ``(total, costs, verdicts, states, violations)``."""
        if self.memoryless:
            self.model.restart_monitors()
            return self.model.step_raw(labels)
        return charge(self.model, labels, episode_ends)

    def cost_of_holding(self, steps: int, episode_ends: bool) -> np.ndarray:
        """The per-rule costs (in rule order, summed) of ``steps`` more steps on which the
        labels stay what they are now (the episode ending with the last one when
        ``episode_ends``), as :meth:`step` would report them; changes nothing.  The
        shields' shortcut for lookaheads over which the env guarantees constant labels."""
        labels = self.labeler(self.env)
        saved = self.model.snapshot()
        total = np.zeros(len(self.rules))
        try:
            for k in range(steps):
                costs = self._charge(labels, episode_ends and k == steps - 1)[1]
                total += _cost_vector(costs)
            return total
        finally:
            self.model.restore(saved)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        labels = self.labeler(self.env)
        total, costs, verdicts, states, violations = self._charge(labels, terminated or truncated)
        if self.observe_automaton:
            observed = states if self._observed is None else self._observed.step_raw(labels)[3]
            self._states = list(observed.values())
        vector = _cost_vector(costs)
        self._episode_costs += vector
        for name in violations:
            self._episode_violated[self._index[name]] = True
        info = dict(info)
        info["labels"] = labels
        info["cost"] = total
        info["costs"] = costs
        info["verdicts"] = verdicts
        info["automaton_states"] = states
        info["violations"] = violations
        info["cost_vector"] = vector
        if terminated or truncated:
            info["ltl_episode"] = {"costs": self._episode_costs.copy(), "violated": self._episode_violated.copy()}
        return self._observe(obs), reward, terminated, truncated, info
