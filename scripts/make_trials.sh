#!/usr/bin/env bash
# Regenerates the bundled synthetic trials data/trials/ from their seeds (docs/synthetic.md):
#   bash scripts/make_trials.sh            # rewrites data/trials/ (about 15 min per trial here)
#   bash scripts/make_trials.sh --check    # regenerates into data/trials.check/ and compares byte for byte
#   bash scripts/make_trials.sh [--check] NAME...   # only these trials (e.g. max_velocity_1)
# Needs the build (bash scripts/setup.sh). Each trial keeps what a lab writes, its truth file, its
# study files, the MTU polynomials and the truth model; the truth solve's run folders are dropped.
set -euo pipefail
cd "$(dirname "$0")/.."
T=build/track_sprint
OUT=data/trials
if [ "${1:-}" = "--check" ]; then OUT=data/trials.check; shift; fi
ONLY="$*"   # optional trial names: regenerate only these
INTERVALS=${SPRINTSIM_TRUTH_INTERVALS:-15}
TRACKING=${SPRINTSIM_TRACKING_INTERVALS:-5}
mkdir -p "$OUT"
trial() {  # name phase seed
  local dir="$OUT/$1"
  if [ -n "$ONLY" ] && [[ " $ONLY " != *" $1 "* ]]; then return 0; fi
  echo "== $1: $2, seed $3 =="
  rc=0
  "$T" synth --phase "$2" --seed "$3" --output "$dir" --force --intervals "$INTERVALS" \
    --tracking-intervals "$TRACKING" > "$dir.log" 2>&1 || rc=$?
  tail -n 12 "$dir.log" | grep -v '^  wrote' || true
  rm -rf "$dir/truth/stage1" "$dir/truth/stage2" "$dir/truth/template" "$dir/truth/study.toml" "$dir.log"
  return $rc
}
status=0
trial max_velocity_1 max-velocity 1 || status=1
trial max_velocity_2 max-velocity 6 || status=1
trial mid_acceleration mid-acceleration 3 || status=1
trial early_acceleration early-acceleration 4 || status=1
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
