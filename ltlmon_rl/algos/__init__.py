"""Constrained RL algorithms on stable-baselines3."""

from .lagrange import GradientLagrange, Lagrange, PIDLagrange, gae, make_lagrange, mixed_advantage
from .ppo_lagrangian import CostAwarePolicy, CostRolloutBuffer, PPOLagrangian, rules_of_env

__all__ = ["CostAwarePolicy", "CostRolloutBuffer", "GradientLagrange", "Lagrange", "PIDLagrange", "PPOLagrangian",
           "gae", "make_lagrange", "mixed_advantage", "rules_of_env"]
