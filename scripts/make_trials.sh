#!/usr/bin/env bash
# Regenerates the bundled synthetic trials data/trials/ from their seeds (docs/synthetic.md):
#   bash scripts/make_trials.sh            # rewrites data/trials/ (two trials at a time, one thread each)
#   bash scripts/make_trials.sh --check    # regenerates into data/trials.check/ and compares byte for byte
#   bash scripts/make_trials.sh [--check] NAME...   # only these trials (e.g. max_velocity_1)
# Needs the build (bash scripts/setup.sh). Each trial keeps what a lab writes, its truth file, its
# study files, the MTU polynomials and the truth model; the truth solve's run folders are dropped.
# Each solve runs on one thread (OMP_NUM_THREADS=1): the parallel sums' rounding depends on the
# thread count, so only a fixed count regenerates bit for bit on any machine.
# SPRINTSIM_TRIAL_JOBS (default 2) trials run side by side.
set -euo pipefail
cd "$(dirname "$0")/.."
T=build/track_sprint
OUT=data/trials
if [ "${1:-}" = "--check" ]; then OUT=data/trials.check; shift; fi
ONLY="$*"   # optional trial names: regenerate only these
INTERVALS=${SPRINTSIM_TRUTH_INTERVALS:-30}
JOBS=${SPRINTSIM_TRIAL_JOBS:-2}
export OMP_NUM_THREADS=1
TRACKING=${SPRINTSIM_TRACKING_INTERVALS:-5}
mkdir -p "$OUT"
trial() {  # name phase seed [truth_intervals tracking_intervals] [--set KEY=VALUE ...]: the --set go to the truth solve
  local dir="$OUT/$1"
  if [ -n "$ONLY" ] && [[ " $ONLY " != *" $1 "* ]]; then return 0; fi
  local name=$1 phase=$2 seed=$3 truth_n=$INTERVALS track_n=$TRACKING
  shift 3
  if [ $# -ge 2 ] && [[ $1 =~ ^[0-9]+$ ]]; then truth_n=$1 track_n=$2; shift 2; fi
  rc=0
  "$T" synth --phase "$phase" --seed "$seed" --output "$dir" --force --intervals "$truth_n" \
    --tracking-intervals "$track_n" "$@" > "$dir.log" 2>&1 || rc=$?
  { echo "== $name: $phase, seed $seed =="; tail -n 12 "$dir.log" | grep -v '^  wrote' || true; }
  rm -rf "$dir/truth/stage1" "$dir/truth/stage2" "$dir/truth/template" "$dir/truth/study.toml" "$dir.log"
  return $rc
}
status=0
pids=()
launch() {  # runs trial "$@" in the background, at most JOBS at a time
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do sleep 5; done
  trial "$@" &
  pids+=($!)
}
launch max_velocity_1 max-velocity 1
# Seed 23's truth with half the template's force as the floor left the floor for 3 ms late in the
# stance (two contacts); 0.8 of it keeps one (docs/synthetic.md §6).
launch max_velocity_2 max-velocity 23 --set weights.grf_floor=100.0 --set weights.grf_floor_fraction=0.8
# The acceleration truths carry a stance floor (docs/theory.md eq. 107c): without it they left the
# floor for one mesh interval inside the stance and landed again (docs/synthetic.md §6).
# The mid truth also carries the GRF step penalty (eq. 107d): without it its force alternated from
# mesh point to mesh point.
launch mid_acceleration mid-acceleration 3 --set weights.grf_floor=100.0 --set weights.grf_step=5.0
launch early_acceleration early-acceleration 4 --set weights.grf_floor=100.0
for p in "${pids[@]}"; do wait "$p" || status=1; done
if [ "$OUT" = data/trials.check ]; then
  names=${ONLY:-max_velocity_1 max_velocity_2 mid_acceleration early_acceleration}
  same=1
  for n in $names; do
    if diff -r "data/trials/$n" "data/trials.check/$n" > /dev/null; then echo "make_trials: $n regenerated bit for bit"
    else diff -rq "data/trials/$n" "data/trials.check/$n" || true; echo "make_trials: $n differs" >&2; same=0; status=1; fi
  done
  if [ $same = 1 ]; then rm -rf data/trials.check; fi
fi
exit $status
