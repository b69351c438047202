#!/usr/bin/env bash
# The raw material of the gap diagnosis on a bundled synthetic trial (issue 7, docs/synthetic.md):
# track data/trials/max_velocity_1 with the truth model, nothing withheld, then with drag withheld,
# and print the pelvis and horizontal-GRF RMSDs of both.
#   bash examples/synthetic_drag.sh [OUT] [TRIAL]      (defaults: runs/synthetic_drag, max_velocity_1)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/synthetic_drag}
TRIAL=data/trials/${2:-max_velocity_1}
mkdir -p "$OUT"
for s in truth no_drag; do
  build/track_sprint track "$TRIAL/study_$s.toml" --output "$OUT/$s" --force --no-report > "$OUT/$s.log" 2>&1 || true
done
.venv/bin/python - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
keys = ["q.pelvis_tx_cm", "q.pelvis_ty_cm", "q.pelvis_tilt_deg", "grf.fx_bw", "grf.fx_percent", "grf.fy_percent"]
print(f"{'':24s}{'truth (drag on)':>18s}{'drag withheld':>18s}")
runs = {s: json.load(open(f"{out}/{s}/summary.json")) for s in ("truth", "no_drag")}
for s, r in runs.items():
    print(f"  {s}: converged {r['converged']}, {r['iterations']} iterations, {r['wall_seconds']:.0f} s")
for k in keys:
    v = [next(iter(r["trials"].values()))["rmsd"].get(k) for r in runs.values()]
    print(f"{k:24s}" + "".join(f"{x:18.4f}" if x is not None else f"{'-':>18s}" for x in v))
PY
