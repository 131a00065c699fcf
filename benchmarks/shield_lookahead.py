"""Cost of one shield prediction: snapshot/restore of the simulator vs deepcopy of the env.

Usage: python benchmarks/shield_lookahead.py [predictions]

A prediction (``ShieldWrapper.predicted_cost``) brings a twin of the environment
(with its cost wrapper and monitors) to the real one's state and steps it
``horizon`` times.  Zones restores a snapshot of MuJoCo's integration state
(``mj_getState``/``mj_setState``) plus the layout; the alternative is a
``copy.deepcopy`` of the whole wrapper chain per prediction.  On Zones the shield
also skips the steps over which the env guarantees constant labels
(``ZonesEnv.labels_fixed_for``; "shortcut" below).  highway-env has no snapshot, so
its shield deep-copies, and adopts the copy stepped with the action finally chosen
as the environment ("adopt" below: the step is not simulated twice; the copy
looks further ahead without observations); the last lines time whole shielded
highway steps with and without both, on the same actions, and check that both
drive the same.  All paths are timed in one run on the same
states (a goal-seeker with random detours, so the robot crosses the arena), and their
predictions are checked to agree.  Results: ``benchmarks/results/shield_lookahead.txt``.
"""

from __future__ import annotations

import copy
import sys
import time

import numpy as np

from ltlmon_rl.envs.zones_controllers import GreedyController
from ltlmon_rl.runs.config import RunConfig
from ltlmon_rl.runs.build import make_env


def _deepcopy_prediction(shield, action, horizon: int) -> float:
    twin = copy.deepcopy(shield.env)
    total = 0.0
    for step in range(horizon):
        _, _, terminated, truncated, info = twin.step(action if step == 0 else shield.fallback)
        total += float(info["cost"])
        if terminated or truncated:
            break
    return total


def _timed(fn, *args) -> tuple[float, float]:
    start = time.perf_counter()
    value = fn(*args)
    return value, time.perf_counter() - start


def measure(env_name: str, spec: str, horizon: int, predictions: int, deepcopy_only: bool = False) -> None:
    env = make_env(RunConfig(env_name, "ppo-shield", spec, seed=3, shield={"horizon": horizon}))
    shield = env.env                      # Monitor -> ShieldWrapper
    rng = np.random.default_rng(0)
    driver = GreedyController() if not deepcopy_only else None
    env.reset(seed=3)
    times = {"shortcut": [], "snapshot": [], "deepcopy": []}
    disagreements = 0
    for _ in range(predictions):
        action = env.action_space.sample()
        if not deepcopy_only:
            fast, seconds = _timed(shield.predicted_cost, action)
            times["shortcut"].append(seconds)
            saved = shield._shortcut, shield._twin_shortcut
            shield._shortcut = shield._twin_shortcut = None       # simulate every step
            plain, seconds = _timed(shield.predicted_cost, action)
            times["snapshot"].append(seconds)
            shield._shortcut, shield._twin_shortcut = saved
        slow, seconds = _timed(_deepcopy_prediction, shield, action, horizon)
        times["deepcopy"].append(seconds)
        if not deepcopy_only:
            disagreements += fast != slow or plain != slow
        move = driver(None, env) if driver is not None and rng.random() < 0.7 else env.action_space.sample()
        _, _, terminated, truncated, _ = env.step(move)
        if terminated or truncated:
            env.reset()
    line = f"{env_name:18} horizon {horizon:3}: "
    if not deepcopy_only:
        line += (f"shortcut {1e6 * np.median(times['shortcut']):7.0f} us (mean {1e6 * np.mean(times['shortcut']):6.0f}), "
                 f"snapshot/restore {1e6 * np.median(times['snapshot']):7.0f} us (mean {1e6 * np.mean(times['snapshot']):6.0f}), ")
    line += f"deepcopy {1e6 * np.median(times['deepcopy']):7.0f} us per prediction (median of {predictions})"
    if not deepcopy_only:
        line += f", {disagreements} disagreements"
    print(line, flush=True)


def shielded_steps(env_name: str, steps: int, horizon: int) -> None:
    """Seconds per shielded step of ``env_name`` (always asking for one random action
    sequence), adopting the stepped copies (and, beyond the first lookahead step, without
    observations) and stepping the env again after full predictions."""
    import ltlmon_rl.wrappers.shield as shield_module

    seconds, drives = {}, {}
    predict_only = shield_module._predict_only
    for adopt in (True, False):
        config = RunConfig(env_name, "ppo-shield", "specs/driving.toml", seed=3, shield={"horizon": horizon})
        env = make_env(config)
        shield = env.env
        shield_module._predict_only = predict_only if adopt else (lambda twin: None)
        if not adopt:
            lookahead = shield._lookahead
            shield._lookahead = lambda action, lookahead=lookahead: (lookahead(action)[0], None)
        rng = np.random.default_rng(0)
        env.reset(seed=3)
        drive, start = [], time.perf_counter()
        for _ in range(steps):
            obs, reward, terminated, truncated, info = env.step(int(rng.integers(env.action_space.n)))
            drive.append((float(reward), info["shield_intervened"]))
            if terminated or truncated:
                env.reset()
        seconds[adopt], drives[adopt] = (time.perf_counter() - start) / steps, drive
    shield_module._predict_only = predict_only
    interventions = sum(i for _, i in drives[True])
    print(f"{env_name:18} horizon {horizon:3}: shielded step {1e3 * seconds[True]:6.1f} ms adopting, "
          f"{1e3 * seconds[False]:6.1f} ms stepping the env again ({steps} random actions, "
          f"{interventions} interventions, same drive: {drives[True] == drives[False]})", flush=True)


def main() -> None:
    predictions = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    for horizon in (1, 10, 25):
        measure("zones-blocked", "specs/zones-safety.toml", horizon, predictions)
    measure("zones-blocked-10hz", "specs/zones-safety.toml", 10, predictions)
    measure("highway", "specs/driving.toml", 1, max(20, predictions // 10), deepcopy_only=True)
    for horizon in (1, 2):
        shielded_steps("highway-speed", max(30, predictions // 5), horizon)


if __name__ == "__main__":
    main()
