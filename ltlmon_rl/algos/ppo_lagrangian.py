"""PPO-Lagrangian with one multiplier and one cost critic per rule, on stable-baselines3.

Everything PPO does stays SB3's: rollout collection, the reward buffer and
its GAE, the clipped policy loss, logging, callbacks, saving.  What is added:

* :class:`CostAwarePolicy`: SB3's actor-critic plus a cost critic with one
  output per rule, in one of two forms (``cost_critic``):

  - ``"separate"`` (default): its own MLP on the flattened observation and its
    own optimiser, trained after PPO's epochs with the same epoch and
    minibatch schedule, so cost regression cannot disturb the reward critic;
  - ``"shared"``: one linear head per rule on the reward critic's last hidden
    layer, trained inside SB3's value loss (targets ``[R, C_1..C_k]``, the
    loss averaged over the 1 + k columns, so the reward column weighs
    ``vf_coef / (1 + k)`` and the logged ``train/value_loss`` mixes both): no
    second training pass, which was most of PPO-LTL's time overhead over PPO
    (``benchmarks/training_overhead.py``);
* :class:`CostRolloutBuffer`: per-rule costs from ``info["costs"]`` (written
  by :class:`ltlmon_rl.LTLCostWrapper`), their values, and per-rule GAE;
  at a time-limit truncation the cost is bootstrapped with the cost value of
  the terminal observation, exactly as SB3 does for rewards;
* after each rollout, the episode costs J_k of the episodes that ended in it
  drive the multipliers (:class:`ltlmon_rl.algos.lagrange.LagrangeMultipliers`,
  projected ascent or PID), then PPO trains on the mixed advantage
  ``(A_r - sum_k lambda_k A_c^k) / (1 + sum_k lambda_k)`` with each stream
  standardised over the rollout first (so SB3's per-minibatch advantage
  normalisation is off by default), then the cost critic regresses on the
  cost returns.

With ``lagrangian=False`` the multipliers stay 0: plain PPO that still
measures and logs the costs (the "ppo" baseline).
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.policies import ActorCriticPolicy, BasePolicy
from stable_baselines3.common.type_aliases import RolloutBufferSamples
from stable_baselines3.common.preprocessing import preprocess_obs
from stable_baselines3.common.utils import obs_as_tensor
from torch import nn

from .lagrange import LagrangeMultipliers, gae, mixed_advantage

COST_CRITICS = ("separate", "shared")


class CostAwarePolicy(ActorCriticPolicy):
    """Actor-critic policy with an extra cost critic (one output per rule).

    ``cost_critic``: ``"separate"`` (own MLP of ``cost_net_arch`` and own
    optimiser) or ``"shared"`` (a head on the reward critic's hidden layer,
    trained with it; see the module docstring).
    """

    def __init__(self, *args, num_costs: int = 1, cost_critic: str = "separate",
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
        if self.cost_critic == "shared":
            self.cost_head = nn.Linear(self.mlp_extractor.latent_dim_vf, self.num_costs).to(self.device)
            if self.ortho_init:  # as SB3 initialises value_net
                self.init_weights(self.cost_head, gain=1)
            # rebuilt so that the one optimiser also moves the head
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

    def predict_costs(self, obs: th.Tensor) -> th.Tensor:
        """Cost values, shape (batch, num_costs)."""
        if self.cost_critic == "shared":
            features = BasePolicy.extract_features(self, obs, self.vf_features_extractor)
            return self.cost_head(self.mlp_extractor.forward_critic(features))
        flat = preprocess_obs(obs, self.observation_space, normalize_images=self.normalize_images)
        if isinstance(flat, dict):
            flat = th.cat([v.flatten(start_dim=1) for v in flat.values()], dim=1)
        return self.cost_net(flat.flatten(start_dim=1).float())

    def evaluate_actions(self, obs: th.Tensor,
                         actions: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor | None]:
        """SB3's ``evaluate_actions``; while ``joint_values`` is set (inside PPO's
        training of a shared cost critic) the values are ``[V, V_c1..V_ck]`` per row."""
        if not self.joint_values:
            return super().evaluate_actions(obs, actions)
        features = self.extract_features(obs)
        if self.share_features_extractor:
            latent_pi, latent_vf = self.mlp_extractor(features)
        else:
            latent_pi = self.mlp_extractor.forward_actor(features[0])
            latent_vf = self.mlp_extractor.forward_critic(features[1])
        distribution = self._get_action_dist_from_latent(latent_pi)
        values = th.cat([self.value_net(latent_vf), self.cost_head(latent_vf)], dim=1)
        return values, distribution.log_prob(actions), distribution.entropy()


class CostRolloutBuffer(RolloutBuffer):
    """SB3's rollout buffer plus per-rule costs, cost values, cost advantages and returns."""

    def __init__(self, *args, num_costs: int = 1, cost_gamma: float = 0.99, cost_gae_lambda: float = 0.95,
                 **kwargs):
        self.num_costs = num_costs
        self.cost_gamma = cost_gamma
        self.cost_gae_lambda = cost_gae_lambda
        self.pending: np.ndarray | None = None  # this step's costs, (n_envs, num_costs)
        # callables set by PPOLagrangian: cost values of a batch of observations, and of the
        # observations after the rollout's last step
        self.cost_values_of = None
        self.last_cost_values = None
        # (cost values, cost returns) flattened like the observations, while a shared cost
        # critic trains: the samples then carry [V, V_c] and [R, C] per row
        self.joint_targets: tuple[np.ndarray, np.ndarray] | None = None
        super().__init__(*args, **kwargs)

    def reset(self) -> None:
        shape = (self.buffer_size, self.n_envs, self.num_costs)
        self.costs = np.zeros(shape, dtype=np.float32)
        self.cost_values = np.zeros(shape, dtype=np.float32)
        self.cost_advantages = np.zeros(shape, dtype=np.float32)
        self.cost_returns = np.zeros(shape, dtype=np.float32)
        super().reset()

    def add(self, *args, **kwargs) -> None:
        if self.pending is None:
            raise RuntimeError("CostRolloutBuffer.add needs the step's costs; use it through PPOLagrangian")
        self.costs[self.pos] = self.pending
        self.pending = None
        super().add(*args, **kwargs)

    def _get_samples(self, batch_inds: np.ndarray, env: Any = None) -> RolloutBufferSamples:
        samples = super()._get_samples(batch_inds, env)
        if self.joint_targets is None:
            return samples
        cost_values, cost_returns = (self.to_torch(x[batch_inds]) for x in self.joint_targets)
        def joint(reward_column: th.Tensor, cost_columns: th.Tensor) -> th.Tensor:
            return th.cat([reward_column[:, None], cost_columns], dim=1).flatten()

        return samples._replace(old_values=joint(samples.old_values, cost_values),
                                returns=joint(samples.returns, cost_returns))

    def flat_observations(self) -> np.ndarray:
        """The observations, one row per sample, in the order of the flattened cost arrays
        (SB3 flattens them itself once training has started)."""
        return self.observations if self.generator_ready else self.swap_and_flatten(self.observations)

    def compute_returns_and_advantage(self, last_values: th.Tensor, dones: np.ndarray) -> None:
        super().compute_returns_and_advantage(last_values, dones)
        # One batched pass of the cost critic over the rollout instead of one call per
        # step: a per-step forward pass cost several percent of PPO's step time.
        flat = self.observations.reshape(self.buffer_size * self.n_envs, *self.obs_shape)
        self.cost_values = self.cost_values_of(flat).reshape(self.buffer_size, self.n_envs, self.num_costs)
        last = self.last_cost_values()
        self.cost_advantages, self.cost_returns = (
            x.astype(np.float32) for x in gae(self.costs, self.cost_values, self.episode_starts, last,
                                              dones, self.cost_gamma, self.cost_gae_lambda))


