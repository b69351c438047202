#!/usr/bin/env bash
# ASan + UBSan build of the library and the unit tests (CI runs it after the suite). The
# optimisation solves tagged [slow] are left out here: unoptimised and instrumented they take
# many minutes; they run in the Release suite.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSPRINTSIM_SANITIZE=ON \
  -DSPRINTSIM_BUILD_PYTHON=OFF -DSPRINTSIM_BUILD_BENCH=OFF -DSPRINTSIM_BUILD_APPS=ON >/dev/null
cmake --build build-asan -j 2 --target sprintsim_unit_tests
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ./build-asan/tests/sprintsim_unit_tests "~[slow]"
