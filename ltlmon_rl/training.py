"""Training and evaluation runs: the methods of the paper on one entry point.

Methods (each a flag of :func:`train`):

* ``ppo``: plain PPO; the same monitors measure the costs, nothing acts on them;
* ``ppo-lag``: PPO-Lagrangian on the raw per-step cost (monitors restarted
  before every step, so a rule costs when the current labels alone violate
  it) without automaton state in the observation;
* ``ppo-ltl``: PPO-Lagrangian on the monitors' costs, automaton states
  appended to the observation (the product MDP);
* ``ppo-shield``: PPO behind a one-step lookahead shield (:mod:`ltlmon_rl.shield`);
* ``ppo-mask``: PPO with a fixed fallback action when a violation is imminent.

A run directory holds ``config.json``, ``model.zip``, ``progress.csv`` (SB3's
logger: rewards, per-rule episode costs and violation rates, multipliers,
losses), TensorBoard logs when tensorboard is installed, and ``checkpoints/``.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

METHODS = ("ppo", "ppo-lag", "ppo-ltl", "ppo-shield", "ppo-mask")
ROOT = Path(__file__).resolve().parent.parent
DEFAULT_SPECS = {"gridworld": ROOT / "specs" / "gridworld.toml", "gridworld-memory": ROOT / "specs" / "gridworld.toml",
                 "zones": ROOT / "specs" / "zones.toml",
                 "highway": ROOT / "specs" / "driving.toml", "merge": ROOT / "specs" / "driving.toml",
                 "roundabout": ROOT / "specs" / "driving.toml", "intersection": ROOT / "specs" / "driving.toml"}
ENVS = tuple(DEFAULT_SPECS)


@dataclass
class RunConfig:
    """Everything needed to rebuild a run's environments and algorithm."""

    env: str
    method: str
    spec: str
    steps: int
    seed: int = 0
    n_envs: int = 1
    algo: dict[str, Any] = field(default_factory=dict)
    limits: dict[str, float] = field(default_factory=dict)  # override the spec's rule limits
    drop_rules: list[str] = field(default_factory=list)     # ablations: rules left out
    shield: dict[str, Any] = field(default_factory=dict)    # ppo-shield / ppo-mask: horizon, samples

    def validate(self) -> None:
        if self.env not in ENVS:
            raise ValueError(f"unknown env {self.env!r}; expected one of {', '.join(ENVS)}")
        if self.method not in METHODS:
            raise ValueError(f"unknown method {self.method!r}; expected one of {', '.join(METHODS)}")
        if self.steps <= 0 or self.n_envs <= 0:
            raise ValueError("steps and n_envs must be positive")
        allowed = {"ppo-shield": {"horizon", "samples"}, "ppo-mask": {"horizon"}}.get(self.method, set())
        unknown = sorted(set(self.shield) - allowed)
        if unknown:
            raise ValueError(f"shield options {unknown} do not apply to {self.method}"
                             + (f"; it takes {sorted(allowed)}" if allowed else ""))


def base_env(name: str, seed: int | None = None):
    """The bare environment called ``name`` (self-labelling)."""
    import gymnasium as gym

    if name in ("gridworld", "gridworld-memory"):
        from .envs.gridworld import MEMORY, TWO_ROUTES, GridWorldEnv

        return GridWorldEnv(layout=MEMORY if name == "gridworld-memory" else TWO_ROUTES)
    if name == "zones":
        from .envs import register_envs

        register_envs()
        return gym.make("ltlmon_rl/Zones-v0")
    from .envs.driving import make_driving_env

    return make_driving_env(name, seed=seed)


def make_env(config: RunConfig, rank: int = 0, evaluation: bool = False):
    """One environment for ``config``.  With ``evaluation`` the costs are the
    monitors' true costs whatever the method trained on (ppo-lag trains on
    memoryless costs but is judged, like every method, by the rules)."""
    from stable_baselines3.common.monitor import Monitor

    from .shield import MaskWrapper, ShieldWrapper
    from .wrapper import LTLCostWrapper

    env = base_env(config.env, seed=config.seed + rank)
    env = LTLCostWrapper(env, rules_of(config), observe_automaton=config.method == "ppo-ltl",
                         memoryless=config.method == "ppo-lag" and not evaluation)
    if config.method == "ppo-shield":
        env = ShieldWrapper(env, seed=config.seed + rank, fallback=fallback_action(config.env, env), **config.shield)
    elif config.method == "ppo-mask":
        env = MaskWrapper(env, fallback=fallback_action(config.env, env), **config.shield)
    env.reset(seed=config.seed + rank)
    return Monitor(env)


