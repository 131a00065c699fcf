"""SAC-Lagrangian with one multiplier and one cost critic per rule, on stable-baselines3, and its
counterfactual replay buffer.

SB3's SAC does everything it does (collection, replay, the twin reward critics, the
entropy temperature, target networks, saving).  What is added, the way
:class:`~ltlmon_rl.algos.PPOLagrangian` adds it to PPO:

* a cost critic ``Q_c(s, a)`` with one output per rule and its target network,
  trained on ``c + gamma_c * (1 - ended) * Q_c'(s', a')`` with ``a'`` from the
  current actor (no entropy term; no bootstrap at any episode end, time limits
  included: the constraint is on the cost of the episode as it ended, as for
  PPO-Lagrangian);
* the actor minimises ``(alpha log pi - min Q_r + sum_k lambda_k Q_c^k) / (1 + sum_k
  lambda_k)``: the reward critics and the priced cost critics pull on the action
  through their gradients, which is where an accurate cost critic pays;
* the multipliers (:mod:`ltlmon_rl.algos.lagrange`, the same classes) step every
  ``dual_every`` environment steps on the episode costs of the episodes that
  ended since the last step, from the end of the warm-up on (``learning_starts``
  steps of random actions, which say nothing about the policy);
* :class:`CostReplayBuffer` keeps each transition's per-rule costs and its
  letter, and with ``counterfactual_costs`` relabels a fraction of every sampled
  batch: a random monitor state per rule replaces the one the env was in, and the
  costs and next states come from the monitors
  (:meth:`ltlmon.VectorCostModel.step_from`).  Off-policy, this is sound: the
  environment's transition does not depend on the monitor state, and the
  critics' targets take the next action from the current actor in the relabelled
  next state (Toro Icarte et al., JAIR 2022, CRM; Voloshin et al., ICML 2023).

Plain SAC (``lagrangian=False``) goes through exactly this code path with the
multipliers at 0, measuring the costs and training the cost critic.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import SAC
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.utils import polyak_update
from stable_baselines3.common.vec_env import unwrap_vec_normalize
from torch import nn
from torch.nn import functional as F

from .dual import dual_step
from .lagrange import DEFAULT_LAMBDA_LR, make_lagrange
from .env_chain import StateLayout, cost_wrapper_of, observed_layout, rules_of_env
from .state import write_state


class CostReplaySamples(NamedTuple):
    """A replay batch with the per-rule costs and the true episode ends (``ended``: also at
    a time limit, where ``dones`` is 0 so that the reward is bootstrapped)."""

    observations: th.Tensor
    actions: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    rewards: th.Tensor
    costs: th.Tensor
    ended: th.Tensor


class CostReplayBuffer(ReplayBuffer):
    """SB3's replay buffer plus per-rule costs, letters and episode ends, and counterfactual
    relabelling of sampled batches (see the module docstring).  The algorithm calls
    :meth:`stage` with a step's costs before SB3's ``add`` of that step, and
    :meth:`enable_counterfactual` once the cost model and observation layout are known."""

    def __init__(self, *args, num_costs: int = 1, **kwargs):
        self.num_costs = num_costs
        super().__init__(*args, **kwargs)
        if self.optimize_memory_usage:
            raise ValueError("CostReplayBuffer keeps next observations apart: optimize_memory_usage=False")
        self.costs = np.zeros((self.buffer_size, self.n_envs, num_costs), dtype=np.float32)
        self.letters = np.zeros((self.buffer_size, self.n_envs), dtype=np.int64)
        self.ended = np.zeros((self.buffer_size, self.n_envs), dtype=bool)
        self._staged: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._model = None
        self._layout: StateLayout | None = None
        self.fraction = 0.0
        self._rng = np.random.default_rng(0)

    def enable_counterfactual(self, model: Any, layout: StateLayout, fraction: float, seed: int | None) -> None:
        """Relabel ``fraction`` of every batch from random monitor states of ``model``."""
        self._model, self._layout, self.fraction = model, layout, float(fraction)
        self._rng = np.random.default_rng(seed)

    def stage(self, costs: np.ndarray, letters: np.ndarray, ended: np.ndarray) -> None:
        """The costs ``(n_envs, num_costs)``, letters and episode ends of the step that the
        next :meth:`add` stores."""
        self._staged = (costs, letters, ended)

    def add(self, *args, **kwargs) -> None:
        if self._staged is None:
            raise RuntimeError("CostReplayBuffer.add without the step's costs: SACLagrangian stages them")
        self.costs[self.pos], self.letters[self.pos], self.ended[self.pos] = self._staged
        self._staged = None
        super().add(*args, **kwargs)

    def sample(self, batch_size: int, env: Any = None) -> CostReplaySamples:
        upper = self.buffer_size if self.full else self.pos
        rows = np.random.randint(0, upper, size=batch_size)
        envs = np.random.randint(0, self.n_envs, size=batch_size)
        obs = self.observations[rows, envs].reshape(batch_size, -1).astype(np.float32)
        next_obs = self.next_observations[rows, envs].reshape(batch_size, -1).astype(np.float32)
        costs = self.costs[rows, envs].copy()
        ended = self.ended[rows, envs]
        if self.fraction > 0 and self._model is not None:
            self._relabel(obs, next_obs, costs, self.letters[rows, envs], ended)
        dones = self.dones[rows, envs] * (1 - self.timeouts[rows, envs])
        tensors = (obs, self.actions[rows, envs].reshape(batch_size, -1), next_obs,
                   dones.reshape(-1, 1), self.rewards[rows, envs].reshape(-1, 1), costs,
                   ended.reshape(-1, 1).astype(np.float32))
        return CostReplaySamples(*(self.to_torch(np.asarray(x, dtype=np.float32)) for x in tensors))

    def _relabel(self, obs: np.ndarray, next_obs: np.ndarray, costs: np.ndarray, letters: np.ndarray,
                 ended: np.ndarray) -> None:
        """In place: a random ``fraction`` of the rows start from random monitor states."""
        chosen = np.flatnonzero(self._rng.random(len(obs)) < self.fraction)
        if not len(chosen):
            return
        layout = self._layout
        states = np.stack([self._rng.integers(0, n, len(chosen)) for n in layout.sizes], axis=1)
        new_costs, nxt = self._model.step_from(states, letters[chosen], ended=ended[chosen])
        for k in range(len(layout.sizes)):
            obs[chosen] = layout.with_state(obs[chosen], k, states[:, k])
            next_obs[chosen] = layout.with_state(next_obs[chosen], k, nxt[:, k])
        costs[chosen] = new_costs


class CostQNetwork(nn.Module):
    """``Q_c(s, a)``, one output per rule: an MLP on the flat observation and the action."""

    def __init__(self, obs_size: int, action_size: int, num_costs: int, net_arch: tuple[int, ...]):
        super().__init__()
        layers: list[nn.Module] = []
        size = obs_size + action_size
        for width in net_arch:
            layers += [nn.Linear(size, width), nn.ReLU()]
            size = width
        layers.append(nn.Linear(size, num_costs))
        self.net = nn.Sequential(*layers)

    def forward(self, obs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        return self.net(th.cat([obs.flatten(start_dim=1).float(), actions], dim=1))


class SACLagrangian(SAC):
    """SAC with per-rule costs and Lagrange multipliers (see the module docstring).

    ``rules``, ``lambda_lr``, ``lambda_init``, ``lambda_max``, ``lambda_method`` and
    ``pid_gains`` mean what they mean for :class:`~ltlmon_rl.algos.PPOLagrangian`.
    ``cost_gamma``: the cost critic's discount (default: ``gamma``).
    ``cost_net_arch``: its hidden layers.  ``dual_every``: environment steps between
    two dual steps.  ``counterfactual_costs`` and ``counterfactual_fraction``: relabel
    that fraction of every batch from random monitor states (needs the automaton state
    in the observation and the monitors' own costs from a
    :class:`ltlmon_rl.VecLTLCostWrapper`).
    """

    def __init__(self, policy: Any, env: Any, *, rules: Any = None, lagrangian: bool = True,
                 lambda_lr: Any = DEFAULT_LAMBDA_LR, lambda_init: Any = 0.0, lambda_max: float = 100.0,
                 lambda_method: str = "gradient", pid_gains: tuple[float, float, float] = (0.1, 0.01, 0.01),
                 cost_gamma: float | None = None, cost_net_arch: tuple[int, ...] = (256, 256),
                 dual_every: int = 2048, counterfactual_costs: bool = False, counterfactual_fraction: float = 0.5,
                 _init_setup_model: bool = True, **kwargs):
        self.lagrangian = lagrangian
        self.counterfactual_costs = counterfactual_costs
        if not 0.0 <= counterfactual_fraction <= 1.0:
            raise ValueError("counterfactual_fraction must lie in [0, 1]")
        self.counterfactual_fraction = float(counterfactual_fraction)
        self.cost_net_arch = tuple(cost_net_arch)
        self.dual_every = int(dual_every)
        if rules is None and env is None:
            raise ValueError("SACLagrangian needs its rules, or an env whose cost wrapper has them")
        self.rules = tuple(rules) if rules is not None else rules_of_env(env)
        if env is not None and not isinstance(env.observation_space, spaces.Box):
            raise ValueError(f"SACLagrangian trains MLPs on Box observations, not {env.observation_space}")
        self.lambda_config = dict(method=lambda_method, lr=lambda_lr, init=lambda_init, lambda_max=lambda_max,
                                  pid_gains=tuple(pid_gains))
        self.lagrange = make_lagrange([r.limit for r in self.rules], self.rule_names, **self.lambda_config)
        self.cost_gamma = kwargs.get("gamma", 0.99) if cost_gamma is None else float(cost_gamma)
        kwargs["replay_buffer_class"] = CostReplayBuffer
        kwargs["replay_buffer_kwargs"] = dict(num_costs=len(self.rules))
        super().__init__(policy, env, _init_setup_model=False, **kwargs)
        if _init_setup_model:
            self._setup_model()

    @property
    def rule_names(self) -> tuple[str, ...]:
        """The rules' names, in the order of costs and multipliers."""
        return tuple(r.name for r in self.rules)

    @property
    def multipliers(self) -> np.ndarray:
        """The multipliers that price the cost critics (zeros for plain SAC)."""
        return self.lagrange.values if self.lagrangian else np.zeros(len(self.rules))

    # -- setup -----------------------------------------------------------------------------
    def _setup_model(self) -> None:
        super()._setup_model()
        obs_size = int(np.prod(self.observation_space.shape))
        act_size = int(np.prod(self.action_space.shape))
        self.cost_critic = CostQNetwork(obs_size, act_size, len(self.rules), self.cost_net_arch).to(self.device)
        self.cost_critic_target = CostQNetwork(obs_size, act_size, len(self.rules), self.cost_net_arch).to(self.device)
        self.cost_critic_target.load_state_dict(self.cost_critic.state_dict())
        self.cost_critic_target.requires_grad_(False)
        self.cost_optimizer = th.optim.Adam(self.cost_critic.parameters(), lr=self.lr_schedule(1))
        self._episodes: list[tuple[np.ndarray, np.ndarray]] = []
        self._steps_since_dual = 0
        self._cost_wrapper = None

    def _setup_learn(self, *args, **kwargs):
        self._cost_wrapper = cost_wrapper_of(self.env)
        if self._cost_wrapper is None:
            raise ValueError("SACLagrangian reads each step's costs from a VecLTLCostWrapper in the VecEnv chain")
        if unwrap_vec_normalize(self.env) is not None:
            # SB3 would store VecNormalize's raw observations (without the one-hot states appended
            # outside it) and this buffer does not normalise what it samples
            raise ValueError("SACLagrangian trains on raw observations: no VecNormalize (--normalize "
                             "observations=false --normalize reward=false, as the zones-sac preset)")
        if self.counterfactual_costs:
            wrapper = self._cost_wrapper
            if not wrapper.observe_automaton or wrapper.memoryless:
                raise ValueError("counterfactual_costs replays the monitors from other states: it needs "
                                 "observe_automaton=True and the monitors' own costs (not memoryless)")
            self.replay_buffer.enable_counterfactual(wrapper.model, observed_layout(self.env),
                                                     self.counterfactual_fraction, self.seed)
        return super()._setup_learn(*args, **kwargs)

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts, others = super()._get_torch_save_params()
        return state_dicts + ["cost_critic", "cost_critic_target", "cost_optimizer"], others

    def _excluded_save_params(self) -> list[str]:
        return super()._excluded_save_params() + ["_episodes", "_cost_wrapper", "_warned_cap", "cost_critic",
                                                  "cost_critic_target", "cost_optimizer"]

    def save(self, path: Any, exclude: Any = None, include: Any = None) -> None:
        """SB3's save plus the plain-JSON member the safe loader reads (as PPOLagrangian's)."""
        super().save(path, exclude, include)
        if isinstance(path, (str, Path)):
            target = Path(path)
            write_state(self, target if target.suffix == ".zip" else Path(f"{target}.zip"))

    # -- collecting costs ------------------------------------------------------------------
    def _store_transition(self, replay_buffer, buffer_action, new_obs, reward, dones, infos) -> None:
        wrapper = self._cost_wrapper
        replay_buffer.stage(np.asarray(wrapper.last_costs, dtype=np.float32), wrapper.last_letters,
                            np.asarray(dones, dtype=bool))
        # SB3 acts at random until learning_starts (its _sample_action; num_timesteps already
        # counts this step): those episodes say nothing about the policy, so the multipliers
        # neither step nor count steps on them (before, zones-sac's 5000 warm-up steps gave
        # two dual steps on a random policy's costs)
        if self.num_timesteps - len(dones) >= self.learning_starts:
            for i in np.flatnonzero(dones):
                episode = infos[i]["ltl_episode"]
                self._episodes.append((episode["costs"], episode["violated"]))
            self._steps_since_dual += len(dones)
            if self._steps_since_dual >= self.dual_every:
                self._dual_update()
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)

    def _dual_update(self) -> None:
        episodes, self._episodes = self._episodes, []
        self._steps_since_dual = 0
        dual_step(self, episodes)

    # -- training ----------------------------------------------------------------------------
    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        self.policy.set_training_mode(True)
        optimizers = [self.actor.optimizer, self.critic.optimizer, self.cost_optimizer]
        if self.ent_coef_optimizer is not None:
            optimizers.append(self.ent_coef_optimizer)
        self._update_learning_rate(optimizers)
        lambdas = th.as_tensor(self.multipliers, dtype=th.float32, device=self.device)
        losses: dict[str, list[float]] = {"actor": [], "critic": [], "cost_critic": [], "ent_coef": []}
        ent_coefs: list[float] = []
        for step in range(gradient_steps):
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            if self.use_sde:
                self.actor.reset_noise()
            actions_pi, log_prob = self.actor.action_log_prob(data.observations)
            log_prob = log_prob.reshape(-1, 1)
            ent_coef = self._entropy_step(log_prob, losses)
            ent_coefs.append(float(ent_coef.item()))
            with th.no_grad():
                next_actions, next_log_prob = self.actor.action_log_prob(data.next_observations)
                next_q = th.cat(self.critic_target(data.next_observations, next_actions), dim=1)
                next_q = th.min(next_q, dim=1, keepdim=True)[0] - ent_coef * next_log_prob.reshape(-1, 1)
                target_q = data.rewards + (1 - data.dones) * self.gamma * next_q
                next_c = self.cost_critic_target(data.next_observations, next_actions)
                target_c = data.costs + (1 - data.ended) * self.cost_gamma * next_c
            current_q = self.critic(data.observations, data.actions)
            critic_loss = 0.5 * sum(F.mse_loss(q, target_q) for q in current_q)
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()
            cost_loss = F.mse_loss(self.cost_critic(data.observations, data.actions), target_c)
            self.cost_optimizer.zero_grad()
            cost_loss.backward()
            self.cost_optimizer.step()
            q_pi = th.min(th.cat(self.critic(data.observations, actions_pi), dim=1), dim=1, keepdim=True)[0]
            c_pi = (self.cost_critic(data.observations, actions_pi) * lambdas).sum(dim=1, keepdim=True)
            actor_loss = ((ent_coef * log_prob - q_pi + c_pi) / (1.0 + lambdas.sum())).mean()
            self.actor.optimizer.zero_grad()
            actor_loss.backward()
            self.actor.optimizer.step()
            if step % self.target_update_interval == 0:
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                polyak_update(self.batch_norm_stats, self.batch_norm_stats_target, 1.0)
                polyak_update(self.cost_critic.parameters(), self.cost_critic_target.parameters(), self.tau)
            losses["actor"].append(actor_loss.item())
            losses["critic"].append(critic_loss.item())
            losses["cost_critic"].append(cost_loss.item())
        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if ent_coefs:
            self.logger.record("train/ent_coef", float(np.mean(ent_coefs)))
        for name, values in losses.items():
            if values:
                self.logger.record(f"train/{name}_loss", float(np.mean(values)))

    def _entropy_step(self, log_prob: th.Tensor, losses: dict[str, list[float]]) -> th.Tensor:
        """SAC's temperature: one step of its loss when it is learned; the value to use now."""
        if self.ent_coef_optimizer is None or self.log_ent_coef is None:
            return self.ent_coef_tensor
        ent_coef = th.exp(self.log_ent_coef.detach())
        loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
        self.ent_coef_optimizer.zero_grad()
        loss.backward()
        self.ent_coef_optimizer.step()
        losses["ent_coef"].append(loss.item())
        return ent_coef
