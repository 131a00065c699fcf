"""ltlmon_rl: LTL costs for reinforcement learning on gymnasium environments.

``LTLCostWrapper(env, spec)`` adds per-rule LTL costs to ``info`` and can
append the monitors' states to the observation (the product MDP);
``VecLTLCostWrapper(venv, spec)`` does the same for all sub-environments of a
stable-baselines3 VecEnv with one numpy step of every monitor.

The package's layers, lowest first (each imports only those before it; see
docs/architecture.md): ``envs``, ``wrappers``, ``algos``, ``registry``, ``runs``
(one run: config, build, train, save, evaluate), ``sweep``, ``experiments``, ``cli``.
"""

from .envs import register_envs
from .wrappers.gym_vector import LTLCostVectorWrapper  # noqa: F401  (gymnasium vector envs)
from .wrappers.labelers import FunctionLabeler, Labeler, SelfLabeler, make_labeler
from .wrappers.wrapper import LTLCostWrapper

register_envs()

__all__ = ["FunctionLabeler", "LTLCostWrapper", "Labeler", "SelfLabeler", "VecLTLCostWrapper", "make_labeler",
           "register_envs"]


def __getattr__(name: str):
    if name == "VecLTLCostWrapper":
        # imported on first use, and so the one import inside a function in ltlmon_rl's façade:
        # it needs stable-baselines3 (and torch), the gymnasium wrappers above do not, and
        # `import ltlmon_rl` (run by every ltlmon_rl.* import) stays free of them
        from .wrappers.vec_wrapper import VecLTLCostWrapper

        return VecLTLCostWrapper
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
