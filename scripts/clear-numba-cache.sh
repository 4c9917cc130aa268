#!/usr/bin/env bash
# Remove numba's on-disk caches of this package. Not needed for correctness: the cache directory
# is named after a hash of the compiled sources (src/prismatic_arm/_jit.py), so an edit starts a
# fresh one. This only reclaims the space of old ones.
set -euo pipefail
cd "$(dirname "$0")/.."
find src -path '*__pycache__*' \( -name '*.nbi' -o -name '*.nbc' \) -delete
find src -path '*__pycache__*' -type d -name 'prismatic_arm-*' -prune -exec rm -rf {} +
