"""Building a run: its rules, environments (one env with its own cost wrapper and shield, or the
training VecEnv) and its model.

The training envs: each sub-env reports its labels in ``info["labels"]``,
a ``DummyVecEnv`` or ``SubprocVecEnv`` (preset ``vec_env``) steps them,
``VecNormalize`` normalises their observations and rewards, and one
:class:`ltlmon_rl.VecLTLCostWrapper` steps every rule's monitor for all of
them in numpy (and appends the monitors' one-hot states, unscaled).
The shielded methods need the monitors inside each env (their lookahead
steps a copy of it), so there each sub-env has its own
:class:`ltlmon_rl.LTLCostWrapper` and shield; a punishing shield's method
(``ppo-ltl-shield``) has the VecEnv-wide wrapper as well, outside
``VecNormalize``, for the observed monitor states and the costs it trains on
(the rules' plus the shield's ``shield_cost``).  Every method trains through the
same code path (:class:`ltlmon_rl.algos.PPOLagrangian`, the same preset and advantage
processing); they differ only in what :class:`ltlmon_rl.registry.Method` names.
"""

from __future__ import annotations

from dataclasses import replace

from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

from ltlmon import load_spec

from ..algos import PPOLagrangian, SACLagrangian
from ..registry import ENVS, METHODS, resolve_spec
from ..wrappers.shield import MaskWrapper, ShieldWrapper
from ..wrappers.vec_wrapper import VecLTLCostWrapper
from ..wrappers.wrapper import LTLCostWrapper
from .config import RunConfig, Settings



def base_env(name: str, seed: int | None = None):
    """The bare, self-labelling environment called ``name``."""
    return ENVS[name].make(seed)


def fallback_action(env_name: str, env=None):
    """The fixed safe action of ppo-mask: stop (Zones), brake (driving), step left (grid world)."""
    if env is None:
        env = base_env(env_name)
    return ENVS[env_name].fallback(env)


def rules_of(config: RunConfig):
    """The spec's rules without ``config.drop_rules``, with ``config.limits`` overriding limits."""
    rules = load_spec(resolve_spec(config.spec)).rules
    unknown = sorted((set(config.limits) | set(config.drop_rules)) - {r.name for r in rules})
    if unknown:
        raise ValueError(f"limits or drops given for unknown rules {unknown}; rules: {[r.name for r in rules]}")
    kept = [r for r in rules if r.name not in config.drop_rules]
    if not kept:
        raise ValueError("every rule of the spec was dropped")
    return [replace(r, limit=float(config.limits[r.name])) if r.name in config.limits else r for r in kept]


def dropped_rules(config: RunConfig):
    """The spec's rules that ``config.drop_rules`` leaves out of training (in spec order):
    what an ablation's evaluation still measures."""
    return [r for r in load_spec(resolve_spec(config.spec)).rules if r.name in config.drop_rules]


def make_env(config: RunConfig, rank: int = 0, evaluation: bool = False, rules=None):
    """One environment for ``config`` with its own :class:`LTLCostWrapper` (and shield).
    With ``evaluation`` the costs are the monitors' true costs whatever the method
    trained on (ppo-lag trains on memoryless costs but is judged, like every method, by
    the rules)."""
    return _monitored_env(config, rank, evaluation, rules, observe_automaton=config.observes_automaton())


def _monitored_env(config: RunConfig, rank: int, evaluation: bool, rules, observe_automaton: bool):
    """:func:`make_env`'s chain, the monitors' states observed or not (a punished shield's
    training VecEnv observes them outside VecNormalize instead: :func:`make_vec_env`).
    The shield punishes vetoes in training only: evaluation measures the rules alone."""
    method = METHODS[config.method]
    env = base_env(config.env, seed=config.seed + rank)
    env = LTLCostWrapper(env, rules or rules_of(config), observe_automaton=observe_automaton,
                         memoryless=method.memoryless_costs and not evaluation)
    if method.shield == "shield":
        env = ShieldWrapper(env, seed=config.seed + rank, fallback=fallback_action(config.env, env),
                            punish=method.punished and not evaluation, **config.shield)
    elif method.shield == "mask":
        env = MaskWrapper(env, fallback=fallback_action(config.env, env), **config.shield)
    env.reset(seed=config.seed + rank)
    return Monitor(env)


