#!/usr/bin/env bash
# numba's on-disk cache is keyed by each function's own source file: a kernel function compiled
# into integrate.py keeps an inlined copy of dynamics.py's code. After editing dynamics.py or
# params.py in a working copy, clear the cache so nothing stale is loaded.
set -euo pipefail
cd "$(dirname "$0")/.."
find src -path '*__pycache__*' \( -name '*.nbi' -o -name '*.nbc' \) -delete
