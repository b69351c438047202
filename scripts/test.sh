#!/usr/bin/env bash
# sprintsim quick start, step 2 of 2: the whole test suite (ctest, then pytest).
# Builds first if needed (it runs scripts/setup.sh's install and build steps).
# Tests that read ../shared/data (override with SPRINTSIM_DATA) are skipped,
# visibly, when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
if [ ! -x build/track_sprint ] || [ ! -x .venv/bin/python ]; then
  SPRINTSIM_SKIP_DEMO=1 bash scripts/setup.sh
else
  cmake --build build -j 2
fi
echo "== ctest =="
(cd build && ctest --output-on-failure --no-tests=error -j 2)
echo "== packaging consumer =="
bash tests/packaging/run.sh
echo "== pytest =="
PYTHONPATH="$ROOT/python:$ROOT/build/python" .venv/bin/python -m pytest -q tests/python
