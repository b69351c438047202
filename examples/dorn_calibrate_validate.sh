#!/usr/bin/env bash
# Issue 6's calibration check on the Dorn et al. 2012 data, end to end, as the runs that
# converged were made (docs/benchmarks.md, "The GRF's 9 ms lag and the contact damping"):
#   1. the MTU polynomials of JA1_SCALED.osim, fitted once (OUT/polynomials.txt);
#   2. the sprint's first right stance and the jog's right stance, each tracked alone by the
#      two-stage chain of examples/dorn_continuation.sh (their contact parameters calibrated);
#   3. the simultaneous calibration of both trials (one shared set of sphere positions,
#      stiffness and dissipation) by the same chain: warm-started from the two runs instead, it
#      cycled at inf_pr 0.3-0.5 with the GRF offset and dissipation bound of 2026-12-21;
#   4. the validation on the sprint's second right stance with the calibrated parameters
#      (the two-stage chain again).
# Every stage uses the continuation's friction transition velocity 0.1 m/s and the smooth
# friction law (contact.friction_smoothing = 0.05, docs/theory.md eq. 37a).
# Usage: bash examples/dorn_calibrate_validate.sh [OUTPUT_DIR] [INTERVALS]
#   defaults: runs/dorn_calibrate_validate, 10. Exits non-zero at the first stage that does not
#   converge (its run folder is written, marked NOT CONVERGED).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=$(realpath -m "${1:-runs/dorn_calibrate_validate}")
N=${2:-10}
TS=${TRACK_SPRINT:-build/track_sprint}
MODEL=../shared/data/dorn2012_sprint/model/JA1_SCALED.osim
mkdir -p "$OUT"
[ -f "$OUT/polynomials.txt" ] || "$TS" fit-polynomials --model "$MODEL" --output "$OUT/polynomials.txt"
export SPRINTSIM_SET="--set model.polynomials=\"$OUT/polynomials.txt\" --set contact.friction_smoothing=0.05 ${SPRINTSIM_SET:-}"
bash examples/dorn_continuation.sh "$OUT/sprint" "$N" track examples/dorn_sprint_track.toml
bash examples/dorn_continuation.sh "$OUT/jog" "$N" track examples/dorn_jog_track.toml
bash examples/dorn_continuation.sh "$OUT/calibrate" "$N" calibrate examples/dorn_calibrate.toml
bash examples/dorn_continuation.sh "$OUT/validate" "$N" validate examples/dorn_validate.toml \
  --parameters "$OUT/calibrate/stage2/parameters.toml"
echo "calibration: $OUT/calibrate/stage2/summary.json; validation: $OUT/validate/stage2/summary.json"
