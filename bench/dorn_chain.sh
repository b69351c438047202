#!/usr/bin/env bash
# Issue 6's performance check: the full single-trial solve of the Dorn sprint (JA1_SCALED,
# 37 DOF, 92 MTUs, contact calibrated) as examples/dorn_continuation.sh makes it, timed end to
# end, with where the time goes (per stage: iterations, wall seconds, Ipopt's CPU seconds inside
# and outside our function evaluations) and the accuracy targets it is meant to meet.
#   bash bench/dorn_chain.sh [OUTPUT_DIR] [INTERVALS] [MODE STUDY.toml [ARGS...]]
#   defaults: runs/bench_dorn_chain, 15, track examples/dorn_sprint_track.toml
# The MTU polynomials are fitted once into OUTPUT_DIR/polynomials.txt (timed on their own: a
# model preprocessing step a user does once per model) unless SPRINTSIM_POLYNOMIALS names a file.
# Run it with nothing else on the machine: the wall time is the number (docs/benchmarks.md).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=$(realpath -m "${1:-runs/bench_dorn_chain}")
N=${2:-15}
shift $(( $# < 2 ? $# : 2 ))
TS=${TRACK_SPRINT:-build/track_sprint}
mkdir -p "$OUT"
poly=${SPRINTSIM_POLYNOMIALS:-$OUT/polynomials.txt}
if [ ! -f "$poly" ]; then
  t0=$(date +%s.%N)
  "$TS" fit-polynomials --model ../shared/data/dorn2012_sprint/model/JA1_SCALED.osim --output "$poly" > "$OUT/polynomials.log"
  echo "polynomials fitted in $(python3 -c "print(round($(date +%s.%N) - $t0, 1))") s: $poly"
fi
t0=$(date +%s.%N)
rc=0
SPRINTSIM_SET="--set contact.friction_smoothing=0.05 --set model.polynomials=\"$poly\" ${SPRINTSIM_SET:-}" \
  bash examples/dorn_continuation.sh "$OUT" "$N" "$@" > "$OUT/chain.log" 2>&1 || rc=$?
wall=$(python3 -c "print(round($(date +%s.%N) - $t0, 1))")
python3 - "$OUT" "$wall" "$rc" <<'EOF'
import json, pathlib, re, sys
out, wall, rc = pathlib.Path(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
print(f"{'stage':8} {'status':58} {'iter':>5} {'wall s':>8} {'Ipopt CPU s':>12} {'evaluations CPU s':>18}")
for stage in ("stage1", "stage2"):
    s = out / stage / "summary.json"
    if not s.exists():
        print(f"{stage:8} (no summary.json: see {out / 'chain.log'})")
        continue
    d = json.loads(s.read_text())
    log = (out / stage / "ipopt_log.txt").read_text()
    cpu = lambda what: float(re.search(what + r".*=\s*([0-9.]+)", log).group(1))
    print(f"{stage:8} {d['status'][:58]:58} {d['iterations']:5d} {d['wall_seconds']:8.1f} "
          f"{cpu('Total CPU secs in IPOPT'):12.1f} {cpu('Total CPU secs in NLP function evaluations'):18.1f}")
print(f"chain: {wall:.1f} s wall (both stages, the report included), exit status {rc}")
s = out / "stage2" / "summary.json"
if s.exists():
    d = json.loads(s.read_text())
    print(f"stage 2 converged: {d['converged']}; largest pelvis residual {d['max_pelvis_residual_bw']:.2g} BW")
    # The category RMSDs as track_sprint prints them (the last table of the chain's log: stage 2's).
    lines = [l for l in (out / "chain.log").read_text().splitlines() if re.match(r"trial \S+: pelvis angles", l)]
    for line in lines[-len(d["trials"]):]:
        print(line)
    print("targets: pelvis angles < 1 deg, translations < 0.5 cm, lower-limb angles < 2 deg, vertical GRF < 8 %, residual <= 1e-3 BW")
sys.exit(rc)
EOF
