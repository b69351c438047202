#!/usr/bin/env bash
# Issue 7's first check as one command: the truth model, nothing withheld, tracks a bundled
# synthetic trial at the level of the lab's added noise (docs/synthetic.md §7).
#   bash examples/synthetic_noise_level.sh [OUT] [TRIAL]
#   (defaults: runs/noise_level, early_acceleration; TRIAL a name under data/trials/)
# 1. The trial's truth solve again from its seed (truth.toml: phase, seed, truth mesh, the truth
#    study's overrides) into OUT/synth, on one thread as scripts/make_trials.sh runs it, and a
#    check that the lab files it writes are the bundled ones byte for byte (so the solution it
#    leaves in OUT/synth/truth/stage2 is the bundled trial's truth).
# 2. The bundled study_truth.toml tracked on the truth's mesh with the kinematics/GRF weight
#    w1 = 10 (the paper's 0.1 leaves the optimum off the truth by the effort and control terms'
#    gradients, which shrink as 1/w1), started from that solution (its trial renamed), with the
#    monotone barrier from 1e-4, and the bounds on q, v, v̇ widened to 3 × the data's range
#    beyond it (bounds.margin = 3): the study's bounds come from the lab's filtered kinematics,
#    whose accelerations are smaller than the truth's (max_velocity_2: MTP v̇ up to 11,464 rad/s²
#    against a bound of 2,435), and a start clipped to them is far from feasible (inf_pr 3.3).
# 3. The RMSDs printed beside the lab's noise.
# Measured here: about 55 min on one core (29 min for 1, 24 min for 2). A folder OUT/synth that
# holds a truth solve already is reused (its lab files are still checked). SPRINTSIM_SET: further
# --set arguments for the tracking solve.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/noise_level}
TRIAL=${2:-early_acceleration}
DIR=data/trials/$TRIAL
[ -f "$DIR/truth.toml" ] || { echo "synthetic_noise_level: $DIR/truth.toml not found (expected a bundled trial's name)" >&2; exit 2; }
mkdir -p "$OUT"
ABS_OUT=$(cd "$OUT" && pwd)
export OMP_NUM_THREADS=1
# The synth command of the trial, from its truth file.
mapfile -t SYNTH < <(.venv/bin/python - "$DIR/truth.toml" <<'PY'
import sys, tomllib
t = tomllib.load(open(sys.argv[1], "rb"))
print(t["phase"]); print(t["seed"]); print(t["truth_mesh_intervals"])
for o in t.get("truth_study_overrides", []): print(o)
PY
)
ARGS=(--phase "${SYNTH[0]}" --seed "${SYNTH[1]}" --intervals "${SYNTH[2]}")
for o in "${SYNTH[@]:3}"; do ARGS+=(--set "$o"); done
TRACKING=$(sed -n 's/^intervals = \([0-9]*\)/\1/p' "$DIR/study.toml" | head -n 1)
if [ -f "$OUT/synth/truth/stage2/solution.csv" ]; then
  echo "== 1. truth solve: reusing $OUT/synth (delete it to solve again)"
else
  echo "== 1. truth solve: track_sprint synth ${ARGS[*]} --tracking-intervals $TRACKING"
  build/track_sprint synth "${ARGS[@]}" --tracking-intervals "$TRACKING" --output "$OUT/synth" --force \
    > "$OUT/synth.log" 2>&1 || { tail -n 20 "$OUT/synth.log" >&2; echo "synthetic_noise_level: the truth solve failed (log: $OUT/synth.log)" >&2; exit 1; }
fi
for f in sprint_kinematics.mot sprint_grf.mot sprint_emg.csv; do
  cmp -s "$OUT/synth/$f" "$DIR/$f" || { echo "synthetic_noise_level: $OUT/synth/$f differs from the bundled $DIR/$f: this build does not regenerate the trial's truth" >&2; exit 1; }
done
echo "   the lab files equal the bundled ones"
mkdir -p "$OUT/truth_solution"
sed 's/@truth\./@sprint./' "$OUT/synth/truth/stage2/solution.csv" > "$OUT/truth_solution/solution.csv"
echo "== 2. tracking $DIR/study_truth.toml on ${SYNTH[2]} intervals, w1 = 10, from the truth"
rc=0
build/track_sprint track "$DIR/study_truth.toml" --output "$OUT/track" --force --no-report \
  --set "trial.0.intervals=${SYNTH[2]}" --set weights.kinematics_grf=10.0 \
  --set "solver.warm_start=\"$ABS_OUT/truth_solution\"" --set 'solver.mu_strategy="monotone"' \
  --set solver.ipopt.mu_init=1e-4 --set solver.ipopt.bound_push=1e-8 --set solver.ipopt.bound_frac=1e-8 \
  --set bounds.margin=3.0 ${SPRINTSIM_SET:-} > "$OUT/track.log" 2>&1 || rc=$?
tail -n 3 "$OUT/track.log"
echo "== 3. RMSD against the lab's record, and the lab's noise"
.venv/bin/python - "$OUT/track/summary.json" "$DIR/truth.toml" <<'PY'
import json, sys, tomllib
s = json.load(open(sys.argv[1]))
lab = tomllib.load(open(sys.argv[2], "rb"))["lab"]
t = next(iter(s["trials"].values()))
g = dict(t["categories"])
r = t["rmsd"]
g.update({k: r[k] for k in ("grf.fy_percent", "grf.fy_bw") if k in r})
print(f"converged {s['converged']}, {s['iterations']} iterations, {s['wall_seconds']:.0f} s")
for k, v in sorted(g.items()):
    print(f"  {k:28s} {v:.4f}")
print(f"  lab noise: angles {lab['noise_angle_deg']} deg, translations {100 * lab['noise_translation_m']:.2f} cm, "
      f"forces {lab['noise_force_n']} N (sigma)")
PY
exit $rc
