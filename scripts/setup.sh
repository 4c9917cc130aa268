#!/usr/bin/env bash
# Create .venv (if missing) and install the package with the given extras, e.g. "test,sb3".
# Torch is pinned to the CPU build, so that Stable-Baselines3 and the RL libraries of the clients
# extra do not pull a CUDA one.
#
# The install goes through uv (one wheel from the package index, installed into .venv by pip):
# it resolves once and fetches, unpacks and byte-compiles in parallel, where pip does each
# package in turn. uv is given pip's configured indexes, find-links and constraints
# (scripts/uv_args.py), so it installs what pip would. Where uv cannot be installed, pip does the
# same install (PRISMATIC_ARM_INSTALLER=pip asks for pip).
set -euo pipefail
cd "$(dirname "$0")/.."
extras="${1:-}"
PY="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
target=(-e ".")
if [ -n "$extras" ]; then
  target=(-e ".[$extras]")
fi
# PRISMATIC_ARM_BYTECODE=lazy: nothing is byte-compiled at install (some 20,000 files, most of them
# never imported: about 40 s of the install here); whoever runs Python then lets it write the
# bytecode of what it imports (scripts/test.sh does).
compile=(--compile-bytecode)
pip_compile=()
if [ "${PRISMATIC_ARM_BYTECODE:-install}" = lazy ]; then
  compile=()
  pip_compile=(--no-compile)
fi
torch_pin=()
if [[ "$extras" == *sb3* || "$extras" == *clients* ]]; then
  torch_pin=("torch==2.13.0")
fi
if [ "${PRISMATIC_ARM_INSTALLER:-uv}" = uv ] \
  && .venv/bin/python -m pip install --quiet "uv>=0.13,<0.14"; then
  mapfile -t sources < <(.venv/bin/python scripts/uv_args.py)
  # Byte-compiled at install, as pip does: where PYTHONDONTWRITEBYTECODE is set (as on these
  # machines) nothing would be cached later, and every process would compile what it imports.
  .venv/bin/uv pip install --quiet --python .venv/bin/python ${compile[@]+"${compile[@]}"} \
    ${sources[@]+"${sources[@]}"} "${target[@]}" ${torch_pin[@]+"${torch_pin[@]}"}
else
  echo "setup.sh: installing with pip" >&2
  .venv/bin/python -m pip install --quiet --upgrade pip
  # pip resolves in steps: torch goes in first, pinned, and again in the same command as the
  # libraries, so that no step swaps it for a newer (CUDA) one.
  if [ ${#torch_pin[@]} -gt 0 ]; then
    .venv/bin/python -m pip install --quiet "${torch_pin[@]}"
  fi
  .venv/bin/python -m pip install --quiet ${pip_compile[@]+"${pip_compile[@]}"} "${target[@]}" \
    ${torch_pin[@]+"${torch_pin[@]}"}
fi
