#!/usr/bin/env bash
# ASan + UBSan build of the library, the unit tests and track_sprint (CI runs it after the
# suite): the unit tests, then the bad-input suite (tests/bad_input) with the instrumented tool,
# where a sanitizer report is a failed case (exit 99). The optimisation solves tagged [slow] are
# left out here: unoptimised and instrumented they take many minutes; they run in the Release suite.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSPRINTSIM_SANITIZE=ON \
  -DSPRINTSIM_BUILD_PYTHON=OFF -DSPRINTSIM_BUILD_BENCH=OFF -DSPRINTSIM_BUILD_APPS=ON >/dev/null
cmake --build build-asan -j 2 --target sprintsim_unit_tests track_sprint
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ./build-asan/tests/sprintsim_unit_tests "~[slow]"
echo "== bad-input suite with the instrumented track_sprint =="
# `report` runs the Python report, whose module (sprintsim._core) this build does not make: the
# Release build's and the project's interpreter serve it (scripts/test.sh has made both).
if [ -x .venv/bin/python ] && ls build/python/sprintsim/_core*.so >/dev/null 2>&1; then
  export SPRINTSIM_PYTHON="$PWD/.venv/bin/python" PYTHONPATH="$PWD/build/python${PYTHONPATH:+:$PYTHONPATH}"
else
  export BAD_INPUT_SKIP_REPORT=1
fi
ASAN_OPTIONS=detect_leaks=1:exitcode=99 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 BAD_INPUT_TIMEOUT=120 \
  bash tests/bad_input/run_bad_input_tests.sh "$PWD/build-asan/track_sprint" "$PWD" "$PWD/build-asan/bad_input_work"
