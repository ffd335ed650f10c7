#!/usr/bin/env bash
# The main job: set up if needed, then `python -m thesis`: every thesis set and closed loop,
# the thesis-vs-computed table, and all figures in figures/ (see README.md).
set -euo pipefail
cd "$(dirname "$0")"
bash scripts/setup.sh
export MPLBACKEND=Agg
exec .venv/bin/python -m thesis "$@"
