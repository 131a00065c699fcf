#!/usr/bin/env bash
# The main job: install ltlmon with the RL extras into .venv, compile the
# Zones spec, train PPO-LTL on Zones for a short budget (about a minute on 2
# cores), and compare the trained policy with random actions.
set -euo pipefail
cd "$(dirname "$0")/.."
EXTRAS="rl" source scripts/venv.sh
STEPS="${DEMO_STEPS:-200000}"
echo "== the Zones rules as LTL3 monitors =="
.venv/bin/ltlmon info specs/zones-episode.toml
.venv/bin/python examples/demo.py
echo "== training PPO-LTL on Zones for $STEPS steps (default preset: 8 envs, VecNormalize) =="
.venv/bin/ltlmon-rl train --env zones --method ppo-ltl --steps "$STEPS" --seed 0 --out runs/demo-zones-ppo-ltl
echo "== the trained policy, 10 evaluation episodes =="
.venv/bin/ltlmon-rl eval runs/demo-zones-ppo-ltl --episodes 10
echo "== random actions on the same 10 episodes, for comparison =="
.venv/bin/ltlmon-rl eval runs/demo-zones-ppo-ltl --episodes 10 --random
