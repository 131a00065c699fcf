"""Constrained RL algorithms on stable-baselines3."""

from .env_chain import rules_of_env
from .lagrange import GradientLagrange, Lagrange, PIDLagrange, gae, make_lagrange, mixed_advantage
from .ppo_lagrangian import CostAwarePolicy, CostRolloutBuffer, PPOLagrangian
from .sac_lagrangian import CostReplayBuffer, SACLagrangian

__all__ = ["CostAwarePolicy", "CostReplayBuffer", "CostRolloutBuffer", "GradientLagrange", "Lagrange", "PIDLagrange",
           "PPOLagrangian", "SACLagrangian", "gae", "make_lagrange", "mixed_advantage", "rules_of_env"]
