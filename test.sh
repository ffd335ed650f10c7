#!/usr/bin/env bash
# The full test suite: set up if needed, then pytest (unit tests, property tests, doctests).
set -euo pipefail
cd "$(dirname "$0")"
bash scripts/setup.sh
export MPLBACKEND=Agg
exec .venv/bin/python -m pytest "$@"
