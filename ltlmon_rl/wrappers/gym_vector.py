"""LTLCostVectorWrapper: LTL rule costs for any gymnasium vector env, all envs in one numpy step.

:class:`ltlmon_rl.LTLCostWrapper` monitors one environment;
:class:`ltlmon_rl.VecLTLCostWrapper` sits outside a stable-baselines3 ``VecEnv``.
This wrapper is the same for gymnasium's own vector API
(:class:`gymnasium.vector.SyncVectorEnv`, :class:`gymnasium.vector.AsyncVectorEnv`
or any :class:`gymnasium.vector.VectorEnv`, as used by CleanRL and TorchRL): it
steps every rule's monitor in every sub-environment with one call of
:class:`ltlmon.VectorCostModel` and gives, env by env, the costs, violations,
verdicts and observations that one ``LTLCostWrapper`` per sub-environment gives
(``tests/rl/test_gym_vector.py`` checks it step for step).

Semantics (those of ``LTLCostWrapper``)
---------------------------------------
* The first letter a monitor reads is the labels after the first action; the
  labels of a reset state are not read.  ``reset`` restarts the monitors (of
  the envs in ``options["reset_mask"]`` only, when given).
* A rule costs its weight on the step its verdict becomes violated, then
  restarts (``on_violation="reset"``) or stays violated and costs nothing more
  in the episode (``"stay"``); ``pending`` costs every undecided step.
* A rule with ``at_end="charge"`` is charged on the last step of an episode
  (termination or truncation) when the episode's finite trace violates it and
  no violation of it was charged before in the episode; the charge is added to
  that step's costs and counts as a violation of that step.  Nothing is
  charged at the end in ``memoryless`` mode.
* ``observe_automaton=True`` appends each rule's monitor state, one-hot, to
  every env's observation, in rule order (the layout of
  ``LTLCostWrapper.automaton_onehot``): a Box observation is flattened first
  (the vector space becomes ``Box((num_envs, obs_size + sum(monitor_sizes)))``);
  a Dict observation gets an ``"automaton"`` key of shape ``(num_envs,
  sum(monitor_sizes))``.

Labels
------
``labeler=None`` (default): each sub-environment reports its labels in its step
``info["labels"]`` (a mapping proposition -> bool), which gymnasium batches into
``infos["labels"]``, a dict of bool arrays with ``_name`` masks.  The built-in
environments (grid world, Zones, driving) do; wrap any other one in
:class:`ltlmon_rl.wrappers.wrapper.LabelInfoWrapper` (``LabelInfoWrapper(env, labeler)``)
inside the env factory.  This works for sync and async vector envs and is the
fastest way (no Python call per sub-environment).  Label names no rule reads
are ignored.

``labeler=...`` (a :class:`ltlmon_rl.Labeler`, a function ``fn(env)`` with
``propositions``, or ``"self"`` for each sub-env's own ``labels()``): called
on each sub-environment (``SyncVectorEnv.envs[i]``) after each step, as
``LTLCostWrapper`` calls its labeler; sync vector envs only (an async env's
sub-environments live in other processes: use ``LabelInfoWrapper`` there).

Autoreset modes (``gymnasium.vector.AutoresetMode``)
----------------------------------------------------
* ``NEXT_STEP`` (gymnasium's default): the step that ends an episode reports
  its costs, the end-of-episode charges and ``ltl_episode``, and its observation
  carries the terminal monitor states.  On the next step that env is reset by
  the vector env (reward 0, reset observation): its monitors restart, read
  nothing and cost nothing; its cost entries are 0 with their ``_key`` mask
  false (the per-env wrapper's reset writes no costs), and its observation
  carries the initial monitor states.
* ``SAME_STEP``: the step that ends an episode already returns the reset
  observation.  The costs of that last step are computed on the terminal labels
  (``infos["final_info"]["labels"]``) and reported in the top-level infos like
  any other step's; the monitors then restart, so the returned observation
  carries the initial monitor states and ``infos["final_obs"][i]`` the terminal
  ones.  Needs ``labeler=None`` (a labeler called after the step would see the
  reset state).
* ``DISABLED``: episodes are reset by the caller through
  ``reset(options={"reset_mask": mask})``, which restarts those envs' monitors.

``infos`` (gymnasium's vector-info convention: arrays over envs, each key
``k`` with a boolean mask ``_k`` of the envs that have it)
------------------------------------------------------------------------------
On every step, masked false for envs on their autoreset step:

* ``cost``: ``(num_envs,)`` float, the sum of the rule costs;
* ``cost_vector``: ``(num_envs, num_rules)`` float, the costs in rule order;

and with ``info_dicts=True`` (the default) also

* ``costs``: ``{rule: (num_envs,) float}``;
* ``violations``: ``{rule: (num_envs,) bool}``, true where the rule was violated
  (or charged at the end) on this step (``LTLCostWrapper`` lists these rules'
  names instead);
* ``verdicts``: ``{rule: (num_envs,) object}``, the LTL3 verdict strings
  ``"undecided" | "satisfied" | "violated"``;
* ``automaton_states``: ``{rule: (num_envs,) int}``, the monitor states after
  the step (after a restart), not masked: on an autoreset step they are the
  initial states, as the per-env wrapper's reset info says;
* ``labels``: with a ``labeler``, ``{proposition: (num_envs,) bool}`` (without
  one, the envs' own ``infos["labels"]`` stay as they are).

On the step that ends an episode (masked by ``terminated | truncated``):

* ``ltl_episode``: ``{"costs": (num_envs, num_rules) float, "violated":
  (num_envs, num_rules) bool}``: the episode's per-rule cost and whether the
  rule was violated in it.

With ``info_dicts``, ``reset`` adds ``automaton_states`` (and ``labels`` with a
labeler) for the envs it reset.  The same step's arrays, unmasked, are the attributes
:attr:`~LTLCostVectorWrapper.last_costs`, ``last_events``, ``last_verdicts``
(codes of :data:`ltlmon.VERDICT_CODES`) and ``last_states``, each ``(num_envs,
num_rules)``; training code that reads them can pass ``info_dicts=False``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper
from gymnasium.vector.utils import batch_space

from ltlmon import VERDICT_CODES, LetterEncoder, Rule, Spec, VectorCostModel

from .labelers import Labeler, SelfLabeler, make_labeler
from .wrapper import AUTOMATON_KEY, named_rules, extended_space

__all__ = ["LTLCostVectorWrapper"]

_VERDICT_STRINGS = np.array([v.value for v in VERDICT_CODES], dtype=object)


def autoreset_mode_of(env: VectorEnv) -> AutoresetMode:
    """The vector env's ``metadata["autoreset_mode"]`` as an :class:`AutoresetMode`
    (``NEXT_STEP``, gymnasium's default, with a warning when the key is missing)."""
    mode = env.metadata.get("autoreset_mode")
    if mode is None:
        warnings.warn(f"{env} has no metadata['autoreset_mode']: assuming AutoresetMode.NEXT_STEP",
                      stacklevel=3)
        return AutoresetMode.NEXT_STEP
    return mode if isinstance(mode, AutoresetMode) else AutoresetMode(mode)


class LTLCostVectorWrapper(VectorWrapper):
    """Per-rule LTL costs for every sub-environment of a gymnasium vector env (see the module docstring).

    ``spec``: a spec file path, an :class:`ltlmon.Spec`, or a list of :class:`ltlmon.Rule`.
    ``labeler``: None to read ``infos["labels"]``; else a labeler, a function
    ``fn(env) -> {proposition: bool}`` (give ``propositions``) or ``"self"``, called on
    each sub-environment of a :class:`gymnasium.vector.SyncVectorEnv`.
    ``observe_automaton``, ``memoryless`` and ``missing_as_false`` mean what they mean
    for :class:`ltlmon_rl.LTLCostWrapper`.  ``info_dicts=False``: only ``cost``,
    ``cost_vector`` and ``ltl_episode`` go into the infos (the rest stays in the
    ``last_*`` attributes).
    """

    def __init__(self, env: VectorEnv, spec: Spec | str | Path | Sequence[Rule],
                 labeler: Labeler | Callable[[Any], Any] | str | None = None, *,
                 propositions: Iterable[str] | None = None, observe_automaton: bool = False,
                 memoryless: bool = False, missing_as_false: bool = False, info_dicts: bool = True):
        super().__init__(env)
        self.spec_name, self.rules = named_rules(spec)
        self.rule_names = tuple(r.name for r in self.rules)
        n, k = env.num_envs, len(self.rules)
        self.model = VectorCostModel(self.rules, n)
        self.atoms: tuple[str, ...] = tuple(self.model.atoms)
        self.autoreset_mode = autoreset_mode_of(env)
        self.observe_automaton, self.memoryless = observe_automaton, memoryless
        self.missing_as_false, self.info_dicts = missing_as_false, info_dicts
        self.monitor_sizes = tuple(int(s) for s in self.model.bank.num_states)
        self._offsets = np.cumsum((0,) + self.monitor_sizes[:-1]).astype(np.int64)
        self._onehot_size = int(sum(self.monitor_sizes))
        self._env_index = np.arange(n)[:, None]
        self._bits = [(name, f"_{name}", np.int64(1) << i) for i, name in enumerate(self.atoms)]
        self._bit_values = np.int64(1) << np.arange(len(self.atoms), dtype=np.int64)

        # labels: from infos, or from one labeler per sub-environment
        self._labelers: list[Labeler] | None = None
        self._sub_envs: list[gym.Env] | None = None
        if labeler is not None:
            sub_envs = getattr(env.unwrapped, "envs", None)
            if sub_envs is None:
                raise TypeError(f"a labeler is called on each sub-environment, which "
                                f"{type(env.unwrapped).__name__} does not expose (only SyncVectorEnv does): "
                                "pass labeler=None and wrap each sub-environment in "
                                "ltlmon_rl.wrappers.wrapper.LabelInfoWrapper(env, labeler), which reports its labels "
                                "in info['labels']")
            if self.autoreset_mode == AutoresetMode.SAME_STEP:
                raise ValueError("with AutoresetMode.SAME_STEP a sub-environment is already reset when a "
                                 "labeler could read it: pass labeler=None and report the labels in "
                                 "info['labels'] (ltlmon_rl.wrappers.wrapper.LabelInfoWrapper), read from "
                                 "infos['final_info']")
            self._sub_envs = list(sub_envs)
            self._labelers = [SelfLabeler(e) if labeler == "self" else make_labeler(e, labeler, propositions)
                              for e in self._sub_envs]
            provided = self._labelers[0].propositions
            missing = [a for a in self.atoms if a not in provided]
            if missing and not missing_as_false:
                raise ValueError(f"the labeler does not provide the propositions {missing} that the rules of "
                                 f"{self.spec_name!r} use; it provides {list(provided)}")
            # as strict as LTLCostWrapper: a label name that is neither an atom nor declared is an error
            self._encoder = LetterEncoder(self.atoms, missing_as_false=missing_as_false, ignored=provided)
            self._propositions = tuple(provided)

        if observe_automaton:
            single = extended_space(env.single_observation_space, self._onehot_size)
            self.single_observation_space = single
            self.observation_space = batch_space(single, n)
            self._obs_dtype = single.dtype if isinstance(single, gym.spaces.Box) else None

        self._autoreset = np.zeros(n, dtype=bool)  # NEXT_STEP: the envs whose next step is their reset
        self._episode_costs = np.zeros((n, k))
        self._episode_violated = np.zeros((n, k), dtype=bool)
        self.last_costs = np.zeros((n, k))                      # the last step's costs, per env and rule
        self.last_events = np.zeros((n, k), dtype=bool)         # its violation (and end-charge) events
        self.last_verdicts = np.zeros((n, k), dtype=np.int8)    # its LTL3 verdict codes
        self.last_states = np.zeros((n, k), dtype=np.int64)     # the monitor states after it
        # memoryless costs restart their monitors every step; what is observed runs through the episode
        self._observed = VectorCostModel(self.rules, n) if memoryless and observe_automaton else None

    # -- observations ----------------------------------------------------------------
    def automaton_onehot(self, states: np.ndarray | None = None) -> np.ndarray:
        """One-hot monitor states, shape ``(num_envs, sum(monitor_sizes))``, float32: per
        env the concatenation, in rule order, of each rule's one-hot state (the states of
        the observed monitors by default)."""
        if states is None:
            states = (self._observed if self._observed is not None else self.model).bank.states
        out = np.zeros((len(states), self._onehot_size), dtype=np.float32)
        out[self._env_index, self._offsets + states] = 1.0
        return out

    def _observe(self, obs: Any, onehot: np.ndarray) -> Any:
        if not self.observe_automaton:
            return obs
        if isinstance(obs, dict):
            return {**obs, AUTOMATON_KEY: onehot}
        flat = np.asarray(obs, dtype=self._obs_dtype).reshape(len(onehot), -1)
        return np.concatenate([flat, onehot.astype(self._obs_dtype, copy=False)], axis=1)

    def _observe_one(self, obs: Any, onehot: np.ndarray) -> Any:
        """One env's observation with its one-hot states (``final_obs`` under SAME_STEP)."""
        if isinstance(obs, dict):
            return {**obs, AUTOMATON_KEY: onehot}
        flat = np.asarray(obs, dtype=self._obs_dtype).reshape(-1)
        return np.concatenate([flat, onehot.astype(self._obs_dtype, copy=False)])

    # -- labels --------------------------------------------------------------------
    def _letters_from_infos(self, labels: dict[str, Any] | None, needed: np.ndarray) -> np.ndarray:
        """Bitmasks over :attr:`atoms` from batched ``labels`` (a dict of arrays with
        ``_name`` masks), for the envs where ``needed`` is true (0 elsewhere)."""
        if labels is None:
            if not needed.any():
                return np.zeros(self.num_envs, dtype=np.int64)
            raise KeyError("LTLCostVectorWrapper needs info['labels'] from every sub-environment: wrap "
                           "each in ltlmon_rl.wrappers.wrapper.LabelInfoWrapper(env, labeler), or pass a labeler "
                           "(SyncVectorEnv only)")
        if not self.atoms:
            return np.zeros(self.num_envs, dtype=np.int64)
        # fast path: every atom a bool array, present in every env that needs it
        try:
            table = np.array([labels[name] for name, _, _ in self._bits])  # (atoms, envs)
            present = np.logical_and.reduce([labels[key] for _, key, _ in self._bits])
        except KeyError:
            return self._letters_checked(labels, needed)
        if table.dtype != np.bool_ or not (present | ~needed).all():
            return self._letters_checked(labels, needed)
        letters = table.T @ self._bit_values
        if not needed.all():
            letters[~needed] = 0
        return letters

    def _letters_checked(self, labels: dict[str, Any], needed: np.ndarray) -> np.ndarray:
        """:meth:`_letters_from_infos` for labels with missing atoms or non-bool arrays:
        missing atoms are an error naming them, or false with ``missing_as_false``."""
        letters = np.zeros(self.num_envs, dtype=np.int64)
        for name, mask_key, bit in self._bits:
            values = labels.get(name)
            present = labels.get(mask_key)
            if values is None or (present is not None and not present[needed].all()):
                if not self.missing_as_false:
                    envs = np.flatnonzero(needed if values is None else needed & ~present)
                    raise KeyError(f"no label {name!r} (an atom of the rules of {self.spec_name!r}) in the "
                                   f"info['labels'] of envs {envs[:5].tolist()}; pass missing_as_false=True "
                                   "to read missing atoms as false")
                if values is None:
                    continue
            if values.dtype != np.bool_:
                # object arrays (numpy bools), None where absent
                values = np.asarray(values == True, dtype=bool)  # noqa: E712
            letters += values * bit
        letters[~needed] = 0
        return letters

    def _labels_from_labelers(self) -> list[Any]:
        assert self._labelers is not None and self._sub_envs is not None
        return [lab(e) for lab, e in zip(self._labelers, self._sub_envs)]

    def _letters_from_labels(self, labels: list[Any], needed: np.ndarray) -> np.ndarray:
        encode = self._encoder.encode
        return np.array([encode(x) if need else 0 for x, need in zip(labels, needed)], dtype=np.int64)

    def _labels_info(self, labels: list[Any], mask: np.ndarray) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        for p in self._propositions:
            out[p] = np.array([bool(x.get(p, False)) if m else False for x, m in zip(labels, mask)])
            out[f"_{p}"] = mask.copy()
        return out

    # -- VectorEnv API -------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset the vector env and restart the monitors: of all envs, or of those in
        ``options["reset_mask"]`` (a bool array, gymnasium's partial reset)."""
        mask = None
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
            options = dict(options)  # the vector env pops the mask: leave the caller's dict alone
        obs, infos = self.env.reset(seed=seed, options=options)
        self.model.reset(mask)
        if self._observed is not None:
            self._observed.reset(mask)
        every = np.ones(self.num_envs, dtype=bool) if mask is None else mask
        self._autoreset[every] = False
        self._episode_costs[every] = 0.0
        self._episode_violated[every] = False
        states = self.model.bank.states
        self.last_states = states
        if self.info_dicts:
            infos = dict(infos)
            infos["automaton_states"] = self._per_rule(states, every)
            infos["_automaton_states"] = every.copy()
            if self._labelers is not None:
                infos["labels"] = self._labels_info(self._labels_from_labelers(), every)
                infos["_labels"] = every.copy()
        return self._observe(obs, self.automaton_onehot()), infos

    def step(self, actions: Any) -> tuple[Any, Any, Any, Any, dict[str, Any]]:
        """Step the vector env and every monitor of every env that took a step
        (see the module docstring for the infos and the autoreset modes)."""
        obs, rewards, terminations, truncations, infos = self.env.step(actions)
        dones = np.logical_or(terminations, truncations)
        mode = self.autoreset_mode
        resetting = self._autoreset if mode == AutoresetMode.NEXT_STEP else None
        stepped = ~resetting if resetting is not None else np.ones(self.num_envs, dtype=bool)
        some_reset = resetting is not None and bool(resetting.any())

        # this step's letters
        labels_list = None
        if self._labelers is not None:
            labels_list = self._labels_from_labelers()
            letters = self._letters_from_labels(labels_list, stepped)
        else:
            labels = infos.get("labels")
            if mode == AutoresetMode.SAME_STEP and dones.any():
                # the top-level labels of a finished env are those of its reset state
                final = infos.get("final_info", {}).get("labels")
                letters = self._letters_from_infos(labels, ~dones)
                letters += self._letters_from_infos(final, dones)
            else:
                letters = self._letters_from_infos(labels, stepped)

        # one step of every monitor
        if self.memoryless:
            self.model.restart_monitors()
        costs, events, verdicts, states = self.model.step(letters, check=False)
        observed = None if self._observed is None else self._observed.step(letters, check=False)[3]
        if some_reset:
            # NEXT_STEP: these envs were reset, not stepped: restart their monitors, drop what they read
            self.model.reset(resetting)
            states = self.model.bank.states
            if self._observed is not None:
                self._observed.reset(resetting)
                observed = self._observed.bank.states
            costs = np.where(resetting[:, None], 0.0, costs)
            events = events & stepped[:, None]
            verdicts = np.where(resetting[:, None], 0, verdicts).astype(np.int8, copy=False)
        any_done = bool(dones.any())
        if any_done and not self.memoryless:
            end_costs, charged, _ = self.model.finish(dones)
            costs = costs + end_costs
            events = events | charged
        self._episode_costs += costs
        self._episode_violated |= events
        self.last_costs, self.last_events = costs, events
        self.last_verdicts, self.last_states = verdicts, states
        if observed is None:
            observed = states

        infos = dict(infos)
        infos["cost"] = costs.sum(axis=1)
        infos["_cost"] = stepped.copy()
        infos["cost_vector"] = costs
        infos["_cost_vector"] = stepped.copy()
        if self.info_dicts:
            infos["costs"] = self._per_rule(costs, stepped)
            infos["_costs"] = stepped.copy()
            infos["violations"] = self._per_rule(events, stepped)
            infos["_violations"] = stepped.copy()
            infos["verdicts"] = self._per_rule(verdicts, stepped, _VERDICT_STRINGS)
            infos["_verdicts"] = stepped.copy()
            every = np.ones(self.num_envs, dtype=bool)
            infos["automaton_states"] = self._per_rule(states, every)
            infos["_automaton_states"] = every
            if labels_list is not None:
                every = np.ones(self.num_envs, dtype=bool)
                infos["labels"] = self._labels_info(labels_list, every)
                infos["_labels"] = every.copy()
        if any_done:
            infos["ltl_episode"] = {"costs": np.where(dones[:, None], self._episode_costs, 0.0),
                                    "_costs": dones.copy(),
                                    "violated": self._episode_violated & dones[:, None],
                                    "_violated": dones.copy()}
            infos["_ltl_episode"] = dones.copy()
            self._episode_costs[dones] = 0.0
            self._episode_violated[dones] = False

        if mode == AutoresetMode.SAME_STEP and any_done:
            # the returned observations of finished envs are already reset ones
            if self.observe_automaton and "final_obs" in infos:
                terminal = self.automaton_onehot(observed)
                final_obs = infos["final_obs"].copy()
                for i in np.flatnonzero(dones):
                    final_obs[i] = self._observe_one(final_obs[i], terminal[i])
                infos["final_obs"] = final_obs
            self.model.reset(dones)
            if self._observed is not None:
                self._observed.reset(dones)
                observed = self._observed.bank.states
            else:
                observed = self.model.bank.states
        elif mode == AutoresetMode.NEXT_STEP:
            self._autoreset = dones.copy()
        return (self._observe(obs, self.automaton_onehot(observed) if self.observe_automaton else None),
                rewards, terminations, truncations, infos)

    def _per_rule(self, values: np.ndarray, mask: np.ndarray,
                  table: np.ndarray | None = None) -> dict[str, Any]:
        """``{rule: column}`` with a ``_rule`` mask per column (gymnasium's nested-info layout)."""
        out: dict[str, Any] = {}
        for j, name in enumerate(self.rule_names):
            column = values[:, j] if table is None else table[values[:, j]]
            out[name] = column
            out[f"_{name}"] = mask.copy()
        return out
