"""ltlmon_rl: LTL costs for reinforcement learning on gymnasium environments.

``LTLCostWrapper(env, spec)`` adds per-rule LTL costs to ``info`` and can
append the monitors' states to the observation (the product MDP);
``VecLTLCostWrapper(venv, spec)`` does the same for all sub-environments of a
stable-baselines3 VecEnv with one numpy step of every monitor.
"""

from .envs import register_envs
from .gym_vector import LTLCostVectorWrapper  # noqa: F401  (gymnasium vector envs: ltlmon_rl.gym_vector)
from .labelers import FunctionLabeler, Labeler, SelfLabeler, make_labeler
from .wrapper import LTLCostWrapper

register_envs()

__all__ = ["FunctionLabeler", "LTLCostWrapper", "Labeler", "SelfLabeler", "VecLTLCostWrapper", "make_labeler",
           "register_envs"]


def __getattr__(name: str):
    # imported on first use: it needs stable-baselines3, the wrappers above only gymnasium
    if name == "VecLTLCostWrapper":
        from .vec_wrapper import VecLTLCostWrapper

        return VecLTLCostWrapper
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