class PPOLagrangian(PPO):
    """PPO with per-rule costs and Lagrange multipliers (see the module docstring).

    ``rules``: the :class:`ltlmon.costs.Rule` objects (limits d_k come from
    them); by default read from the environments (``LTLCostWrapper.rules``).
    ``cost_critic``: ``"separate"`` or ``"shared"`` (module docstring).
    ``lambda_lr``, ``lambda_init``, ``lambda_max``, ``lambda_method``
    ("gradient" or "pid") and ``pid_gains`` configure the multipliers.
    """

    policy_aliases = {"MlpPolicy": CostAwarePolicy}

    def __init__(self, policy: Any, env: Any, *, rules: Any = None, lagrangian: bool = True,
                 lambda_lr: float = 0.05, lambda_init: float = 0.0, lambda_max: float = 100.0,
                 lambda_method: str = "gradient", pid_gains: tuple[float, float, float] = (0.1, 0.01, 0.01),
                 cost_gamma: float | None = None, cost_gae_lambda: float | None = None,
                 normalize_advantage: bool = False, cost_window: int = 20, cost_critic: str = "separate",
                 _init_setup_model: bool = True,
                 **kwargs):
        self.lagrangian = lagrangian
        self.lambda_config = dict(lr=lambda_lr, init=lambda_init, lambda_max=lambda_max, method=lambda_method,
                                  kp=pid_gains[0], ki=pid_gains[1], kd=pid_gains[2])
        self._cost_gamma_arg, self._cost_lambda_arg = cost_gamma, cost_gae_lambda
        self.cost_window = cost_window
        self.rules = tuple(rules) if rules is not None else None
        if env is not None and self.rules is None:
            self.rules = _rules_from_env(env)
        if self.rules is not None:
            self.lagrange = LagrangeMultipliers([r.limit for r in self.rules], **self.lambda_config)
            policy_kwargs = dict(kwargs.pop("policy_kwargs", None) or {})
            policy_kwargs.setdefault("num_costs", len(self.rules))
            if policy_kwargs.setdefault("cost_critic", cost_critic) != cost_critic:
                raise ValueError("cost_critic given twice, as an argument and in policy_kwargs, "
                                 "with different values")
            kwargs["policy_kwargs"] = policy_kwargs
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
        k = len(self.rules)
        self.rollout_buffer = CostRolloutBuffer(
            self.n_steps, self.observation_space, self.action_space, device=self.device, gamma=self.gamma,
            gae_lambda=self.gae_lambda, n_envs=self.n_envs, num_costs=k,
            cost_gamma=self.gamma if self._cost_gamma_arg is None else self._cost_gamma_arg,
            cost_gae_lambda=self.gae_lambda if self._cost_lambda_arg is None else self._cost_lambda_arg)
        self.rollout_buffer.cost_values_of = self._cost_values
        self.rollout_buffer.last_cost_values = lambda: self._cost_values(self._last_obs)
        self._episode_cost = np.zeros((self.n_envs, k))
        self._episode_violations = np.zeros((self.n_envs, k))
        self._rollout_episodes: list[tuple[np.ndarray, np.ndarray]] = []
        self.cost_history: deque = deque(maxlen=self.cost_window)

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts, others = super()._get_torch_save_params()
        if self.policy.cost_critic == "separate":
            state_dicts = state_dicts + ["policy.cost_optimizer"]
        return state_dicts, others

    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + ["_rollout_episodes"]

    # -- collecting costs ------------------------------------------------------------------
    def _cost_values(self, obs, batch: int = 8192) -> np.ndarray:
        with th.no_grad():
            return np.concatenate([self.policy.predict_costs(obs_as_tensor(obs[i:i + batch], self.device)).cpu().numpy()
                                   for i in range(0, len(obs), batch)])

    def _update_info_buffer(self, infos: list[dict[str, Any]], dones: np.ndarray | None = None) -> None:
        # Called by SB3's collect_rollouts right after env.step and before the
        # buffer's add: the place to read this step's costs.
        super()._update_info_buffer(infos, dones)
        if dones is None or not isinstance(self.rollout_buffer, CostRolloutBuffer):
            return
        k = len(self.rule_names)
        costs = np.zeros((len(infos), k), dtype=np.float32)
        for i, info in enumerate(infos):
            step_costs = info.get("costs")
            if step_costs is None:
                raise KeyError("PPOLagrangian needs info['costs'] from every step: wrap the environments "
                               "in ltlmon_rl.LTLCostWrapper")
            costs[i] = [step_costs[name] for name in self.rule_names]
            for name in info.get("violations", ()):
                self._episode_violations[i, self.rule_names.index(name)] += 1
        self._episode_cost += costs
        for i, done in enumerate(dones):
            if not done:
                continue
            self._rollout_episodes.append((self._episode_cost[i].copy(), self._episode_violations[i] > 0))
            self._episode_cost[i] = 0.0
            self._episode_violations[i] = 0.0
            terminal = infos[i].get("terminal_observation")
            if terminal is not None and infos[i].get("TimeLimit.truncated", False):
                with th.no_grad():
                    value = self.policy.predict_costs(self.policy.obs_to_tensor(terminal)[0])[0]
                costs[i] += self.rollout_buffer.cost_gamma * value.cpu().numpy()
        self.rollout_buffer.pending = costs

    # -- training ----------------------------------------------------------------------------
    def train(self) -> None:
        episodes = self._rollout_episodes
        self._rollout_episodes = []
        if episodes:
            episode_costs = np.mean([c for c, _ in episodes], axis=0)
            violation_rate = np.mean([v for _, v in episodes], axis=0)
            self.cost_history.append(episode_costs)
            if self.lagrangian:
                self.lagrange.update(episode_costs)
            for k, name in enumerate(self.rule_names):
                self.logger.record(f"cost/{name}/episode_cost", float(episode_costs[k]))
                self.logger.record(f"cost/{name}/violation_rate", float(violation_rate[k]))
            self.logger.record("cost/episode_cost_total", float(episode_costs.sum()))
        for k, name in enumerate(self.rule_names):
            self.logger.record(f"lagrange/{name}", float(self.lagrange.values[k]))
        buf = self.rollout_buffer
        if self.lagrangian:
            buf.advantages = mixed_advantage(buf.advantages, buf.cost_advantages, self.lagrange.values
                                             ).astype(np.float32)
        if self.policy.cost_critic == "separate":
            super().train()
            self._train_cost_critic()
            return
        buf.joint_targets = (buf.swap_and_flatten(buf.cost_values), buf.swap_and_flatten(buf.cost_returns))
        self.policy.joint_values = True
        try:
            super().train()
        finally:
            buf.joint_targets, self.policy.joint_values = None, False
        # what the separate critic logs as its training loss: here the fit after training
        self.logger.record("train/cost_value_loss", self.cost_value_error())

    def cost_value_error(self) -> float:
        """Mean squared error of the cost critic on the rollout in the buffer, against
        that rollout's cost returns."""
        buf = self.rollout_buffer
        fit = self._cost_values(buf.flat_observations()) - buf.swap_and_flatten(buf.cost_returns)
        return float(np.mean(fit ** 2))

    def _train_cost_critic(self) -> None:
        buf = self.rollout_buffer
        obs = buf.flat_observations()
        returns = buf.swap_and_flatten(buf.cost_returns)
        n = returns.shape[0]
        losses = []
        for _ in range(self.n_epochs):
            order = np.random.permutation(n)
            for start in range(0, n, self.batch_size):
                idx = order[start:start + self.batch_size]
                predicted = self.policy.predict_costs(obs_as_tensor(obs[idx], self.device))
                loss = nn.functional.mse_loss(predicted, th.as_tensor(returns[idx], device=self.device))
                self.policy.cost_optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(self.policy.cost_net.parameters(), self.max_grad_norm)
                self.policy.cost_optimizer.step()
                losses.append(loss.item())
        self.logger.record("train/cost_value_loss", float(np.mean(losses)))


def _rules_from_env(env: Any):
    """The rules of the LTLCostWrapper inside ``env`` (a VecEnv or a gymnasium env)."""
    try:
        if hasattr(env, "get_attr"):
            return tuple(env.get_attr("rules")[0])
        return tuple(env.get_wrapper_attr("rules"))
    except AttributeError:
        raise ValueError("PPOLagrangian needs environments wrapped in ltlmon_rl.LTLCostWrapper, or rules=...") from None
