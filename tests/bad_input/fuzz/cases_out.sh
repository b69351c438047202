#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"; M=in/model.osim; K=in/kin.mot; T=in/markers.trc
rm -rf in/run_copy2; cp -r out/misc_base/run in/run_copy2
run bad out out_report_output_is_input report in/run_copy2 --output in/run_copy2
rm -rf in/synth_ro2; mkdir -p in/synth_ro2; chmod 555 in/synth_ro2
run bad out out_synth_output_readonly synth --phase max-velocity --output in/synth_ro2/sub --intervals 6 --tracking-intervals 2 --set solver.max_iterations=0 --model $M