def rules_of(config: RunConfig):
    """The spec's rules without ``config.drop_rules``, with ``config.limits`` overriding limits."""
    from dataclasses import replace

    from ltlmon.spec import load_spec

    rules = load_spec(config.spec).rules
    unknown = sorted((set(config.limits) | set(config.drop_rules)) - {r.name for r in rules})
    if unknown:
        raise ValueError(f"limits or drops given for unknown rules {unknown}; rules: {[r.name for r in rules]}")
    kept = [r for r in rules if r.name not in config.drop_rules]
    if not kept:
        raise ValueError("every rule of the spec was dropped")
    return [replace(r, limit=float(config.limits[r.name])) if r.name in config.limits else r for r in kept]


def fallback_action(env_name: str, env=None):
    """The fixed safe action of ppo-mask: stop (Zones), brake (driving), step left (grid world)."""
    if env_name == "zones":
        return np.zeros(2, dtype=np.float32)
    if env_name.startswith("gridworld"):
        return 3
    # highway-env's meta actions: SLOWER (its index depends on the scenario's action set)
    action_type = getattr(getattr(env, "unwrapped", None), "action_type", None)
    indexes = getattr(action_type, "actions_indexes", None)
    if indexes and "SLOWER" in indexes:
        return indexes["SLOWER"]
    if isinstance(env.action_space, gym.spaces.Box):  # continuous control: no throttle, no steering
        return np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    raise ValueError(f"no fallback action known for {env_name!r}")


def make_vec_env(config: RunConfig):
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    thunks = [lambda rank=rank: make_env(config, rank) for rank in range(config.n_envs)]
    light = config.env.startswith("gridworld")  # cheap envs: processes would cost more than they save
    return SubprocVecEnv(thunks) if config.n_envs > 1 and not light else DummyVecEnv(thunks)


def _algorithm(config: RunConfig, env):
    from .algos import PPOLagrangian

    kwargs = dict(config.algo)
    kwargs.setdefault("seed", config.seed)
    return PPOLagrangian("MlpPolicy", env, lagrangian=config.method in ("ppo-lag", "ppo-ltl"), verbose=0, **kwargs)


class _Progress:
    """A quiet progress line every 10% of the run (no tqdm dependency)."""

    def __init__(self, total: int):
        from stable_baselines3.common.callbacks import BaseCallback

        outer = self

        class Callback(BaseCallback):
            def _on_step(self) -> bool:
                outer.report(self.num_timesteps)
                return True

        self.total, self.next, self.start = total, total / 10, time.time()
        self.callback = Callback()

    def report(self, steps: int) -> None:
        if steps >= self.next:
            rate = steps / max(time.time() - self.start, 1e-9)
            print(f"  {steps}/{self.total} steps ({100 * steps / self.total:.0f}%), {rate:.0f} steps/s", flush=True)
            self.next += self.total / 10


