#!/usr/bin/env bash
# Create .venv if needed, install ltlmon with the test, RL, drawing and cluster
# (Ray) extras, and run the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
EXTRAS="test,rl,draw,cluster" source scripts/venv.sh
exec .venv/bin/python -m pytest "$@"
