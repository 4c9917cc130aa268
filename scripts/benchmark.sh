#!/usr/bin/env bash
# Set up .venv and run the baseline benchmark over every registered variant (writes results/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh "plot"
exec .venv/bin/prismatic-arm benchmark "$@"
