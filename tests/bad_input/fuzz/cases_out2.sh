#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"; M=in/model.osim; K=in/kin.mot; T=in/markers.trc
ln -f in/kin.mot in/kin_hard.mot
run bad out out_id_hardlink id --model $M --kinematics $K --cutoff 6 --output in/kin_hard.mot
ln -f in/model.osim in/model_hard.osim; run bad out out_ik_output_is_model_hardlink ik --model $M --markers $T --output in/model_hard.osim
run bad out out_ik_output_model_hardlink2 ik --model $M --markers $T --output in/model_hard.osim
ln -sfn ../in/kin.mot in/kin_rel_link.mot
run bad out out_id_marker_errors_link ik --model $M --markers $T --output out/out_id_marker_errors_link/a.mot --marker-errors in/kin_rel_link.mot
ln -sfn markers.trc in/dangling_to_input
run bad out out_ik_output_symlink_trc ik --model $M --markers in/dangling_to_input --output in/markers.trc
run bad out out_id_output_is_loads id --model $M --kinematics $K --loads in/loads.xml --cutoff 6 --output in/loads.xml
run bad out out_id_output_grf_via_link id --model $M --kinematics $K --loads in/loads.xml --cutoff 6 --output in/../in//grf.mot
run bad out out_fit_output_is_poly_input fit-polynomials --model in/sprinter.osim --output in/sprinter.osim --samples 20
run bad out out_ik_output_is_dir_slash ik --model $M --markers $T --output in/folder/
run bad out out_ik_output_missing_parent ik --model $M --markers $T --output in/nodir/x.mot
run bad out out_ik_output_dev_null ik --model $M --markers $T --output /dev/null
run bad out out_ik_output_dev_full ik --model $M --markers $T --output /dev/full
run bad out out_ik_output_proc ik --model $M --markers $T --output /proc/self/status
# run folder collisions with study inputs
mkdir -p in/rf; cp in/kin.mot in/grf.mot in/loads.xml in/model.osim in/rf/
cat > in/rf/study.toml <<T
[model]
file = "model.osim"
muscles = false
[contact]
calibrate = []
[solver]
max_iterations = 0
[[trial]]
name = "demo"
kinematics = "kin.mot"
loads = "loads.xml"
intervals = 4
T
run bad out out_track_output_is_study_folder track in/rf/study.toml --output in/rf --force --no-report
run bad out out_track_output_is_study_folder_link track in/rf/study.toml --output in/selflink/rf/. --force --no-report
# layout named like the run folder's contact_layout.xml
mkdir -p in/rl; timeout -k 5 60 $TS track in/s3_base.toml --output out/layout_src --no-report >/dev/null 2>&1; cp out/layout_src/contact_layout.xml in/rl/contact_layout.xml
sed "s|^calibrate = \[\]|calibrate = []\nlayout = \"rl/contact_layout.xml\"|" in/s3_base.toml >in/s4_layout_in_run.toml
run bad out out_track_layout_in_run_folder track in/s4_layout_in_run.toml --output in/rl --force --no-report
# warm start from the run folder being replaced
mkdir -p in/wr; cp -r out/misc_base/run/. in/wr/
sed "s|^max_iterations = 0|max_iterations = 0\nwarm_start = \"wr\"|" in/s3_base.toml >in/s4_warm_same.toml
run bad out out_track_warm_from_output_folder track in/s4_warm_same.toml --output in/wr --force --no-report
sed "s|^max_iterations = 0|max_iterations = 0\nwarm_start = \"wr/solution.csv\"|" in/s3_base.toml >in/s4_warm_same2.toml
run bad out out_track_warm_csv_in_output_folder track in/s4_warm_same2.toml --output in/wr --force --no-report
# validate --parameters inside output folder
run bad out out_validate_params_in_output validate in/s3_base.toml --parameters in/wr/parameters.toml --output in/wr --force --no-report
run bad out out_validate_params_missing validate in/s3_base.toml --parameters in/none.toml --output out/out_validate_params_missing/o --no-report
printf '[contact]\nstiffness = nan\n' >in/params_nan.toml
run bad out out_validate_params_nan validate in/s3_base.toml --parameters in/params_nan.toml --output out/out_validate_params_nan/o --no-report
printf 'garbage = = =\n' >in/params_bad.toml
run bad out out_validate_params_bad validate in/s3_base.toml --parameters in/params_bad.toml --output out/out_validate_params_bad/o --no-report
# id --start/--end ignored?
run bad cli cli_id_start_outside id --model $M --kinematics $K --cutoff 6 --output out/cli_id_start_outside/x.sto --start 100
run bad cli cli_id_end_neg id --model $M --kinematics $K --cutoff 6 --output out/cli_id_end_neg/x.sto --end -5
run bad cli cli_id_start_nan id --model $M --kinematics $K --cutoff 6 --output out/cli_id_start_nan/x.sto --start nan
run bad cli cli_ik_end_nan ik --model $M --markers $T --output out/cli_ik_end_nan/x.mot --end nan
