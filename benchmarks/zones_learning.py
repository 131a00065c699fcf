"""Does the default Zones preset learn?  ``ppo`` and ``ppo-ltl`` for 600k steps on 3 seeds.

Usage: python benchmarks/zones_learning.py [steps] [seeds] [jobs] [methods]
       (defaults 600000, "0,1,2", 2, "ppo,ppo-ltl")

Target (issue 12): plain ``ppo`` reaches an evaluation reward >= 8 (20
deterministic episodes, layouts seeded away from training) after 600k steps on
each seed.  ``ppo-ltl`` is run too, to show how the multipliers move with the
default ``lambda_lr`` on episode-level costs (a first look, not the experiment
of issue 13).  Runs go to ``runs/bench-zones-learning/<method>-s<seed>`` and are
skipped once evaluated, so an interrupted benchmark resumes.  Writes
``benchmarks/results/zones_learning.txt`` (final evaluations, learning curves of
the training episode reward, multipliers at milestones) and ``zones_learning.png``.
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


def run(method: str, seed: int, steps: int) -> dict:
    from ltlmon_rl.runs.evaluation import evaluate
    from ltlmon_rl.runs.config import RunConfig
    from ltlmon_rl.runs.training import train

    out = RUNS / f"{method}-s{seed}"
    done = out / "eval.json"
    if done.exists() and json.loads(done.read_text())["train_steps"] >= steps:
        return json.loads(done.read_text())
    train(RunConfig(env="zones", method=method, steps=steps, seed=seed), out, resume=True,
          checkpoint_every=100_000, quiet=True)
    result = evaluate(out, episodes=EPISODES)
    done.write_text(json.dumps(result, indent=2) + "\n")
    return result


def _rows(method: str, seed: int) -> list[dict]:
    with (RUNS / f"{method}-s{seed}" / "progress.csv").open() as fh:
        return list(csv.DictReader(fh))


def curve(method: str, seed: int, every: int, key: str = "rollout/ep_rew_mean") -> dict[int, float]:
    """Mean of a logged value (default: SB3's mean reward of the last 100 training
    episodes) per ``every`` steps."""
    points: dict[int, list[float]] = {}
    for row in _rows(method, seed):
        if row.get(key):
            bucket = (int(row["time/total_timesteps"]) + every - 1) // every * every
            points.setdefault(bucket, []).append(float(row[key]))
    return {k: sum(v) / len(v) for k, v in sorted(points.items())}


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 600_000
    seeds = [int(s) for s in (sys.argv[2] if len(sys.argv) > 2 else "0,1,2").split(",")]
    jobs = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    methods = (sys.argv[4] if len(sys.argv) > 4 else "ppo,ppo-ltl").split(",")
    pairs = [(m, s) for m in methods for s in seeds]
    with ProcessPoolExecutor(jobs) as pool:
        results = dict(zip(pairs, pool.map(run, *zip(*pairs), [steps] * len(pairs))))
    lines = [f"Zones, default preset, {steps} steps, {EPISODES} evaluation episodes per run "
             "(deterministic policy, episode seeds 10000+)",
             f"command: python benchmarks/zones_learning.py {steps} {','.join(map(str, seeds))} {jobs} "
             f"{','.join(methods)}", ""]
    for (method, seed), r in results.items():
        target = f", target >= 8: {'met' if r['reward_mean'] >= 8 else 'NOT met'}" if method == "ppo" else ""
        lines.append(f"{method:8} seed {seed}: reward {r['reward_mean']:5.2f} ± {r['reward_std']:4.2f} (std over "
                     f"episodes), goals {r.get('goals_mean', float('nan')):4.1f}{target}; violation rates "
                     + ", ".join(f"{k} {v:.2f}" for k, v in r["violation_rate"].items())
                     + "; lambda " + ", ".join(f"{v:.2f}" for v in r["lambda"].values()))
    for method in methods:
        rewards = [results[(method, s)]["reward_mean"] for s in seeds]
        lines.append(f"{method:8} mean over seeds: reward {sum(rewards) / len(rewards):.2f}")
    every = 50_000
    curves = {(m, s): curve(m, s, every) for m, s in pairs}
    lines += ["", "learning curves (training episode reward, SB3's mean of the last 100 episodes):",
              "steps    " + "  ".join(f"{m[:7]:>7}/{s}" for m, s in pairs)]
    for step in sorted({k for c in curves.values() for k in c}):
        lines.append(f"{step:>7}  " + "  ".join(f"{curves[p].get(step, float('nan')):9.2f}" for p in pairs))
    if "ppo-ltl" in methods:
        from ltlmon_rl.runs.config import RunConfig
        from ltlmon_rl.runs.build import rules_of

        rules = [r.name for r in rules_of(RunConfig(env="zones", method="ppo-ltl"))]
        lines += ["", "ppo-ltl multipliers (lambda per rule at the milestones; default lambda_lr 0.5) and "
                  "training violation rates (per 50k steps):"]
        for seed in seeds:
            for rule in rules:
                lam = curve("ppo-ltl", seed, every, f"lagrange/{rule}")
                rate = curve("ppo-ltl", seed, every, f"cost/{rule}/violation_rate")
                lines.append(f"seed {seed} {rule}: lambda " + " ".join(
                    f"{k // 1000}k:{lam[k]:.2f}" for k in lam if k % 100_000 == 0)
                    + " | violation rate " + " ".join(f"{k // 1000}k:{rate[k]:.2f}" for k in rate
                                                     if k % 100_000 == 0))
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
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    for (method, seed), c in curves.items():
        ax.plot(list(c), list(c.values()), label=f"{method} seed {seed}",
                linestyle="-" if method == "ppo" else "--")
    ax.axhline(8, color="grey", linestyle=":", linewidth=0.8, label="ppo target (evaluation)")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("training episode reward")
    ax.set_title("Zones, default preset")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(RESULTS / "zones_learning.png", dpi=120)


if __name__ == "__main__":
    main()
