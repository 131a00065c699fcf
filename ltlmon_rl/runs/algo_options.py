"""The algorithm options a run may set (``--algo KEY=VALUE``, ``algo = {...}``): PPOLagrangian's and
SB3 PPO's keyword arguments, or SACLagrangian's and SB3 SAC's for the SAC methods, checked before any
env is built."""

from __future__ import annotations

import difflib
import inspect
from typing import Any

from stable_baselines3 import PPO, SAC

from ..algos import PPOLagrangian, SACLagrangian

#: the classes whose keyword arguments each algorithm of :data:`ltlmon_rl.registry.METHODS` takes
CLASSES = {"ppo": (PPO, PPOLagrangian), "sac": (SAC, SACLagrangian)}

#: options of PPOLagrangian that the training entry points set themselves
_SET_BY_TRAINING = {"policy", "env", "rules", "lagrangian", "verbose", "_init_setup_model", "tensorboard_log"}


#: options that also take one value per rule, as ``{rule: value}`` or a list in rule order
_PER_RULE = {"lambda_lr", "lambda_init"}


def algo_options(algorithm: str = "ppo") -> dict[str, Any]:
    """The options ``--algo KEY=VALUE`` accepts for ``algorithm`` ("ppo": PPOLagrangian's and
    SB3 PPO's keyword arguments; "sac": SACLagrangian's and SAC's) with their defaults
    (``inspect.Parameter.empty`` where there is none)."""
    options: dict[str, Any] = {}
    for cls in CLASSES[algorithm]:
        for name, parameter in inspect.signature(cls.__init__).parameters.items():
            if parameter.kind is parameter.KEYWORD_ONLY or parameter.kind is parameter.POSITIONAL_OR_KEYWORD:
                options[name] = parameter.default
    return {k: v for k, v in options.items() if k != "self" and k not in _SET_BY_TRAINING}


def check_algo_options(algo: dict[str, Any], algorithm: str = "ppo") -> None:
    """Reject unknown algorithm options (with a close-match hint) and values of the wrong
    kind for a numeric or boolean option, before any env is built."""
    known = algo_options(algorithm)
    for key, value in algo.items():
        if key not in known:
            close = difflib.get_close_matches(key, known, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; options: {', '.join(sorted(known))}"
            raise ValueError(f"unknown algorithm option {key!r}{hint}")
        default = known[key]
        if key in _PER_RULE and isinstance(value, (dict, list)):
            continue     # one value per rule: checked against the rules when the model is built
        if isinstance(default, bool) and not isinstance(value, bool):
            raise ValueError(f"algorithm option {key}: expected true or false, not {value!r}")
        if isinstance(default, (int, float)) and not isinstance(default, bool) and (
                isinstance(value, bool) or not isinstance(value, (int, float))):
            raise ValueError(f"algorithm option {key}: expected a number, not {value!r}")

