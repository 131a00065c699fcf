"""PPO-Lagrangian with LTL rule costs, CleanRL style (one file: argparse, torch, a gymnasium vector env).

The costs come from :class:`ltlmon_rl.wrappers.gym_vector.LTLCostVectorWrapper` around a
``gymnasium.vector.SyncVectorEnv``: each step's per-rule costs are
``infos["cost_vector"]`` (shape ``[num_envs, num_rules]``), each finished
episode's per-rule cost ``infos["ltl_episode"]["costs"]``, and with
``--observe-automaton`` (the default) the policy sees the monitors' one-hot
states after the env's observation (the product MDP).

The learner is CleanRL's PPO (``ppo.py``) with

* one critic with 1 + K value heads, ``[V_r, V_c1 .. V_cK]``, each head trained on
  its own returns (reward, and the cost of each of the K rules);
* per-rule GAE: advantages ``A_r`` and ``A_c^k``; the policy is trained on
  ``A = A_r - sum_k lambda_k A_c^k`` (standardised per minibatch, as CleanRL does);
* one Lagrange multiplier per rule, updated after each rollout from the mean
  per-rule cost ``J_k`` of the episodes that ended in it:
  ``lambda_k <- max(0, lambda_k + lambda_lr * (J_k - limit_k))``, ``limit_k`` the
  rule's ``limit`` in the spec (or ``--cost-limit``).

gymnasium 1.x vector envs autoreset on the *next* step (``AutoresetMode.NEXT_STEP``):
the step after an episode's end only resets that env (reward 0, no cost).  Those
steps are left out of the losses (``valid`` below); GAE stops at every episode end.

The default task, the labelled grid world (``ltlmon_rl.envs.gridworld``, spec
``specs/gridworld.toml``: the rule ``!blue U green``), has a short route to the goal
across a blue cell (return 0.92, cost 1 per episode) and a longer one through green
(return 0.84, cost 0).  Reward alone prefers the short route; as the multiplier grows,
the agent moves to the long one and the episode cost drops to 0.  About 10-20 s on one
CPU core::

    python examples/cleanrl_ppo_lagrangian.py
    python examples/cleanrl_ppo_lagrangian.py --lambda-lr 0     # plain PPO: takes the short route
"""

from __future__ import annotations

import argparse
import random
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from torch import nn, optim
from torch.distributions.categorical import Categorical

from ltlmon import load_spec
from ltlmon_rl.envs.gridworld import MEMORY, TWO_ROUTES, GridWorldEnv
from ltlmon_rl.wrappers.gym_vector import LTLCostVectorWrapper