def _labelled_env(config: RunConfig, rank: int):
    # The built-in envs report their labels in info themselves (ltlmon_rl.registry.EnvEntry),
    # so no LabelInfoWrapper: its extra layer cost ~9 us of a ~70 us Zones step.
    env = base_env(config.env, seed=config.seed + rank)
    env.reset(seed=config.seed + rank)
    return Monitor(env)


def make_vec_env(config: RunConfig, settings: "Settings | None" = None, normalize: bool = True):
    """The training VecEnv of ``config`` (see the module docstring), normalised per the
    preset unless ``normalize`` is false.  ``VecNormalize`` sees the environment's own
    observations; the monitors' one-hot states are appended after it, unscaled."""
    settings = settings or config.settings()
    method = METHODS[config.method]
    rules = rules_of(config)
    cls = SubprocVecEnv if settings.vec_env == "subproc" and settings.n_envs > 1 else DummyVecEnv
    if method.shield:  # the shields look ahead on each env's own monitors
        observed_inside = config.observes_automaton() and not method.punished
        venv = cls([lambda rank=rank: _monitored_env(config, rank, False, rules, observed_inside)
                    for rank in range(settings.n_envs)])
    else:
        venv = cls([lambda rank=rank: _labelled_env(config, rank) for rank in range(settings.n_envs)])
    norm = settings.normalize
    if normalize and (norm["observations"] or norm["reward"]):
        venv = VecNormalize(venv, norm_obs=norm["observations"], norm_reward=norm["reward"],
                            clip_obs=norm["clip_obs"], clip_reward=norm["clip_reward"],
                            gamma=settings.algo.get("gamma", 0.99))
    if not method.shield or method.punished:
        # outside VecNormalize: the one-hot automaton state reaches the policy as it is (a
        # rarely visited state would otherwise be scaled to +-clip_obs), and the costs are
        # the monitors' own (behind a punishing shield, plus what its vetoes cost)
        venv = VecLTLCostWrapper(venv, rules, observe_automaton=config.observes_automaton(),
                                 memoryless=method.memoryless_costs, info_dicts=False,
                                 extra_costs="shield_cost" if method.punished else None)
    return venv


def build_model(config: RunConfig, env=None):
    """A fresh :class:`~ltlmon_rl.algos.PPOLagrangian` for ``config`` on its training VecEnv
    (:func:`make_vec_env`, or ``env``), as :func:`train` builds it."""
    config.validate()
    settings = config.settings()
    return build_algorithm(config, settings, env if env is not None else make_vec_env(config, settings))


def build_algorithm(config: RunConfig, settings: Settings, env) -> PPOLagrangian | SACLagrangian:
    """A fresh :class:`~ltlmon_rl.algos.PPOLagrangian` (or :class:`~ltlmon_rl.algos.SACLagrangian`
    for the SAC methods) for ``config`` with the effective ``settings``
    on ``env`` (what :func:`build_model` builds, and what a saved model's weights are loaded into)."""
    kwargs = dict(settings.algo)
    kwargs.setdefault("seed", config.seed)
    method = METHODS[config.method]
    cls = SACLagrangian if method.algorithm == "sac" else PPOLagrangian
    if method.counterfactual:
        kwargs.setdefault("counterfactual_costs", True)
    try:
        return cls("MlpPolicy", env, lagrangian=method.lagrangian, verbose=0, **kwargs)
    except TypeError as error:  # an unknown --algo option: name it
        raise ValueError(f"bad algorithm option: {error}") from None
