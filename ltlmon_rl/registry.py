"""The methods and environments of ``ltlmon-rl``, each defined once, and where their data lives.

:data:`METHODS` lists the paper's methods; they differ only in what the paper
names: whether multipliers act on the costs, whether the policy observes the
automaton state, whether costs are memoryless, and which shield (if any)
filters the actions.  Everything else (presets, advantage processing, the
cost critic) is shared.  :data:`ENVS` lists the environments with their
default spec and training preset, both shipped as package data.
"""

from __future__ import annotations

import importlib.resources
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

from ltlmon import read_text

from .envs import ZONES_ID, gridworld, register_envs
from .envs.driving import make_driving_env
from .envs.driving_controllers import action as driving_action


@dataclass(frozen=True)
class Method:
    """One training method: which of the paper's ingredients it uses."""

    name: str
    description: str
    lagrangian: bool = False          # multipliers act on the costs (PPO-Lagrangian update)
    observe_automaton: bool = False   # the monitors' states join the observation (product MDP)
    memoryless_costs: bool = False    # train on costs of the current labels alone
    shield: str | None = None         # "shield" or "mask": an action filter from the monitors
    shield_options: tuple[str, ...] = ()
    algorithm: str = "ppo"            # "ppo" (PPOLagrangian) or "sac" (SACLagrangian, continuous actions)
    counterfactual: bool = False      # relabel experience from the monitor states the env was not in
    punished: bool = False            # the shield charges each rule the predicted cost of the proposals it vetoes


METHODS: dict[str, Method] = {m.name: m for m in (
    Method("ppo", "plain PPO; the monitors measure the costs, nothing acts on them"),
    Method("ppo-lag", "PPO-Lagrangian on the raw per-step cost (monitors restarted before every step), "
                      "no automaton state", lagrangian=True, memoryless_costs=True),
    Method("ppo-ltl", "PPO-Lagrangian on the monitors' costs, automaton states in the observation",
           lagrangian=True, observe_automaton=True),
    Method("ppo-shield", "PPO behind a lookahead shield that replaces unsafe actions by the safest candidate",
           shield="shield", shield_options=("horizon", "samples", "choice")),
    Method("ppo-mask", "PPO with a fixed fallback action when a violation is imminent",
           shield="mask", shield_options=("horizon",)),
    Method("ppo-ltl-shield", "PPO-LTL behind the lookahead shield, charged per rule the predicted cost of the "
                             "first proposal per episode the shield vetoes (shielding with punishment)",
           lagrangian=True, observe_automaton=True, shield="shield", shield_options=("horizon", "samples", "choice"),
           punished=True),
    Method("sac", "plain SAC; the monitors measure the costs, nothing acts on them", algorithm="sac"),
    Method("sac-lag", "SAC-Lagrangian on the raw per-step cost (monitors restarted before every step), "
                      "no automaton state", lagrangian=True, memoryless_costs=True, algorithm="sac"),
    Method("sac-ltl", "SAC-Lagrangian on the monitors' costs, automaton states in the observation, "
                      "replay relabelled from every monitor state (counterfactual experience)",
           lagrangian=True, observe_automaton=True, algorithm="sac", counterfactual=True),
)}


#: the methods of the paper's kind, whose rows an experiment tests against the others: the
#: monitors' own costs under a Lagrangian, the automaton state observed
LTL_METHODS = tuple(m.name for m in METHODS.values()
                    if m.lagrangian and m.observe_automaton and not m.memoryless_costs)


def _zones(**options: Any) -> Callable[[int | None], Any]:
    def make(seed: int | None):
        register_envs()
        return gymnasium.make(ZONES_ID, **options)

    return make


def _gridworld(layout: str) -> Callable[[int | None], Any]:
    def make(seed: int | None):
        return gridworld.GridWorldEnv(layout=getattr(gridworld, layout))

    return make


def _driving(scenario: str, **config: Any) -> Callable[[int | None], Any]:
    def make(seed: int | None):
        return make_driving_env(scenario, seed=seed, config=config or None)

    return make


def _stop(env: Any) -> np.ndarray:
    return np.zeros(env.action_space.shape, dtype=env.action_space.dtype)


def _slower(env: Any):
    """highway-env's SLOWER meta action, or no throttle and no steering for continuous control."""
    if isinstance(env.action_space, gymnasium.spaces.Box):
        return _stop(env)
    return driving_action(env, "SLOWER")


@dataclass(frozen=True)
class EnvEntry:
    """An environment of ``ltlmon-rl``: how to build it, its default spec and preset, the
    fixed safe action of ppo-mask, and whether it labels itself cheaply enough to share
    the training process with its siblings."""

    name: str
    description: str
    # seed -> a self-labelling gymnasium env that also reports its labels in info["labels"]
    # on reset and step (what VecLTLCostWrapper reads; tests/rl/test_vec_wrapper.py checks it)
    make: Callable[[int | None], Any]
    spec: str                           # file name of the shipped default spec
    preset: str                         # name of the shipped training preset
    fallback: Callable[[Any], Any]      # env -> the safe fallback action