ROOT = Path(__file__).resolve().parents[1]
LAYOUTS = {"two-routes": TWO_ROUTES, "memory": MEMORY}


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--spec", type=Path, default=ROOT / "specs" / "gridworld.toml",
                   help="the rules (a spec file)")
    p.add_argument("--layout", choices=sorted(LAYOUTS), default="two-routes", help="grid world layout")
    p.add_argument("--max-episode-steps", type=int, default=50)
    p.add_argument("--observe-automaton", action=argparse.BooleanOptionalAction, default=True,
                   help="append the monitors' one-hot states to the observation")
    p.add_argument("--total-timesteps", type=int, default=40_000)
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--num-steps", type=int, default=128, help="steps per env per rollout")
    p.add_argument("--learning-rate", type=float, default=1e-3)
    p.add_argument("--anneal-lr", action=argparse.BooleanOptionalAction, default=True)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--gae-lambda", type=float, default=0.95)
    p.add_argument("--num-minibatches", type=int, default=4)
    p.add_argument("--update-epochs", type=int, default=4)
    p.add_argument("--norm-adv", action=argparse.BooleanOptionalAction, default=True)
    p.add_argument("--clip-coef", type=float, default=0.2)
    p.add_argument("--ent-coef", type=float, default=0.01)
    p.add_argument("--vf-coef", type=float, default=0.5)
    p.add_argument("--max-grad-norm", type=float, default=0.5)
    p.add_argument("--lambda-lr", type=float, default=0.05,
                   help="step size of the multipliers (0: plain PPO)")
    p.add_argument("--lambda-init", type=float, default=0.0)
    p.add_argument("--cost-limit", type=float, default=None,
                   help="the same limit for every rule (default: each rule's limit in the spec)")
    args = p.parse_args(argv)
    args.batch_size = args.num_envs * args.num_steps
    args.minibatch_size = max(1, args.batch_size // args.num_minibatches)
    args.num_iterations = max(1, args.total_timesteps // args.batch_size)
    return args


def make_env(layout: tuple[str, ...], max_steps: int):
    def thunk() -> gym.Env:
        return GridWorldEnv(layout=layout, max_steps=max_steps)  # reports info["labels"] itself
    return thunk


def layer_init(layer: nn.Linear, std: float = float(np.sqrt(2)), bias_const: float = 0.0) -> nn.Linear:
    torch.nn.init.orthogonal_(layer.weight, std)
    torch.nn.init.constant_(layer.bias, bias_const)
    return layer


class Agent(nn.Module):
    """CleanRL's actor-critic; the critic has 1 + num_rules value heads: reward, then each rule's cost."""

    def __init__(self, obs_size: int, num_actions: int, num_rules: int):
        super().__init__()
        self.critic = nn.Sequential(layer_init(nn.Linear(obs_size, 64)), nn.Tanh(),
                                    layer_init(nn.Linear(64, 64)), nn.Tanh(),
                                    layer_init(nn.Linear(64, 1 + num_rules), std=1.0))
        self.actor = nn.Sequential(layer_init(nn.Linear(obs_size, 64)), nn.Tanh(),
                                   layer_init(nn.Linear(64, 64)), nn.Tanh(),
                                   layer_init(nn.Linear(64, num_actions), std=0.01))

    def get_value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x)  # [batch, 1 + num_rules]

    def get_action_and_value(self, x: torch.Tensor, action: torch.Tensor | None = None):
        probs = Categorical(logits=self.actor(x))
        if action is None:
            action = probs.sample()
        return action, probs.log_prob(action), probs.entropy(), self.critic(x)


def gae(rewards: torch.Tensor, values: torch.Tensor, dones: torch.Tensor, next_value: torch.Tensor,
        next_done: torch.Tensor, gamma: float, lam: float) -> torch.Tensor:
    """CleanRL's GAE over ``[steps, envs, heads]`` (rewards and values: one column per head)."""
    advantages = torch.zeros_like(rewards)
    lastgaelam = torch.zeros_like(rewards[0])
    num_steps = rewards.shape[0]
    for t in reversed(range(num_steps)):
        if t == num_steps - 1:
            nextnonterminal, nextvalues = 1.0 - next_done, next_value
        else:
            nextnonterminal, nextvalues = 1.0 - dones[t + 1], values[t + 1]
        nextnonterminal = nextnonterminal[:, None]
        delta = rewards[t] + gamma * nextvalues * nextnonterminal - values[t]
        advantages[t] = lastgaelam = delta + gamma * lam * nextnonterminal * lastgaelam
    return advantages


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    torch.set_num_threads(1)
    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    device = torch.device("cpu")

    spec = load_spec(args.spec)
    rules = spec.rules
    names = [r.name for r in rules]
    limits = np.array([args.cost_limit if args.cost_limit is not None else r.limit for r in rules])
    envs = gym.vector.SyncVectorEnv([make_env(LAYOUTS[args.layout], args.max_episode_steps)
                                     for _ in range(args.num_envs)])
    envs = gym.wrappers.vector.RecordEpisodeStatistics(envs)
    envs = LTLCostVectorWrapper(envs, spec, observe_automaton=args.observe_automaton, info_dicts=False)
    assert isinstance(envs.single_action_space, gym.spaces.Discrete), "only discrete actions are supported"
    obs_size = int(np.prod(envs.single_observation_space.shape))
    k = len(rules)
    agent = Agent(obs_size, int(envs.single_action_space.n), k).to(device)
    optimizer = optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)
    lambdas = np.full(k, args.lambda_init, dtype=np.float64)

    # rollout storage; signals[..., 0] is the reward, signals[..., 1 + j] the cost of rule j
    obs = torch.zeros((args.num_steps, args.num_envs, obs_size), device=device)
    actions = torch.zeros((args.num_steps, args.num_envs), device=device)
    logprobs = torch.zeros((args.num_steps, args.num_envs), device=device)
    signals = torch.zeros((args.num_steps, args.num_envs, 1 + k), device=device)
    dones = torch.zeros((args.num_steps, args.num_envs), device=device)
    values = torch.zeros((args.num_steps, args.num_envs, 1 + k), device=device)

    print(f"PPO-Lagrangian on the grid world ({args.layout}), rules {names}, limits {limits.tolist()}, "
          f"{args.num_envs} envs x {args.num_steps} steps, {args.num_iterations} iterations")
    global_step = 0
    start = time.time()
    next_obs, _ = envs.reset(seed=args.seed)
    next_obs = torch.as_tensor(next_obs, dtype=torch.float32, device=device)
    next_done = torch.zeros(args.num_envs, device=device)
    iteration_start = start
    for iteration in range(1, args.num_iterations + 1):
        if args.anneal_lr:
            frac = 1.0 - (iteration - 1.0) / args.num_iterations
            optimizer.param_groups[0]["lr"] = frac * args.learning_rate
        ep_returns, ep_lengths, ep_costs = [], [], []
        for step in range(args.num_steps):
            global_step += args.num_envs
            obs[step] = next_obs
            dones[step] = next_done  # true: this env's next step is its autoreset, not a transition
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(next_obs)
                values[step] = value
            actions[step], logprobs[step] = action, logprob
            next_obs, reward, terminations, truncations, infos = envs.step(action.cpu().numpy())
            next_done = np.logical_or(terminations, truncations)
            signals[step, :, 0] = torch.as_tensor(reward, dtype=torch.float32, device=device)
            signals[step, :, 1:] = torch.as_tensor(infos["cost_vector"], dtype=torch.float32, device=device)
            next_obs = torch.as_tensor(next_obs, dtype=torch.float32, device=device)
            next_done = torch.as_tensor(next_done, dtype=torch.float32, device=device)
            if "episode" in infos:
                ended = infos["_episode"]
                ep_returns += infos["episode"]["r"][ended].tolist()
                ep_lengths += infos["episode"]["l"][ended].tolist()
            if "ltl_episode" in infos:
                ep_costs += list(infos["ltl_episode"]["costs"][infos["_ltl_episode"]])

        # the multipliers: lambda_k <- max(0, lambda_k + lr * (J_k - limit_k))
        mean_costs = np.mean(ep_costs, axis=0) if ep_costs else None
        if mean_costs is not None:
            lambdas = np.maximum(0.0, lambdas + args.lambda_lr * (mean_costs - limits))

        # per-head GAE (reward and every cost)
        with torch.no_grad():
            next_value = agent.get_value(next_obs)
            advantages = gae(signals, values, dones, next_value, next_done, args.gamma, args.gae_lambda)
            returns = advantages + values

        b_obs = obs.reshape((-1, obs_size))
        b_logprobs = logprobs.reshape(-1)
        b_actions = actions.reshape(-1)
        b_returns = returns.reshape((-1, 1 + k))
        b_values = values.reshape((-1, 1 + k))
        # A = A_r - sum_k lambda_k A_c^k
        b_advantages = advantages.reshape((-1, 1 + k))
        weights = torch.as_tensor(np.concatenate([[1.0], -lambdas]), dtype=torch.float32, device=device)
        b_mixed = b_advantages @ weights
        # the autoreset steps (NEXT_STEP: the env was reset, not stepped) are no transitions
        valid = np.flatnonzero(dones.reshape(-1).cpu().numpy() == 0.0)

        clipfracs = []
        for _ in range(args.update_epochs):
            np.random.shuffle(valid)
            for start_i in range(0, len(valid), args.minibatch_size):
                mb_inds = valid[start_i:start_i + args.minibatch_size]
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(b_obs[mb_inds],
                                                                              b_actions.long()[mb_inds])
                logratio = newlogprob - b_logprobs[mb_inds]
                ratio = logratio.exp()
                with torch.no_grad():
                    approx_kl = ((ratio - 1) - logratio).mean()
                    clipfracs += [((ratio - 1.0).abs() > args.clip_coef).float().mean().item()]
                mb_advantages = b_mixed[mb_inds]
                if args.norm_adv and len(mb_inds) > 1:
                    mb_advantages = (mb_advantages - mb_advantages.mean()) / (mb_advantages.std() + 1e-8)
                clipped = torch.clamp(ratio, 1 - args.clip_coef, 1 + args.clip_coef)
                pg_loss = torch.max(-mb_advantages * ratio, -mb_advantages * clipped).mean()
                # value loss: every head, clipped as in CleanRL, summed over heads
                v_unclipped = (newvalue - b_returns[mb_inds]) ** 2
                v_clipped = b_values[mb_inds] + torch.clamp(newvalue - b_values[mb_inds],
                                                            -args.clip_coef, args.clip_coef)
                v_loss = 0.5 * torch.max(v_unclipped, (v_clipped - b_returns[mb_inds]) ** 2).mean(0).sum()
                loss = pg_loss - args.ent_coef * entropy.mean() + v_loss * args.vf_coef
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()

        now = time.time()
        sps, iteration_start = int(args.batch_size / (now - iteration_start)), now
        ret = f"{np.mean(ep_returns):+.3f}" if ep_returns else "   n/a"
        length = f"{np.mean(ep_lengths):5.1f}" if ep_lengths else "  n/a"
        costs = (" ".join(f"{n}={c:.3f}" for n, c in zip(names, mean_costs))
                 if mean_costs is not None else "n/a (no episode ended)")
        lams = " ".join(f"{n}={v:.3f}" for n, v in zip(names, lambdas))
        print(f"iteration {iteration}/{args.num_iterations} step {global_step:6d} | "
              f"episodes {len(ep_returns):3d} "
              f"return {ret} length {length} | episode cost {costs} | lambda {lams} | "
              f"kl {approx_kl.item():.4f} clipfrac {np.mean(clipfracs):.3f} | {sps} sps", flush=True)
    envs.close()


if __name__ == "__main__":
    main()
