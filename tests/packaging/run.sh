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
# The examples/cpp_study program: a small torque-driven study on the bundled demo model.
rm -rf build/cpp_study build/cpp_study_work
cmake -S examples/cpp_study -B build/cpp_study -G Ninja -DCMAKE_PREFIX_PATH="$PREFIX" >/dev/null
cmake --build build/cpp_study >/dev/null
mkdir -p build/cpp_study_work
./build/track_sprint demo --output build/cpp_study_work/demo >/dev/null
cat > build/cpp_study_work/study.toml <<EOT
[model]
file = "$(pwd)/data/models/sprintsim_demo.osim"
muscles = false
[contact]
calibrate = []
[[trial]]
name = "demo"
kinematics = "demo/demo_truth.mot"
loads = "demo/demo_grf.xml"
intervals = 4
[solver]
max_iterations = 5
EOT
set +e
LD_LIBRARY_PATH="$PREFIX/lib:${LD_LIBRARY_PATH:-}" ./build/cpp_study/run_study build/cpp_study_work/study.toml build/cpp_study_work/run >/dev/null
rc=$?
set -e
if [ "$rc" -gt 1 ] || [ ! -s build/cpp_study_work/run/summary.json ]; then
  echo "packaging: examples/cpp_study failed (exit $rc)"; exit 1
fi
echo "packaging: 2 passed, 0 failed"
