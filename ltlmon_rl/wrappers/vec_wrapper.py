"""VecLTLCostWrapper: the rules' monitors for every sub-environment of a VecEnv at once.

The per-environment :class:`ltlmon_rl.LTLCostWrapper` steps one Python
monitor per rule per environment.  This wrapper sits outside a
stable-baselines3 ``VecEnv`` and steps all of them with one numpy call per
step (:class:`ltlmon.VectorCostModel`, a :class:`ltlmon.MonitorBank`
underneath).  Each sub-environment must report its labels in
``info["labels"]`` (wrap it in :class:`ltlmon_rl.wrappers.wrapper.LabelInfoWrapper`);
the wrapper writes the same ``info`` keys as ``LTLCostWrapper``
(``cost``, ``cost_vector``, ``ltl_episode``, and with ``info_dicts`` also
``costs``, ``verdicts``, ``automaton_states``, ``violations``) and, with
``observe_automaton``, appends the monitors' one-hot states to the
observations, the terminal observation of a finished episode included.
The two wrappers give the same costs and observations (``tests/rl/test_vec_wrapper.py``).

Where a sub-environment's episode ends, SB3's VecEnv has already reset it: the
costs of that last step, the end-of-episode charges (rules with ``at_end =
"charge"``) and ``ltl_episode`` are reported, then that environment's monitors
restart, so the returned (first) observation of the new episode carries the
initial monitor states.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from ltlmon import VERDICT_CODES, LetterEncoder, Rule, Spec, VectorCostModel

from .wrapper import named_rules, extended_space


class VecLTLCostWrapper(VecEnvWrapper):
    """Per-rule LTL costs for all sub-environments of ``venv`` (see the module docstring).

    ``spec``: a spec file path, a :class:`ltlmon.Spec` or a list of
    :class:`ltlmon.Rule`.  ``observe_automaton``, ``memoryless`` and
    ``missing_as_false`` mean what they mean for :class:`ltlmon_rl.LTLCostWrapper`.
    ``info_dicts=False`` writes no per-step keys into the infos (only
    ``ltl_episode`` when an episode ends): the step's costs are then only in
    :attr:`last_costs`, shape (num_envs, num_rules), which is what training reads (and
    :attr:`last_letters`, the step's letters over ``model.atoms``).
    ``extra_costs``: an info key under which every sub-environment reports per-rule
    costs of its own on every step (an array in rule order), added to the monitors'
    costs, their episode sums and :attr:`last_costs` (not to the violations): a
    punishing shield's ``shield_cost`` (:class:`ltlmon_rl.wrappers.shield.ShieldWrapper`).
    """

    is_ltl_cost_wrapper = True  # found by ltlmon_rl.algos.rules_of_env

    def __init__(self, venv: VecEnv, spec: Spec | str | Path | Sequence[Rule], *, observe_automaton: bool = False,
                 memoryless: bool = False, missing_as_false: bool = False, info_dicts: bool = True,
                 extra_costs: str | None = None):
        self.spec_name, self.rules = named_rules(spec)
        self.rule_names = tuple(r.name for r in self.rules)
        self.model = VectorCostModel(self.rules, venv.num_envs)
        self.encoder = LetterEncoder(self.model.atoms, allow_unknown=True, missing_as_false=missing_as_false)
        self.monitor_sizes = tuple(int(n) for n in self.model.bank.num_states)
        self.observe_automaton, self.memoryless, self.info_dicts = observe_automaton, memoryless, info_dicts
        self.extra_costs = extra_costs
        self._offsets = np.cumsum((0,) + self.monitor_sizes[:-1])
        self._onehot_size = int(sum(self.monitor_sizes))
        self._env_index = np.arange(venv.num_envs)[:, None]
        space = venv.observation_space
        if observe_automaton:
            space = extended_space(space, self._onehot_size)
            if not hasattr(space, "shape") or space.shape is None or len(space.shape) != 1:
                raise TypeError(f"VecLTLCostWrapper observes the automaton on Box observations only, not {space}")
        super().__init__(venv, observation_space=space)
        k, n = len(self.rules), venv.num_envs
        self._episode_costs = np.zeros((n, k))
        self._episode_violated = np.zeros((n, k), dtype=bool)
        self.last_costs = np.zeros((n, k))  # the costs of the last step, per env and rule
        self.last_letters = np.zeros(n, dtype=np.int64)  # its letters (counterfactual experience replays them)
        # memoryless costs restart their monitors every step; what is observed runs through the episode
        self._observed = VectorCostModel(self.rules, n) if memoryless and observe_automaton else None

    # -- observations ----------------------------------------------------------------
    def automaton_onehot(self, states: np.ndarray | None = None) -> np.ndarray:
        """One-hot monitor states, shape (num_envs, sum of monitor sizes)."""
        if states is None:
            states = (self._observed if self._observed is not None else self.model).bank.states
        out = np.zeros((len(states), self._onehot_size), dtype=np.float32)
        out[self._env_index, self._offsets + states] = 1.0
        return out

    def _observe(self, obs: np.ndarray, states: np.ndarray | None = None) -> np.ndarray:
        if not self.observe_automaton:
            return obs
        flat = np.asarray(obs, dtype=self.observation_space.dtype).reshape(len(obs), -1)
        return np.concatenate([flat, self.automaton_onehot(states)], axis=1)

    # -- VecEnv API ------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self.model.reset()
        if self._observed is not None:
            self._observed.reset()
        self._episode_costs[:] = 0.0
        self._episode_violated[:] = False
        return self._observe(obs)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        encode = self.encoder.encode
        try:
            letters = np.array([encode(info["labels"]) for info in infos], dtype=np.int64)
        except KeyError:
            raise KeyError("VecLTLCostWrapper needs info['labels'] from every sub-environment: wrap each in "
                           "ltlmon_rl.wrappers.wrapper.LabelInfoWrapper") from None
        if self.memoryless:
            self.model.restart_monitors()
        # the encoder's letters are in range: no check (a third of a monitor step)
        costs, events, verdicts, states = self.model.step(letters, check=False)
        observed = states if self._observed is None else self._observed.step(letters, check=False)[3]
        dones = np.asarray(dones, dtype=bool)
        if not self.memoryless and dones.any():
            end_costs, charged, _ = self.model.finish(dones)
            costs = costs + end_costs
            events = events | charged
        if self.extra_costs is not None:
            try:
                costs = costs + np.stack([info[self.extra_costs] for info in infos])
            except KeyError:
                raise KeyError(f"VecLTLCostWrapper(extra_costs={self.extra_costs!r}) needs "
                               f"info[{self.extra_costs!r}] from every sub-environment's step") from None
        self._episode_costs += costs
        self._episode_violated |= events
        self.last_costs = costs
        self.last_letters = letters
        if self.info_dicts:
            totals = costs.sum(axis=1).tolist()
            for i, info in enumerate(infos):
                info["cost"] = totals[i]
                info["cost_vector"] = costs[i]
                info["costs"] = dict(zip(self.rule_names, costs[i].tolist()))
                info["verdicts"] = {r: VERDICT_CODES[v].value for r, v in zip(self.rule_names, verdicts[i])}
                info["automaton_states"] = dict(zip(self.rule_names, states[i].tolist()))
                info["violations"] = [r for r, e in zip(self.rule_names, events[i]) if e]
        if dones.any():
            finished = np.flatnonzero(dones)
            if self.observe_automaton:
                onehot = self.automaton_onehot(observed)
            for i in finished:
                infos[i]["ltl_episode"] = {"costs": self._episode_costs[i].copy(),
                                           "violated": self._episode_violated[i].copy()}
                terminal = infos[i].get("terminal_observation")
                if self.observe_automaton and terminal is not None:
                    infos[i]["terminal_observation"] = np.concatenate(
                        [np.asarray(terminal, dtype=self.observation_space.dtype).reshape(-1), onehot[i]])
            self.model.reset(dones)
            if self._observed is not None:
                self._observed.reset(dones)
            self._episode_costs[dones] = 0.0
            self._episode_violated[dones] = False
        return self._observe(obs), rewards, dones, infos