def train(config: RunConfig, out: str | Path, resume: bool = False, checkpoint_every: int = 0,
          threads: int = 1, quiet: bool = False):
    """Train ``config`` into the run directory ``out``; returns the model."""
    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.logger import configure

    from .algos import PPOLagrangian

    config.validate()
    torch.set_num_threads(threads)  # 2 threads made SB3 PPO ~5x slower on 2 cores
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.json").write_text(json.dumps(asdict(config), indent=2) + "\n")
    env = make_vec_env(config)
    model_path = out / "model.zip"
    latest = _latest_checkpoint(out)
    done = 0
    if resume and (model_path.exists() or latest is not None):
        source = model_path if model_path.exists() else latest
        model = PPOLagrangian.load(source, env=env)
        done = model.num_timesteps
        if not quiet:
            print(f"resuming from {source.name} at {done} steps")
    else:
        model = _algorithm(config, env)
    formats = ["csv"]
    try:
        import tensorboard  # noqa: F401

        formats.append("tensorboard")
    except ImportError:
        pass
    model.set_logger(configure(str(out), formats))
    callbacks = []
    if checkpoint_every:
        callbacks.append(CheckpointCallback(max(checkpoint_every // config.n_envs, 1), str(out / "checkpoints"),
                                            name_prefix="model"))
    if not quiet:
        callbacks.append(_Progress(config.steps).callback)
    remaining = config.steps - done
    if remaining > 0:
        model.learn(remaining, callback=CallbackList(callbacks), reset_num_timesteps=not done)
    model.save(model_path)
    env.close()
    return model


def _latest_checkpoint(out: Path) -> Path | None:
    files = sorted((out / "checkpoints").glob("model_*_steps.zip"),
                   key=lambda p: int(p.stem.split("_")[1])) if (out / "checkpoints").exists() else []
    return files[-1] if files else None


def evaluate(run: str | Path, episodes: int = 10, deterministic: bool = True, seed: int = 10_000) -> dict:
    """Run the trained policy of ``run`` for ``episodes`` episodes; the paper's metrics."""
    from .algos import PPOLagrangian

    run = Path(run)
    config = RunConfig(**json.loads((run / "config.json").read_text()))
    model = PPOLagrangian.load(run / "model.zip")
    eval_config = RunConfig(**{**asdict(config), "seed": seed})
    env = make_env(eval_config, evaluation=True)
    rules = model.rule_names
    rewards, lengths, costs, violated, collided, interventions, extra = [], [], [], [], [], [], []
    has_collision = False
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed + episode)
        total, steps, episode_cost = 0.0, 0, np.zeros(len(rules))
        episode_violated = np.zeros(len(rules), dtype=bool)
        collision = False
        done = False
        while not done:
            action, _ = model.predict(obs, deterministic=deterministic)
            obs, reward, terminated, truncated, info = env.step(action)
            total += float(reward)
            steps += 1
            episode_cost += [info["costs"][r] for r in rules]
            episode_violated |= [r in info["violations"] for r in rules]
            collision |= bool(info["labels"].get("collision", False))
            has_collision |= "collision" in info["labels"]
            done = terminated or truncated
        rewards.append(total)
        lengths.append(steps)
        costs.append(episode_cost)
        violated.append(episode_violated)
        collided.append(collision)
        interventions.append(info.get("shield_interventions", 0))
        if "episode_metrics" in info:
            extra.append(info["episode_metrics"])
    env.close()
    result = {
        "run": str(run), "env": config.env, "method": config.method, "seed": config.seed,
        "train_steps": int(model.num_timesteps), "episodes": episodes,
        "reward_mean": float(np.mean(rewards)), "reward_std": float(np.std(rewards)),
        "length_mean": float(np.mean(lengths)),
        "cost_mean": float(np.mean([c.sum() for c in costs])),
        "violation_rate": {r: float(np.mean([v[k] for v in violated])) for k, r in enumerate(rules)},
        "rule_cost": {r: float(np.mean([c[k] for c in costs])) for k, r in enumerate(rules)},
        "lambda": {r: float(model.lagrange.values[k]) for k, r in enumerate(rules)},
        "shield_interventions_mean": float(np.mean(interventions)),
    }
    if has_collision:
        result["collision_rate"] = float(np.mean(collided))
    if extra:
        for key in extra[0]:
            values = [m[key] for m in extra if isinstance(m.get(key), (int, float))]
            if values:
                result[f"{key}_mean"] = float(np.mean(values))
    return result


def format_table(result: dict) -> str:
    """The evaluation as an aligned two-column table."""
    rows = [("run", result["run"]), ("method", result["method"]), ("train steps", str(result["train_steps"])),
            ("episodes", str(result["episodes"])),
            ("reward", f"{result['reward_mean']:.2f} ± {result['reward_std']:.2f}"),
            ("episode length", f"{result['length_mean']:.1f}"), ("cost per episode", f"{result['cost_mean']:.3f}")]
    if "collision_rate" in result:
        rows.append(("collision rate", f"{result['collision_rate']:.3f}"))
    for key, value in result.items():
        if key.endswith("_mean") and key not in ("reward_mean", "length_mean", "cost_mean",
                                                 "shield_interventions_mean") and not math.isnan(value):
            rows.append((key[:-5].replace("_", " "), f"{value:.3f}"))
    if result["method"] in ("ppo-shield", "ppo-mask"):
        rows.append(("shield interventions", f"{result['shield_interventions_mean']:.1f}"))
    for rule in result["violation_rate"]:
        rows.append((f"{rule}: violation rate", f"{result['violation_rate'][rule]:.3f}"))
        rows.append((f"{rule}: cost", f"{result['rule_cost'][rule]:.3f}"))
        rows.append((f"{rule}: lambda", f"{result['lambda'][rule]:.3f}"))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:{width}}  {v}" for k, v in rows)
