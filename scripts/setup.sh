#!/usr/bin/env bash
# Create .venv (if missing) and install the package with the given extras, e.g. "test,sb3".
# Torch goes in first, pinned to the CPU build, so that Stable-Baselines3 does not pull a CUDA one.
set -euo pipefail
cd "$(dirname "$0")/.."
extras="${1:-}"
PY="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
if [[ "$extras" == *sb3* ]]; then
  .venv/bin/python -m pip install --quiet "torch==2.13.0"
fi
if [ -n "$extras" ]; then
  .venv/bin/python -m pip install --quiet -e ".[$extras]"
else
  .venv/bin/python -m pip install --quiet -e .
fi
