#!/usr/bin/env bash
# The raw material of the gap diagnosis on a bundled synthetic trial (issue 7, docs/synthetic.md):
# track data/trials/max_velocity_1 with the truth model, nothing withheld, then with drag withheld,
# and print the pelvis and horizontal-GRF RMSDs of both. The two solves run side by side; then
# the drag-withheld study once more, warm-started from the truth model's solution (no_drag_ws):
# the problem has more than one local optimum, and only solutions in one basin compare the effect.
#   bash examples/synthetic_drag.sh [OUT] [TRIAL|SYNTH_FOLDER] [INTERVALS]
#   (defaults: runs/synthetic_drag, max_velocity_1, 10; the study files' 5 intervals cannot
#   resolve a stance of 75-100 ms well enough to see a 20 N drag force)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/synthetic_drag}
TRIAL=${2:-max_velocity_1}
[ -d "$TRIAL" ] || TRIAL=data/trials/$TRIAL   # a bundled trial's name, or a synth folder
N=${3:-10}
mkdir -p "$OUT"
ABS_OUT=$(cd "$OUT" && pwd)
for s in truth no_drag; do
  build/track_sprint track "$TRIAL/study_$s.toml" --output "$OUT/$s" --force --no-report \
    --set "trial.0.intervals=$N" > "$OUT/$s.log" 2>&1 &
done
wait
build/track_sprint track "$TRIAL/study_no_drag.toml" --output "$OUT/no_drag_ws" --force --no-report \
  --set "trial.0.intervals=$N" --set "solver.warm_start=\"$ABS_OUT/truth\"" > "$OUT/no_drag_ws.log" 2>&1 || true
.venv/bin/python - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
keys = ["q.pelvis_tx_cm", "q.pelvis_ty_cm", "q.pelvis_tilt_deg", "grf.fx_bw", "grf.fx_percent", "grf.fy_percent",
        "q.hip_flexion_r_deg", "q.knee_angle_r_deg"]
names = ("truth", "no_drag", "no_drag_ws")
print(f"{'':24s}{'truth (drag on)':>18s}{'drag withheld':>18s}{'withheld, warm':>18s}")
runs = {s: json.load(open(f"{out}/{s}/summary.json")) for s in names}
for s, r in runs.items():
    print(f"  {s}: converged {r['converged']}, {r['iterations']} iterations, {r['wall_seconds']:.0f} s, objective {r['objective']:.4f}")
for k in keys:
    v = [next(iter(r["trials"].values()))["rmsd"].get(k) for r in runs.values()]
    print(f"{k:24s}" + "".join(f"{x:18.4f}" if x is not None else f"{'-':>18s}" for x in v))
PY
