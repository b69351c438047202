#!/usr/bin/env bash
# sprintsim quick start, step 1 of 2: install what is missing (Debian packages,
# Python packages into .venv), build, and run the main job on what the project
# bundles. Idempotent: run it again and it only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
# Seconds per step, printed at the end.
STEPS=()
mark() { STEPS+=("$1: $((SECONDS - STEP_START)) s"); STEP_START=$SECONDS; }
STEP_START=$SECONDS

APT_PACKAGES=(build-essential cmake ninja-build pkg-config libsimbody-dev coinor-libipopt-dev
  libsuitesparse-dev libeigen3-dev catch2 libopenblas0-pthread libtinyxml2-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev python3 python3-venv python3-dev)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
mark "Debian packages"

# The project venv, on Debian's own Python (its headers come from python3-dev).
PY=/usr/bin/python3
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip >/dev/null
.venv/bin/python -m pip install -q -r requirements.txt
mark "Python packages (.venv)"

PYBIND11_DIR=$(.venv/bin/python -m pybind11 --cmakedir)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -Dpybind11_DIR="$PYBIND11_DIR" -DPython_EXECUTABLE="$ROOT/.venv/bin/python" >/dev/null
cmake --build build -j 2
mark "build"

if [ "${SPRINTSIM_SKIP_DEMO:-0}" = 1 ]; then exit 0; fi
echo "setup: built. Running the demo (IK and ID on a small model, then the bundled sprinter tracking"
echo "       its bundled maximum-velocity trial, contact calibrated):"
./build/track_sprint demo --output demo_output --force
mark "demo: IK and ID on the small model"
./build/track_sprint track data/trials/max_velocity_1/study.toml --output demo_output/max_velocity_track --force ||
  echo "setup: the demo track ended with exit $? (1: not converged, or converged without tracking the data: see its verdict; results and report are still in demo_output/max_velocity_track)"
mark "demo: muscle-driven track of the bundled sprint"
echo
echo "setup: done. Time per step:"
for s in "${STEPS[@]}"; do echo "  $s"; done
for f in demo_output/max_velocity_track/report/report.html demo_output/max_velocity_track/report/report.md; do
  [ -f "$f" ] && echo "setup: the demo's report: $ROOT/$f"
done
exit 0
