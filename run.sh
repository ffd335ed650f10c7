#!/usr/bin/env bash
# The main job: set up if needed, then run `python -m invsets thesis` (see README.md).
set -euo pipefail
cd "$(dirname "$0")"
bash scripts/setup.sh
export MPLBACKEND=Agg
exec .venv/bin/python -m invsets demo "$@"
