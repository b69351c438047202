#!/usr/bin/env bash
# The Dorn sprint track (examples/dorn_sprint_track.toml) as a chain of warm-started runs — the
# way it has been made to converge so far (docs/benchmarks.md, "A converged run"):
#   1. friction transition velocity 0.1 m/s, Gauss–Newton Hessian: cheap iterations to a
#      nearly feasible point;
#   2. the same problem from there with the differenced Hessian and a monotone barrier started
#      small, to Ipopt's tolerance.
# Usage: bash examples/dorn_continuation.sh [OUTPUT_DIR] [INTERVALS]   (defaults: runs/continuation, 10)
# Extra --set arguments for every stage: SPRINTSIM_SET="--set model.polynomials=\"FILE\"".
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/continuation}
N=${2:-10}
T=examples/dorn_sprint_track.toml
TS=${TRACK_SPRINT:-build/track_sprint}
# shellcheck disable=SC2086
common=(--force --no-report --set "trial.0.intervals=$N" --set contact.transition_velocity=0.1 ${SPRINTSIM_SET:-})
"$TS" track "$T" --output "$OUT/stage1" "${common[@]}" --set 'solver.hessian="gauss-newton"' \
  --set solver.max_iterations=300 || true   # not expected to converge: it only has to get close
"$TS" track "$T" --output "$OUT/stage2" "${common[@]}" --set "solver.warm_start=\"$OUT/stage1\"" \
  --set 'solver.mu_strategy="monotone"' --set solver.ipopt.mu_init=1e-4 \
  --set solver.ipopt.bound_push=1e-8 --set solver.ipopt.bound_frac=1e-8 --set solver.max_iterations=400
"$TS" report "$OUT/stage2"
