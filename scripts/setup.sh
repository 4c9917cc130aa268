#!/usr/bin/env bash
# Create .venv (if missing) and install the package with the given extras, e.g. "test,sb3".
# Torch goes in first, pinned to the CPU build, so that Stable-Baselines3 and the RL libraries of
# the clients extra do not pull a CUDA one.
set -euo pipefail
cd "$(dirname "$0")/.."
extras="${1:-}"
PY="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
# The extras that need torch (sb3, clients) get the CPU build, pinned, first and again in the
# same command as the libraries, so that no resolver swaps it for a newer (CUDA) one.
torch_pin=()
if [[ "$extras" == *sb3* || "$extras" == *clients* ]]; then
  torch_pin=("torch==2.13.0")
  .venv/bin/python -m pip install --quiet "${torch_pin[@]}"
fi
if [ -n "$extras" ]; then
  .venv/bin/python -m pip install --quiet -e ".[$extras]" ${torch_pin[@]+"${torch_pin[@]}"}
else
  .venv/bin/python -m pip install --quiet -e .
fi
