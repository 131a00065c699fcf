"""Does the default Zones preset learn?  Plain ``ppo`` for 600k steps on 3 seeds.

Usage: python benchmarks/zones_learning.py [steps] [seeds] [jobs]
       (defaults 600000, "0,1,2", 2)

Target (issue 12): an evaluation reward >= 8 (20 deterministic episodes, layouts
seeded away from training) after 600k steps on each seed.  Runs go to
``runs/bench-zones-learning/<method>-s<seed>`` and are skipped once evaluated, so an
interrupted benchmark resumes.  Writes ``benchmarks/results/zones_learning.txt`` (the
final evaluations and the learning curve: mean training episode reward per 50k
steps) and ``zones_learning.png``.
"""

from __future__ import annotations

import csv
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RUNS = ROOT / "runs" / "bench-zones-learning"
RESULTS = ROOT / "benchmarks" / "results"
EPISODES = 20
METHOD = "ppo"


def run(seed: int, steps: int) -> dict:
    from ltlmon_rl.training import RunConfig, evaluate, train

    out = RUNS / f"{METHOD}-s{seed}"
    done = out / "eval.json"
    if done.exists() and json.loads(done.read_text())["train_steps"] >= steps:
        return json.loads(done.read_text())
    train(RunConfig(env="zones", method=METHOD, steps=steps, seed=seed), out, resume=True,
          checkpoint_every=100_000, quiet=True)
    result = evaluate(out, episodes=EPISODES)
    done.write_text(json.dumps(result, indent=2) + "\n")
    return result


def curve(seed: int, every: int) -> dict[int, float]:
    """Mean of SB3's rollout/ep_rew_mean (last 100 training episodes) per ``every`` steps."""
    points: dict[int, list[float]] = {}
    with (RUNS / f"{METHOD}-s{seed}" / "progress.csv").open() as fh:
        for row in csv.DictReader(fh):
            if row.get("rollout/ep_rew_mean"):
                bucket = (int(row["time/total_timesteps"]) + every - 1) // every * every
                points.setdefault(bucket, []).append(float(row["rollout/ep_rew_mean"]))
    return {k: sum(v) / len(v) for k, v in sorted(points.items())}


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 600_000
    seeds = [int(s) for s in (sys.argv[2] if len(sys.argv) > 2 else "0,1,2").split(",")]
    jobs = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    with ProcessPoolExecutor(jobs) as pool:
        results = list(pool.map(run, seeds, [steps] * len(seeds)))
    lines = [f"Zones, default preset, method {METHOD}, {steps} steps, {EPISODES} evaluation episodes per seed",
             f"command: python benchmarks/zones_learning.py {steps} {','.join(map(str, seeds))} {jobs}", ""]
    for seed, r in zip(seeds, results):
        lines.append(f"seed {seed}: evaluation reward {r['reward_mean']:.2f} ± {r['reward_std']:.2f} (std over "
                     f"episodes), goal-target >= 8: {'met' if r['reward_mean'] >= 8 else 'NOT met'}; "
                     + ", ".join(f"{k} violation rate {v:.2f}" for k, v in r["violation_rate"].items()))
    every = 50_000
    curves = {seed: curve(seed, every) for seed in seeds}
    lines += ["", "learning curve (mean training episode reward, SB3's last-100-episode mean):",
              "steps    " + "  ".join(f"seed {s:>3}" for s in seeds)]
    for step in sorted({k for c in curves.values() for k in c}):
        lines.append(f"{step:>7}  " + "  ".join(f"{curves[s].get(step, float('nan')):8.2f}" for s in seeds))
    text = "\n".join(lines) + "\n"
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "zones_learning.txt").write_text(text)
    print(text)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for seed in seeds:
        c = curves[seed]
        ax.plot(list(c), list(c.values()), label=f"seed {seed}")
    ax.axhline(8, color="grey", linestyle="--", linewidth=0.8, label="target (evaluation)")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("training episode reward")
    ax.set_title(f"Zones, plain PPO, default preset")
    ax.legend()
    fig.tight_layout()
    fig.savefig(RESULTS / "zones_learning.png", dpi=120)


if __name__ == "__main__":
    main()
