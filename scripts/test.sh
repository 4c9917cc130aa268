#!/usr/bin/env bash
# Set up .venv and run the test suite, the client suite (tests/clients) included, on two
# pytest-xdist workers (each test file on one worker: the files' fixtures are set up once).
# Extra arguments go to pytest after these (`-n 0` runs it in this process alone).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh "test,sb3,plot,sweep,stats,clients"
set +e
.venv/bin/python -m pytest -q -n 2 --dist loadfile "$@"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "pytest collected no tests: failing" >&2
  exit 1
fi
exit "$rc"
