#!/usr/bin/env bash
# Set up .venv (with the docs extra too, for scripts/docs.sh) and run the test suite, the client
# suite (tests/clients) included, on two pytest-xdist workers (each test file on one worker: the
# files' fixtures are set up once).
# Extra arguments go to pytest after these (`-n 0` runs it in this process alone).
set -euo pipefail
cd "$(dirname "$0")/.."
PRISMATIC_ARM_BYTECODE=lazy bash scripts/setup.sh "test,sb3,plot,sweep,stats,clients,docs,learners"
# The install byte-compiled nothing: Python writes the bytecode of what it imports (where this
# machine's PYTHONDONTWRITEBYTECODE would stop it), first of the heavy libraries, in two processes
# at once, so that the two pytest workers and the tests' subprocesses find them compiled.
unset PYTHONDONTWRITEBYTECODE
.venv/bin/python -c "import torch, stable_baselines3, tianshou, torchrl, skrl" 2>/dev/null &
.venv/bin/python -c "import ray.tune, sympy, scipy.stats, matplotlib.pyplot, pandas, rliable" \
  2>/dev/null || true
wait || true
set +e
.venv/bin/python -m pytest -q -n 2 --dist loadfile "$@"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "pytest collected no tests: failing" >&2
  exit 1
fi
exit "$rc"
