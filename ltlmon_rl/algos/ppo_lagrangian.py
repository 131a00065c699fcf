"""PPO-Lagrangian with one multiplier and one cost critic per rule, on stable-baselines3.

Everything PPO does stays SB3's: rollout collection, the reward buffer and
its GAE, the clipped policy loss, logging, callbacks, saving.  What is added:

* :class:`CostAwarePolicy`: SB3's actor-critic plus a cost critic with one
  output per rule, in one of two forms (``cost_critic``):

  - ``"shared"`` (default): the reward critic's output layer gets one more
    output per rule, ``[V, V_c1..V_ck]``, trained inside SB3's value loss on
    targets ``[R, C_1..C_k]``.  SB3 averages that loss over the 1 + k columns, so
    ``vf_coef`` is scaled by 1 + k while PPO trains and every column, the
    reward's included, weighs ``vf_coef`` as in plain PPO (the logged
    ``train/value_loss`` is the mean over the columns);
  - ``"separate"``: its own MLP on the flattened observation and its own
    optimiser, trained after PPO's epochs with the same epoch and minibatch
    schedule (a second training pass: about +30% training time on Zones);
* :class:`CostRolloutBuffer` (passed to SB3 as ``rollout_buffer_class``):
  per-rule costs, their values, per-rule GAE; costs are not bootstrapped at
  a time-limit truncation (SB3 bootstraps rewards there): the constraint is
  on the cost of the episode as it ended, and rules with ``at_end="charge"``
  are charged on that last step;
* :meth:`PPOLagrangian.collect_rollouts` calls SB3's, then computes the cost
  values in one batched pass and the cost GAE; each step's costs are read from
  the :class:`ltlmon_rl.VecLTLCostWrapper` in the VecEnv chain (one array), or
  else from ``info["cost_vector"]`` of each sub-env's
  :class:`ltlmon_rl.LTLCostWrapper`, and each finished episode's per-rule cost
  and violation flags from ``info["ltl_episode"]``;
* after each rollout, the episode costs J_k of the episodes that ended in it
  drive the multipliers (:mod:`ltlmon_rl.algos.lagrange`), then PPO
  trains on the mixed advantage ``(A_r - sum_k lambda_k A_c^k) / (1 + sum_k
  lambda_k)``, the reward advantages standardised over the rollout and the
  cost advantages centred (see :func:`ltlmon_rl.algos.lagrange.mixed_advantage`).

With ``lagrangian=False`` the multipliers stay 0 and the advantage is the
standardised ``A_r``: plain PPO through exactly the same code path (the "ppo"
baseline), which still measures and logs the costs.  SB3's per-minibatch
advantage normalisation is therefore off by default, for every method.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.preprocessing import preprocess_obs
from stable_baselines3.common.type_aliases import RolloutBufferSamples
from stable_baselines3.common.utils import obs_as_tensor
from torch import nn

from .dual import dual_step
from .features import extractor_kwargs
from .counterfactual import CounterfactualRows, counterfactual_rows
from .env_chain import StateLayout, cost_wrapper_of, observed_layout, rules_of_env
from .lagrange import DEFAULT_LAMBDA_LR, make_lagrange, gae, mixed_advantage
from .state import write_state

COST_CRITICS = ("shared", "separate")


class CostAwarePolicy(ActorCriticPolicy):
    """Actor-critic policy with an extra cost critic (one output per rule).

    ``cost_critic``: ``"shared"`` (one more output per rule on the reward
    critic's output layer, trained with it) or ``"separate"`` (own MLP of ``cost_net_arch`` and own
    optimiser); see the module docstring.
    """

    def __init__(self, *args, num_costs: int = 1, cost_critic: str = "shared",
                 cost_net_arch: tuple[int, ...] = (64, 64), **kwargs):
        if cost_critic not in COST_CRITICS:
            raise ValueError(f"unknown cost_critic {cost_critic!r}; "
                             f"expected one of {', '.join(COST_CRITICS)}")
        self.num_costs = num_costs
        self.cost_critic = cost_critic
        self.cost_net_arch = tuple(cost_net_arch)
        self.joint_values = False  # set by PPOLagrangian.train: evaluate_actions returns [V, V_c1..V_ck]
        super().__init__(*args, **kwargs)

    def _build(self, lr_schedule) -> None:
        super()._build(lr_schedule)
        for extractor in {id(e): e for e in (self.features_extractor, self.pi_features_extractor,
                                             self.vf_features_extractor)}.values():
            if hasattr(extractor, "init_tables"):  # after SB3's orthogonal init overwrote them
                extractor.init_tables()
        if self.cost_critic == "shared":
            # One value layer with 1 + k outputs, [V, V_c1..V_ck]: the cost values cost no
            # extra module, autograd op or optimiser tensor (a separate head was +5% time).
            self.value_net = nn.Linear(self.mlp_extractor.latent_dim_vf, 1 + self.num_costs).to(self.device)
            if self.ortho_init:  # as SB3 initialises value_net
                self.init_weights(self.value_net, gain=1)
            # rebuilt so that the optimiser moves the new layer
            self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1),
                                                  **self.optimizer_kwargs)
            return
        size = int(np.prod(spaces.flatten_space(self.observation_space).shape))
        layers: list[nn.Module] = []
        for width in self.cost_net_arch:
            layers += [nn.Linear(size, width), nn.Tanh()]
            size = width
        layers.append(nn.Linear(size, self.num_costs))
        self.cost_net = nn.Sequential(*layers).to(self.device)
        self.cost_optimizer = self.optimizer_class(self.cost_net.parameters(), lr=lr_schedule(1),
                                                   **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(num_costs=self.num_costs, cost_critic=self.cost_critic, cost_net_arch=self.cost_net_arch)
        return data

    def _reward_value(self, values: th.Tensor) -> th.Tensor:
        return values[:, :1] if self.cost_critic == "shared" else values

    def forward(self, obs: th.Tensor, deterministic: bool = False) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        actions, values, log_prob = super().forward(obs, deterministic)
        return actions, self._reward_value(values), log_prob

    def predict_values(self, obs: th.Tensor) -> th.Tensor:
        return self._reward_value(super().predict_values(obs))

    def predict_costs(self, obs: th.Tensor) -> th.Tensor:
        """Cost values, shape (batch, num_costs)."""
        if self.cost_critic == "shared":
            return super().predict_values(obs)[:, 1:]
        flat = preprocess_obs(obs, self.observation_space, normalize_images=self.normalize_images)
        return self.cost_net(flat.flatten(start_dim=1).float())

    def evaluate_actions(self, obs: th.Tensor,
                         actions: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor | None]:
        """SB3's ``evaluate_actions``; while ``joint_values`` is set (inside PPO's
        training of a shared cost critic) the values are ``[V, V_c1..V_ck]`` per row."""
        values, log_prob, entropy = super().evaluate_actions(obs, actions)
        return (values if self.joint_values else self._reward_value(values)), log_prob, entropy


class CostRolloutBuffer(RolloutBuffer):
    """SB3's rollout buffer plus per-rule costs, cost values, cost advantages and returns.

    :class:`PPOLagrangian` writes each step's costs with :meth:`record_costs`
    (before SB3's ``add`` of that step) and fills in the cost values and GAE
    with :meth:`compute_cost_returns` after the rollout.
    """

    def __init__(self, *args, num_costs: int = 1, cost_gamma: float = 0.99, cost_gae_lambda: float = 0.95,
                 **kwargs):
        self.num_costs = num_costs
        self.cost_gamma = cost_gamma
        self.cost_gae_lambda = cost_gae_lambda
        # ([V, V_c], [R, C]) per row, flattened like the observations, while a shared cost
        # critic trains (set_joint_targets)
        self.joint_targets: tuple[np.ndarray, np.ndarray] | None = None
        super().__init__(*args, **kwargs)

    def reset(self) -> None:
        shape = (self.buffer_size, self.n_envs, self.num_costs)
        self.costs = np.zeros(shape, dtype=np.float32)
        self.cost_values = np.zeros(shape, dtype=np.float32)
        self.cost_advantages = np.zeros(shape, dtype=np.float32)
        self.cost_returns = np.zeros(shape, dtype=np.float32)
        self.letters = np.zeros((self.buffer_size, self.n_envs), dtype=np.int64)
        super().reset()

    def record_costs(self, costs: np.ndarray) -> None:
        """This step's costs, shape (n_envs, num_costs), for the row SB3's next ``add`` fills."""
        self.costs[self.pos] = costs

    def record_letters(self, letters: np.ndarray) -> None:
        """This step's letters (one bitmask per env, over the cost model's atoms), for
        counterfactual experience."""
        self.letters[self.pos] = letters

    def compute_cost_returns(self, cost_values: np.ndarray, last_cost_values: np.ndarray,
                             dones: np.ndarray) -> None:
        """Cost GAE from the critic's values of every stored observation (flattened,
        buffer order) and of the observation after the last step."""
        self.cost_values = cost_values.reshape(self.buffer_size, self.n_envs, self.num_costs).astype(np.float32)
        self.cost_advantages, self.cost_returns = (
            x.astype(np.float32) for x in gae(self.costs, self.cost_values, self.episode_starts,
                                              last_cost_values, dones, self.cost_gamma, self.cost_gae_lambda))

    def _get_samples(self, batch_inds: np.ndarray, env: Any = None) -> RolloutBufferSamples:
        samples = super()._get_samples(batch_inds, env)
        if self.joint_targets is None:
            return samples
        values, returns = self.joint_targets
        return samples._replace(old_values=self.to_torch(values[batch_inds]).flatten(),
                                returns=self.to_torch(returns[batch_inds]).flatten())

    def set_joint_targets(self) -> None:
        """Make the samples carry ``[V, V_c1..V_ck]`` and ``[R, C_1..C_k]`` per row (row
        order of the flattened buffer), for a shared cost critic's training; built once
        per rollout, so that a minibatch is one gather."""
        flat = self.swap_and_flatten
        self.joint_targets = (np.concatenate([flat(self.values), flat(self.cost_values)], axis=1),
                              np.concatenate([flat(self.returns), flat(self.cost_returns)], axis=1))

    def flat_observations(self) -> np.ndarray:
        """The observations, one row per sample, in the order of the flattened cost arrays
        (SB3 flattens them itself once training has started)."""
        return self.observations if self.generator_ready else self.swap_and_flatten(self.observations)


class PPOLagrangian(PPO):
    """PPO with per-rule costs and Lagrange multipliers (see the module docstring).

    ``rules``: the :class:`ltlmon.Rule` objects (limits d_k come from
    them); by default read from the environments' cost wrapper.
    ``cost_critic``: ``"shared"`` or ``"separate"`` (module docstring).
    ``lambda_lr`` (a float, or one per rule as a list or ``{rule: lr}``),
    ``lambda_init``, ``lambda_max``, ``lambda_method`` ("gradient" or "pid")
    and ``pid_gains`` configure the multipliers.
    ``counterfactual_costs``: train the cost critic also on every step replayed from
    the monitor states the env was not in (:mod:`ltlmon_rl.algos.counterfactual`);
    needs ``cost_critic="separate"``, the automaton state in the observation and the
    monitors' own (not memoryless) costs from a :class:`ltlmon_rl.VecLTLCostWrapper`.
    ``automaton_features``: how the policy's network reads the monitor states,
    ``"onehot"`` (appended inputs), ``"embed"`` or ``"film"``
    (:mod:`ltlmon_rl.algos.features`; the last two need the automaton state in the
    observation).
    """

    policy_aliases = {"MlpPolicy": CostAwarePolicy}

    def __init__(self, policy: Any, env: Any, *, rules: Any = None, lagrangian: bool = True,
                 lambda_lr: Any = DEFAULT_LAMBDA_LR, lambda_init: Any = 0.0, lambda_max: float = 100.0,
                 lambda_method: str = "gradient", pid_gains: tuple[float, float, float] = (0.1, 0.01, 0.01),
                 cost_gamma: float | None = None, cost_gae_lambda: float | None = None,
                 normalize_advantage: bool = False, cost_critic: str = "shared",
                 counterfactual_costs: bool = False, automaton_features: str = "onehot",
                 _init_setup_model: bool = True, **kwargs):
        if counterfactual_costs and cost_critic != "separate":
            raise ValueError("counterfactual_costs trains the cost critic on extra rows: it needs "
                             "cost_critic='separate'")
        self.lagrangian = lagrangian
        self.counterfactual_costs = counterfactual_costs
        self.automaton_features = automaton_features
        self.lambda_config = dict(method=lambda_method, lr=lambda_lr, init=lambda_init, lambda_max=lambda_max,
                                  pid_gains=tuple(pid_gains))
        self.rules = tuple(rules) if rules is not None else None
        if env is not None and self.rules is None:
            self.rules = rules_of_env(env)
        if env is not None:
            _check_observation_space(env.observation_space)
        if self.rules is not None:
            self.lagrange = make_lagrange([r.limit for r in self.rules], self.rule_names, **self.lambda_config)
            policy_kwargs = dict(kwargs.pop("policy_kwargs", None) or {})
            policy_kwargs.setdefault("num_costs", len(self.rules))
            if policy_kwargs.setdefault("cost_critic", cost_critic) != cost_critic:
                raise ValueError("cost_critic given twice, as an argument and in policy_kwargs, "
                                 "with different values")
            if env is not None and automaton_features != "onehot":
                layout = observed_layout(env)
                policy_kwargs.update(extractor_kwargs(automaton_features, layout.env_size, layout.sizes))
            kwargs["policy_kwargs"] = policy_kwargs
            gamma = kwargs.get("gamma", 0.99)
            lam = kwargs.get("gae_lambda", 0.95)
            kwargs["rollout_buffer_class"] = CostRolloutBuffer
            kwargs["rollout_buffer_kwargs"] = dict(
                num_costs=len(self.rules), cost_gamma=gamma if cost_gamma is None else cost_gamma,
                cost_gae_lambda=lam if cost_gae_lambda is None else cost_gae_lambda)
        super().__init__(policy, env, normalize_advantage=normalize_advantage, _init_setup_model=False, **kwargs)
        if _init_setup_model:
            self._setup_model()

    @property
    def rule_names(self) -> tuple[str, ...]:
        """The rules' names, in the order of costs and multipliers."""
        return tuple(r.name for r in self.rules)

    # -- setup -----------------------------------------------------------------------------
    def _setup_model(self) -> None:
        super()._setup_model()
        self._rollout_episodes: list[tuple[np.ndarray, np.ndarray]] = []
        self._cost_wrapper = None
        self._counterfactual: CounterfactualRows | None = None

    def _setup_learn(self, *args, **kwargs):
        # the VecEnv's cost wrapper, if there is one, gives each step's costs as one array
        self._cost_wrapper = cost_wrapper_of(self.env)
        if self.counterfactual_costs:
            self._check_counterfactual()
        return super()._setup_learn(*args, **kwargs)

    def _check_counterfactual(self) -> None:
        wrapper = self._cost_wrapper
        if wrapper is None or not wrapper.observe_automaton or wrapper.memoryless:
            raise ValueError("counterfactual_costs replays the monitors from other states: it needs a "
                             "VecLTLCostWrapper with observe_automaton=True and the monitors' own costs "
                             "(not memoryless)")

    def state_layout(self) -> StateLayout:
        """Where the cost wrapper's one-hot monitor states sit in the observation."""
        return observed_layout(self.env)

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts, others = super()._get_torch_save_params()
        if self.policy.cost_critic == "separate":
            state_dicts = state_dicts + ["policy.cost_optimizer"]
        return state_dicts, others

    def save(self, path: Any, exclude: Any = None, include: Any = None) -> None:
        """SB3's save, plus a plain-JSON ``ltlmon.json`` member (step count, rules,
        multipliers) that lets :func:`ltlmon_rl.runs.model_io.load_model` load the model
        without unpickling anything."""
        super().save(path, exclude, include)
        if isinstance(path, (str, Path)):
            target = Path(path)
            write_state(self, target if target.suffix == ".zip" else Path(f"{target}.zip"))

    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + ["_rollout_episodes", "_cost_wrapper", "_counterfactual",
                                                   "_warned_cap"]

    # -- collecting costs ------------------------------------------------------------------
    def _cost_values(self, obs: np.ndarray, batch: int = 8192) -> np.ndarray:
        with th.no_grad():
            return np.concatenate([self.policy.predict_costs(obs_as_tensor(obs[i:i + batch], self.device)).cpu().numpy()
                                   for i in range(0, len(obs), batch)])

    def _update_info_buffer(self, infos: list[dict[str, Any]], dones: np.ndarray | None = None) -> None:
        # SB3's collect_rollouts calls this right after env.step and before the buffer's
        # add: the place to read this step's costs.
        super()._update_info_buffer(infos, dones)
        if dones is None or not isinstance(self.rollout_buffer, CostRolloutBuffer):
            return
        if self._cost_wrapper is not None:  # the VecEnv's monitors: one array, no per-env infos
            costs = self._cost_wrapper.last_costs
        else:
            try:
                costs = np.stack([info["cost_vector"] for info in infos])
            except KeyError:
                raise KeyError("PPOLagrangian needs info['cost_vector'] from every step: wrap the environments "
                               "in ltlmon_rl.LTLCostWrapper or ltlmon_rl.VecLTLCostWrapper") from None
        # No bootstrap at a time-limit truncation, unlike SB3's rewards: the constraint J_k is
        # the cost of the episode as it ended, and a rule with at_end="charge" is charged on
        # that very step; a bootstrapped value would count that charge again.
        for i in np.flatnonzero(dones):
            episode = infos[i]["ltl_episode"]
            self._rollout_episodes.append((episode["costs"], episode["violated"]))
        self.rollout_buffer.record_costs(costs)
        if self.counterfactual_costs:
            self.rollout_buffer.record_letters(self._cost_wrapper.last_letters)

    def collect_rollouts(self, env, callback, rollout_buffer, n_rollout_steps: int) -> bool:
        """SB3's rollout collection, then the cost values (one batched pass) and the cost GAE."""
        if not super().collect_rollouts(env, callback, rollout_buffer, n_rollout_steps):
            return False
        if isinstance(rollout_buffer, CostRolloutBuffer):
            buf = rollout_buffer
            flat = buf.observations.reshape(buf.buffer_size * buf.n_envs, *buf.obs_shape)
            buf.compute_cost_returns(self._cost_values(flat), self._cost_values(self._last_obs),
                                     self._last_episode_starts)
            if self.counterfactual_costs:
                self._counterfactual = self._replay_rollout(buf)
            self._dual_update()
        return True

    def _replay_rollout(self, buf: CostRolloutBuffer) -> CounterfactualRows:
        """The rollout's transitions replayed from the other monitor states (flattened in
        time-major order; the last step's successor is the observation after the rollout)."""
        obs = buf.observations.reshape(buf.buffer_size, buf.n_envs, -1)
        next_obs = np.concatenate([obs[1:], np.asarray(self._last_obs, dtype=obs.dtype)[None]], axis=0)
        done = np.concatenate([buf.episode_starts[1:], np.asarray(self._last_episode_starts)[None]],
                              axis=0).astype(bool)
        n = buf.buffer_size * buf.n_envs
        return counterfactual_rows(self._cost_wrapper.model, self.state_layout(), obs.reshape(n, -1),
                                   next_obs.reshape(n, -1), buf.letters.reshape(n), done.reshape(n))

    def _dual_update(self) -> None:
        """The multipliers' step on the episodes that ended in this rollout, and their logs
        (here rather than in train(): SB3 writes its logs between collecting and training)."""
        episodes, self._rollout_episodes = self._rollout_episodes, []
        dual_step(self, episodes)

    @property
    def multipliers(self) -> np.ndarray:
        """The multipliers that weigh the cost advantages: the dual variables, or zeros for
        plain PPO whatever ``lambda_init`` says."""
        return self.lagrange.values if self.lagrangian else np.zeros(len(self.rules))

    # -- training ----------------------------------------------------------------------------
    def train(self) -> None:
        buf = self.rollout_buffer
        # Every method, ppo included (its multipliers stay 0), goes through this one
        # advantage processing, so the baselines differ only in what the paper names.
        buf.advantages = mixed_advantage(buf.advantages, buf.cost_advantages, self.multipliers).astype(np.float32)
        if self.policy.cost_critic == "separate":
            super().train()
            self._train_cost_critic()
            return
        buf.set_joint_targets()
        self.policy.joint_values = True
        vf_coef, self.vf_coef = self.vf_coef, self.vf_coef * (1 + len(self.rules))
        try:
            super().train()
        finally:
            buf.joint_targets, self.policy.joint_values, self.vf_coef = None, False, vf_coef

    def cost_value_error(self) -> float:
        """Mean squared error of the cost critic on the rollout in the buffer, against
        that rollout's cost returns (a diagnostic; the shared critic's fit is part of
        ``train/value_loss``)."""
        buf = self.rollout_buffer
        fit = self._cost_values(buf.flat_observations()) - buf.swap_and_flatten(buf.cost_returns)
        return float(np.mean(fit ** 2))

    def _train_cost_critic(self) -> None:
        buf = self.rollout_buffer
        obs = buf.flat_observations()
        returns = buf.swap_and_flatten(buf.cost_returns)
        mask = np.ones_like(returns)         # which columns a row teaches: all, for a real row
        if self._counterfactual is not None and len(self._counterfactual):
            obs, returns, mask = self._with_counterfactual_rows(obs, returns, mask)
        n = returns.shape[0]
        losses = []
        for _ in range(self.n_epochs):
            order = np.random.permutation(n)
            for start in range(0, n, self.batch_size):
                idx = order[start:start + self.batch_size]
                predicted = self.policy.predict_costs(obs_as_tensor(obs[idx], self.device))
                weights = th.as_tensor(mask[idx], device=self.device)
                error = (predicted - th.as_tensor(returns[idx], device=self.device)) ** 2
                loss = (error * weights).sum() / weights.sum()
                self.policy.cost_optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(self.policy.cost_net.parameters(), self.max_grad_norm)
                self.policy.cost_optimizer.step()
                losses.append(loss.item())
        self.logger.record("train/cost_value_loss", float(np.mean(losses)))

    def _with_counterfactual_rows(self, obs: np.ndarray, returns: np.ndarray,
                                  mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The real rows plus the rollout's counterfactual ones, whose one-step targets
        bootstrap from the critic as it was before this training pass (fixed for it)."""
        rows, self._counterfactual = self._counterfactual, None
        k = len(self.rules)
        bootstrap = self._cost_values(rows.next_obs)[np.arange(len(rows)), rows.rule]
        target = rows.cost + self.rollout_buffer.cost_gamma * rows.not_done * bootstrap
        cf_returns = np.zeros((len(rows), k), dtype=np.float32)
        cf_mask = np.zeros((len(rows), k), dtype=np.float32)
        cf_returns[np.arange(len(rows)), rows.rule] = target
        cf_mask[np.arange(len(rows)), rows.rule] = 1.0
        self.logger.record("train/counterfactual_rows", len(rows))
        return (np.concatenate([obs, rows.obs.astype(obs.dtype)]), np.concatenate([returns, cf_returns]),
                np.concatenate([mask, cf_mask]))


def _check_observation_space(space: spaces.Space) -> None:
    # Dict observations would need SB3's MultiInputPolicy and a Dict-aware cost critic
    if not isinstance(space, spaces.Box):
        raise ValueError(f"PPOLagrangian trains an MLP on Box observations, not {space}; wrap the "
                         "environment in gymnasium.wrappers.FlattenObservation first")
