#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"; M=in/model.osim; K=in/kin.mot; T=in/markers.trc
RUN=out/misc_base/run
# ---------- report ----------
cp -r $RUN in/run_copy
run bad report report_missing report in/norun
run bad report report_file report in/kin.mot
run bad report report_emptydir report in/folder
mkdir -p in/r_nosum; cp $RUN/*.mot in/r_nosum/; run bad report report_no_summary report in/r_nosum
mkdir -p in/r_badjson; cp -r $RUN/. in/r_badjson/; echo '{"converged": tru' >in/r_badjson/summary.json; run bad report report_bad_json report in/r_badjson
mkdir -p in/r_nanmot; cp -r $RUN/. in/r_nanmot/; awk 'BEGIN{FS=OFS="\t"} NR==9{$3="nan"} {print}' $RUN/demo_kinematics.mot >in/r_nanmot/demo_kinematics.mot; run bad report report_nan_kin report in/r_nanmot --output out/report_nan_kin/rep
mkdir -p in/r_trunc; cp -r $RUN/. in/r_trunc/; head -c 300 $RUN/demo_grf.mot >in/r_trunc/demo_grf.mot; run bad report report_trunc_grf report in/r_trunc --output out/report_trunc_grf/rep
run bad report report_output_is_input report in/run_copy --output in/run_copy
run bad report report_output_file report in/run_copy --output in/kin.mot
run bad report report_output_is_summary report in/run_copy --output in/run_copy/summary.json
# ---------- synth ----------
SY="--intervals 6 --tracking-intervals 2 --set solver.max_iterations=0 --model $M"
run bad synth synth_phase_bad synth --phase warp --output out/synth_phase_bad/o $SY
run bad synth synth_no_phase synth --output out/synth_no_phase/o $SY
run bad synth synth_intervals_0 synth --phase max-velocity --output out/synth_intervals_0/o --intervals 0 --tracking-intervals 2 --set solver.max_iterations=0 --model $M
run bad synth synth_intervals_neg synth --phase max-velocity --output out/synth_intervals_neg/o --intervals -6 --tracking-intervals 2 --set solver.max_iterations=0 --model $M
run bad synth synth_tracking_0 synth --phase max-velocity --output out/synth_tracking_0/o --intervals 6 --tracking-intervals 0 --set solver.max_iterations=0 --model $M
run bad synth synth_seed_word synth --phase max-velocity --output out/synth_seed_word/o --seed abc $SY
run bad synth synth_seed_neg synth --phase max-velocity --output out/synth_seed_neg/o --seed -1 $SY
run bad synth synth_seed_huge synth --phase max-velocity --output out/synth_seed_huge/o --seed 99999999999999999999999 $SY
run bad synth synth_poly_missing synth --phase max-velocity --output out/synth_poly_missing/o --polynomials in/none.txt $SY
run bad synth synth_poly_garbage synth --phase max-velocity --output out/synth_poly_garbage/o --polynomials in/kin.mot $SY
run bad synth synth_set_bad synth --phase max-velocity --output out/synth_set_bad/o --intervals 6 --tracking-intervals 2 --set solver.max_iterations=nan --model $M
run bad synth synth_set_unknown synth --phase max-velocity --output out/synth_set_unknown/o --intervals 6 --tracking-intervals 2 --set no.such=1 --model $M
run bad synth synth_model_nan synth --phase max-velocity --output out/synth_model_nan/o --intervals 6 --tracking-intervals 2 --set solver.max_iterations=0 --model in/o_masscenter_nan.osim
run bad synth synth_output_file synth --phase max-velocity --output in/kin.mot $SY
mkdir -p in/synth_ro; chmod 555 in/synth_ro; run bad synth synth_output_readonly synth --phase max-velocity --output in/synth_ro/sub $SY
run bad synth synth_output_ro_dir synth --phase max-velocity --output in/synth_ro $SY
ln -sfn . in/selflink; run bad synth synth_output_via_symlink synth --phase max-velocity --output in/selflink --force $SY
mkdir -p in/sy2; cp $M in/sy2/m.osim; ln -sfn sy2 in/sy2link; run bad synth synth_model_inside_via_symlink synth --phase max-velocity --output in/sy2link --force --intervals 6 --tracking-intervals 2 --set solver.max_iterations=0 --model in/sy2/m.osim
run bad synth synth_model_inside_trailing_slash synth --phase max-velocity --output in/sy2/ --force --intervals 6 --tracking-intervals 2 --set solver.max_iterations=0 --model in/sy2//./m.osim
# ---------- demo ----------
run bad demo demo_model_missing demo --output out/demo_model_missing/o --model in/none.osim
run bad demo demo_model_bad demo --output out/demo_model_bad/o --model in/o_spline_one_point.osim
run bad demo demo_model_nomarkers demo --output out/demo_model_nomarkers/o --model in/o_no_coordinates.osim
sed 's|<MarkerSet name="markerset"><objects>.*||' $M >/dev/null
python3 - <<'P'
import re
s=open('in/model.osim').read()
s=re.sub(r'<MarkerSet name="markerset"><objects>.*</objects></MarkerSet>','',s,flags=re.S)
open('in/d_nomarkers.osim','w').write(s)
P
run bad demo demo_model_nomarkers2 demo --output out/demo_model_nomarkers2/o --model in/d_nomarkers.osim
run bad demo demo_model_sprinter_no_calcn demo --output out/demo_model_sprinter_no_calcn/o --model in/o_mus_bad_frame.osim
run bad demo demo_output_file demo --output in/kin.mot --model $M
run bad demo demo_output_is_model_parent demo --output in --model $M --force
run bad demo demo_output_via_symlink demo --output in/selflink --model $M --force
mkdir -p in/dm; cp $M in/dm/m.osim; ln -sfn dm in/dmlink
run bad demo demo_model_inside_via_link demo --output in/dmlink --model in/dm/m.osim --force
run bad demo demo_output_readonly demo --output in/synth_ro --model $M --force
run any demo demo_twice_noforce demo --output out/demo_twice/o --model $M
run bad demo demo_twice_noforce2 demo --output out/demo_twice/o --model $M
run bad demo demo_unknown_opt demo --outptu x
# ---------- check-derivatives ----------
CD=in/s3_base.toml
run any cd cd_base check-derivatives $CD --output out/cd_base/o --set trial.0.intervals=2
run bad cd cd_directions_0 check-derivatives $CD --output out/cd_directions_0/o --directions 0
run bad cd cd_directions_neg check-derivatives $CD --output out/cd_directions_neg/o --directions -3
run bad cd cd_directions_huge check-derivatives $CD --output out/cd_directions_huge/o --directions 1000000000
run bad cd cd_directions_word check-derivatives $CD --output out/cd_directions_word/o --directions x
run bad cd cd_set_bad check-derivatives $CD --output out/cd_set_bad/o --set trial.0.intervals=-1
run bad cd cd_missing_study check-derivatives in/none.toml --output out/cd_missing_study/o
run bad cd cd_output_file check-derivatives $CD --output in/kin.mot
run bad cd cd_output_in_folder check-derivatives $CD --output in
run bad cd cd_study_bad check-derivatives in/s_random.toml --output out/cd_study_bad/o
run bad cd cd_warm_huge check-derivatives in/s3_warm_huge.toml --output out/cd_warm_huge/o --set trial.0.intervals=2
# ---------- fit-polynomials / model-info options ----------
run bad fit fit_pose_unknown fit-polynomials --model in/sprinter.osim --output out/fit_pose_unknown/p.txt --samples 20 --pose nosuch=1
run bad fit fit_pose_nan fit-polynomials --model in/sprinter.osim --output out/fit_pose_nan/p.txt --samples 20 --pose hip_flexion_r=nan
run bad fit fit_seed_word fit-polynomials --model in/sprinter.osim --output out/fit_seed_word/p.txt --seed x
run bad fit fit_max_order_huge fit-polynomials --model in/sprinter.osim --output out/fit_max_order_huge/p.txt --max-order 1000
run bad fit fit_report_is_model fit-polynomials --model in/sprinter.osim --output out/fit_report_is_model/p.txt --report in/sprinter.osim --samples 20
run bad fit fit_report_same fit-polynomials --model in/sprinter.osim --output out/fit_report_same/p.txt --report out/fit_report_same/./p.txt --samples 20
run bad fit fit_output_dir fit-polynomials --model in/sprinter.osim --output in/folder --samples 20
run bad fit fit_nomuscles fit-polynomials --model in/model.osim --output out/fit_nomuscles/p.txt
run bad fit fit_strength_neg fit-polynomials --model in/sprinter.osim --output out/fit_strength_neg/p.txt --strength-scale -1
run bad mi mi_json_bad model-info in/model.osim --json=yes
run bad mi mi_two_models model-info in/model.osim in/model.osim
run bad mi mi_noarg model-info
run bad cli cli_no_command
run bad cli cli_unknown_command frobnicate
run bad cli cli_empty_command ""
run any cli cli_trailing_dash ik --model $M --markers $T --output out/cli_trailing_dash/x.mot --
run bad cli cli_id_cutoff_missing id --model $M --kinematics $K --output out/cli_id_cutoff_missing/x.sto
run bad cli cli_id_start_word id --model $M --kinematics $K --cutoff 6 --output out/cli_id_start_word/x.sto --start abc
run bad cli cli_id_scan_step0 id --model $M --kinematics $K --loads in/loads.xml --cutoff 6 --output out/cli_id_scan_step0/x.sto --scan-grf-offset 0.01:0
run bad cli cli_id_scan_neg id --model $M --kinematics $K --loads in/loads.xml --cutoff 6 --output out/cli_id_scan_neg/x.sto --scan-grf-offset -0.01
run bad cli cli_id_scan_huge id --model $M --kinematics $K --loads in/loads.xml --cutoff 6 --output out/cli_id_scan_huge/x.sto --scan-grf-offset 1000:0.000001
run bad cli cli_id_start_after_end id --model $M --kinematics $K --cutoff 6 --output out/cli_id_start_after_end/x.sto --start 0.5 --end 0.1
