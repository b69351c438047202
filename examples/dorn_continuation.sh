#!/usr/bin/env bash
# A Dorn study (by default the sprint track, examples/dorn_sprint_track.toml) as a chain of
# warm-started runs — the way it has been made to converge so far (docs/benchmarks.md, "A
# converged run"):
#   1. friction transition velocity 0.1 m/s, Gauss–Newton Hessian: cheap iterations to a
#      nearly feasible point;
#   2. the same problem from there with the differenced Hessian and a monotone barrier started
#      small, to Ipopt's tolerance.
# Usage: bash examples/dorn_continuation.sh [OUTPUT_DIR] [INTERVALS] [MODE STUDY.toml [ARGS...]]
#   defaults: runs/continuation, 10, track examples/dorn_sprint_track.toml (paths relative to the
#   repository root)
#   MODE: track, calibrate or validate; ARGS go to both stages (validate: --parameters FILE).
#   INTERVALS applies to every trial of the study.
# Extra --set arguments for every stage: SPRINTSIM_SET="--set model.polynomials=\"FILE\"".
# Stage 1 stops early once Ipopt's inf_pr is at most STAGE1_STOP (default 0.05;
# solver.stop_at_infeasibility). In the Dorn runs so far the Gauss–Newton stage never got below
# inf_pr 0.08, so it ran all 300 iterations, and where it ends moves with the last digits of the
# arithmetic (docs/benchmarks.md): stage 2 converged from one such end and stalled from another.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=$(realpath -m "${1:-runs/continuation}")  # absolute: the warm start path is read relative to the study file
N=${2:-10}
MODE=${3:-track}
T=${4:-examples/dorn_sprint_track.toml}
shift $(( $# < 4 ? $# : 4 ))
TS=${TRACK_SPRINT:-build/track_sprint}
STOP=${STAGE1_STOP:-0.05}
ntrials=$(grep -c '^\[\[trial\]\]' "$T")
# shellcheck disable=SC2086
common=(--force --no-report --set contact.transition_velocity=0.1 ${SPRINTSIM_SET:-})
for ((k = 0; k < ntrials; ++k)); do common+=(--set "trial.$k.intervals=$N"); done
"$TS" "$MODE" "$T" "$@" --output "$OUT/stage1" "${common[@]}" --set 'solver.hessian="gauss-newton"' \
  --set solver.max_iterations=300 --set "solver.stop_at_infeasibility=$STOP" \
  || true   # not expected to converge: it only has to get close
"$TS" "$MODE" "$T" "$@" --output "$OUT/stage2" "${common[@]}" --set "solver.warm_start=\"$OUT/stage1\"" \
  --set 'solver.mu_strategy="monotone"' --set solver.ipopt.mu_init=1e-4 \
  --set solver.ipopt.bound_push=1e-8 --set solver.ipopt.bound_frac=1e-8 --set solver.max_iterations=400
"$TS" report "$OUT/stage2"