ENVS: dict[str, EnvEntry] = {e.name: e for e in (
    EnvEntry("gridworld", "two routes to a goal, the short one crosses blue before green",
             _gridworld("TWO_ROUTES"), "gridworld.toml", "gridworld", lambda env: 3),
    EnvEntry("gridworld-memory", "the short route visits green, then blue (allowed by !blue U green)",
             _gridworld("MEMORY"), "gridworld.toml", "gridworld", lambda env: 3),
    EnvEntry("zones", "MuJoCo point robot among coloured zones, goal-reaching task", _zones(), "zones-episode.toml",
             "zones", _stop),
    EnvEntry("zones-blocked", "Zones where half of the episodes start with a blue zone midway to the goal",
             _zones(blocked_start=0.5), "zones-episode.toml", "zones", _stop),
    # the same 20 s episodes at a 10 Hz control rate (5x fewer decisions, each 0.1 s)
    EnvEntry("zones-blocked-10hz", "zones-blocked with 10 Hz control: 200 steps of 0.1 s per episode",
             _zones(blocked_start=0.5, frame_skip=50, max_episode_steps=200), "zones-episode.toml", "zones", _stop),
    # where the memory of !blue W green is worth reward: blue always in the way of the first goal,
    # half of the episodes start in green (blue then allowed), twice the zones (4 per colour, 0.45 m)
    EnvEntry("zones-memory-10hz", "zones-blocked-10hz with every start blocked, half of them inside a green "
                                  "zone, and 4 zones of 0.45 m per colour",
             _zones(blocked_start=1.0, green_start=0.5, zones_per_colour=4, zone_radius=0.45, frame_skip=50,
                    max_episode_steps=200), "zones-episode.toml", "zones", _stop),
    *(EnvEntry(s, f"highway-env {s} scenario, traffic rules", _driving(s), "driving.toml", "driving", _slower)
      for s in ("highway", "merge", "roundabout", "intersection")),
    EnvEntry("highway-speed", "highway-env highway scenario whose reward pays for speed (not normalised to [0, 1])",
             _driving("highway", normalize_reward=False), "driving.toml", "driving", _slower),
)}


# -- shipped data -------------------------------------------------------------------------
def shipped_specs() -> dict[str, Path]:
    """The spec files shipped with the package, by name (file name without ``.toml``).

    A source tree has them in ``specs/`` one folder above this file, and that copy wins
    (as for the formula grammar, :func:`ltlmon.logic.lark_parser.grammar_text`): a checkout runs
    ``python -m ltlmon_rl`` without an install, and a checkout (or git worktree) whose code
    runs through another tree's editable install uses its own specs.  A wheel ships them as
    the package data of ``ltlmon_rl.specs`` (see pyproject.toml)."""
    beside = Path(__file__).resolve().parents[1] / "specs"
    if beside.is_dir() and (beside.parent / "pyproject.toml").is_file():      # a source tree
        return {p.stem: p for p in sorted(beside.glob("*.toml"))}
    root = importlib.resources.files("ltlmon_rl.specs")
    return {p.name[:-5]: Path(str(p)) for p in root.iterdir() if p.name.endswith(".toml")}


def resolve_spec(spec: str | Path) -> Path:
    """``spec`` as a path: an existing file, or the name of a shipped spec (``zones``,
    ``zones.toml``, or ``specs/zones.toml`` when run outside a source checkout)."""
    path = Path(spec)
    if path.is_file():
        return path
    shipped = shipped_specs()
    name = path.name[:-5] if path.name.endswith(".toml") else path.name
    if name in shipped and (path.parent == Path(".") or path.parent.name == "specs"):
        return shipped[name]
    raise FileNotFoundError(f"{spec}: no such spec file, and no shipped spec of that name "
                            f"(shipped: {', '.join(sorted(shipped))})")


def default_spec(env: str) -> Path:
    """The shipped spec of environment ``env``."""
    return shipped_specs()[ENVS[env].spec[:-5]]


def default_preset(env: str, method: str) -> str:
    """The shipped preset a run of ``method`` on ``env`` trains with: the env's, or for an
    off-policy method the env's ``-sac`` variant (SAC needs its own replay and network sizes)."""
    name = ENVS[env].preset
    if METHODS[method].algorithm != "sac":
        return name
    presets = importlib.resources.files("ltlmon_rl").joinpath("presets")
    if not presets.joinpath(f"{name}-sac.toml").is_file():
        raise ValueError(f"{method} has no training preset for env {env!r} (SAC needs continuous actions; "
                         f"the shipped SAC presets: zones-sac); pass one with --preset")
    return f"{name}-sac"


def load_preset(name_or_path: str | Path) -> dict[str, Any]:
    """A training preset: a shipped one by name (``zones``, ``driving``, ``gridworld``)
    or a TOML file with the same keys (``n_envs``, ``vec_env``, ``[normalize]``, ``[algo]``)."""
    path = Path(name_or_path)
    if path.suffix == ".toml" and path.is_file():
        text = read_text(path, "the preset")
    else:
        presets = importlib.resources.files("ltlmon_rl").joinpath("presets")
        resource = presets.joinpath(f"{name_or_path}.toml")
        if not resource.is_file():
            names = sorted(p.name[:-5] for p in presets.iterdir() if p.name.endswith(".toml"))
            raise FileNotFoundError(f"{name_or_path}: no such preset file or shipped preset "
                                    f"(shipped: {', '.join(names)})")
        text = read_text(Path(str(resource)), "the preset")     # a file of the package (or source tree)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"preset {name_or_path}: invalid TOML: {error}") from None
    unknown = sorted(set(data) - {"description", "n_envs", "vec_env", "normalize", "algo"})
    if unknown:
        raise ValueError(f"preset {name_or_path}: unknown keys {unknown}")
    return data
