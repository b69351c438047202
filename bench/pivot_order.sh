#!/usr/bin/env bash
# Ipopt's own time (the KKT factorisations, MUMPS) by MUMPS ordering, on one study:
#   bash bench/pivot_order.sh STUDY.toml INTERVALS ITERATIONS ORDER... [-- --set KEY=VALUE ...]
# e.g. bash bench/pivot_order.sh examples/dorn_sprint_track.toml 10 8 6 0 3 6 0 3
# ORDER is mumps_pivot_order (0 AMD, 2 AMF, 3 SCOTCH, 4 PORD, 6 QAMD, 7 automatic). Each run
# goes to a temporary folder; prints Ipopt's CPU seconds without and within the function
# evaluations (from ipopt_log.txt). Orders given twice or interleaved show the noise.
set -euo pipefail
cd "$(dirname "$0")/.."
study=$1 intervals=$2 iterations=$3
shift 3
orders=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do orders+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for o in "${orders[@]}"; do
  build/track_sprint track "$study" --output "$tmp/run" --force --set "trial.0.intervals=$intervals" \
    --set "solver.max_iterations=$iterations" --set "solver.ipopt={mumps_pivot_order = $o}" "$@" > "$tmp/log" 2>&1 || true
  ipopt=$(grep -h 'Total CPU secs in IPOPT' "$tmp/run/ipopt_log.txt" | awk -F= '{print $2}' | tr -d ' ')
  evals=$(grep -h 'Total CPU secs in NLP function' "$tmp/run/ipopt_log.txt" | awk -F= '{print $2}' | tr -d ' ')
  echo "mumps_pivot_order $o: ${intervals} intervals, ${iterations} iterations: Ipopt ${ipopt} s, function evaluations ${evals} s"
done
