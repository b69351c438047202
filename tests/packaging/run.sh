#!/usr/bin/env bash
# Installs the build tree into a scratch prefix and builds/runs the consumer.
set -euo pipefail
cd "$(dirname "$0")/../.."
PREFIX=$(pwd)/build/packaging-install
rm -rf "$PREFIX" build/packaging-consumer
cmake --install build --prefix "$PREFIX" >/dev/null
cmake -S tests/packaging -B build/packaging-consumer -G Ninja -DCMAKE_PREFIX_PATH="$PREFIX" >/dev/null
cmake --build build/packaging-consumer >/dev/null
LD_LIBRARY_PATH="$PREFIX/lib:${LD_LIBRARY_PATH:-}" ./build/packaging-consumer/consumer "$PREFIX/share/sprintsim/models/sprintsim_demo.osim"
echo "packaging: 1 passed, 0 failed"
