#!/usr/bin/env bash
# Build the documentation site into docs/_build/html, warnings as errors. Sets up .venv with the
# docs extra first (scripts/setup.sh) unless it already has Sphinx, MyST, Furo and the package,
# as after scripts/test.sh, whose extras include docs. Extra arguments go to sphinx-build.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! .venv/bin/python -c "import sphinx, myst_parser, furo, prismatic_arm" 2>/dev/null; then
  bash scripts/setup.sh "docs"
fi
exec .venv/bin/python -m sphinx -W --keep-going -b html docs docs/_build/html "$@"
