#!/usr/bin/env bash
# Runs the whole test suite (sets the environment up first if needed).
set -euo pipefail
cd "$(dirname "$0")"
BHRASTER_SETUP_ONLY=1 BHRASTER_SETUP_EXTRAS=1 ./setup.sh
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
exec .venv/bin/python -m pytest -q -n auto --maxprocesses=4 "$@"
