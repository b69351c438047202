#!/usr/bin/env bash
# re-runs the failures found, on the current build
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
RES=$FUZZ/confirm.tsv; : >$RES
cd "$W"; M=in/model.osim; K=in/kin.mot; T=in/markers.trc
rm -rf out/c_*
run bad mot c_ankle_1e300 id --model $M --kinematics in/m_knee_1e300.mot --cutoff 6 --output out/c_ankle_1e300/id.sto
run bad mot c_tx_1e300 id --model $M --kinematics in/m_tx_1e300.mot --cutoff 6 --output out/c_tx_1e300/id.sto
run bad osim c_translation_1e300 id --model in/h_translation_1e300.osim --kinematics $K --loads in/loads.xml --cutoff 6 --output out/c_translation_1e300/id.sto
run bad osim c_marker_1e300 ik --model in/h_marker_1e300.osim --markers $T --output out/c_marker_1e300/ik.mot --marker-errors out/c_marker_1e300/e.sto
run bad trc c_trc_marker_1e300 ik --model $M --markers in/h_marker.trc --output out/c_trc_marker_1e300/ik.mot --marker-errors out/c_trc_marker_1e300/e.sto
run bad toml c_height_1e308 track in/s2_height_1e308.toml --no-report --output out/c_height_1e308/run
run bad toml c_margin_1e308 track in/s2_margin_huge.toml --no-report --output out/c_margin_1e308/run
run bad toml c_kin_cutoff_tiny track in/s3_base.toml --output out/c_kin_cutoff_tiny/run --no-report --set trial.0.kinematics_cutoff=1e-300
run bad toml c_grf_cutoff_tiny track in/s3_base.toml --output out/c_grf_cutoff_tiny/run --no-report --set trial.0.grf_cutoff=1e-300
run bad toml c_intervals_1 track in/s3_base.toml --output out/c_intervals_1/run --no-report --set trial.0.intervals=1
run bad warm c_warm_huge track in/s3_warm_huge.toml --output out/c_warm_huge/run --no-report
run bad cd c_cd_warm_huge check-derivatives in/s3_warm_huge.toml --output out/c_cd_warm_huge/o --set trial.0.intervals=2
run bad cd c_cd_directions_huge check-derivatives in/s3_base.toml --output out/c_cd_directions_huge/o --directions 1000000000
run bad report c_report_bad_json report in/r_badjson --output out/c_report_bad_json/rep
run bad report c_report_trunc report in/r_trunc --output out/c_report_trunc/rep
run bad report c_report_out_file report in/run_copy --output in/kin.mot
run bad toml c_longkey track in/s_longkey.toml --no-report
run bad toml c_name_newline track in/s_name_newline.toml --no-report
run bad toml c_cutoff_nyquist track in/s_cutoff_nyquist.toml --no-report
run bad toml c_cal_unknown track in/s2_cal_unknown.toml --no-report --output out/c_cal_unknown/run
run bad toml c_ipopt_unknown track in/s2_ipopt_unknown.toml --no-report --output out/c_ipopt_unknown/run
run bad toml c_stiff_huge track in/s2_stiff_huge.toml --no-report --output out/c_stiff_huge/run
run bad poly c_poly_dup track in/p_pl_dup_muscle.toml --no-report --output out/c_poly_dup/run
run bad poly c_poly_missing track in/p_pl_missing_muscle.toml --no-report --output out/c_poly_missing/run
run bad poly c_poly_errors_nan track in/p_pl_errors_nan.toml --no-report --output out/c_poly_errors_nan/run
run bad fit c_fit_dup_muscle fit-polynomials --model in/o_mus_dup.osim --output out/c_fit_dup_muscle/p.txt --samples 20 --validation-samples 5 --max-order 1
run bad fit c_fit_fmax_neg fit-polynomials --model in/o_mus_fmax_neg.osim --output out/c_fit_fmax_neg/p.txt --samples 20
run bad osim c_mi_fmax_neg model-info in/o_mus_fmax_neg.osim
run bad osim c_mi_dup_joint model-info in/o_dup_joint.osim
run bad osim c_mi_dup_marker model-info in/o_dup_marker.osim
run bad osim c_mi_unknown_function model-info in/o_unknown_function.osim
run bad osim c_mi_range_reversed model-info in/o_range_reversed.osim
run bad trc c_trc_dup_label ik --model $M --markers in/t_dup_marker_label.trc --output out/c_trc_dup_label/ik.mot
run bad trc c_trc_all_nan ik --model $M --markers in/t_all_nan.trc --output out/c_trc_all_nan/ik.mot
run bad trc c_ik_start_after_end ik --model $M --markers $T --output out/c_ik_start_after_end/ik.mot --start 0.5 --end 0.1
run bad trc c_ik_weights_unknown ik --model $M --markers $T --output out/c_ik_weights_unknown/ik.mot --weights in/w_unknown.txt
run bad cli c_id_start_nan id --model $M --kinematics $K --cutoff 6 --output out/c_id_start_nan/x.sto --start nan
run bad cli c_id_start_after_end id --model $M --kinematics $K --cutoff 6 --output out/c_id_start_after_end/x.sto --start 0.5 --end 0.1
run bad xml c_xml_dup_force id --model $M --kinematics $K --loads in/x_dup_force.xml --cutoff 6 --output out/c_xml_dup_force/id.sto
run bad synth c_synth_set_unknown synth --phase max-velocity --output out/c_synth_set_unknown/o --intervals 6 --tracking-intervals 2 --set no.such=1 --model $M
run bad synth c_synth_poly_missing synth --phase max-velocity --output out/c_synth_poly_missing/o --polynomials in/none.txt --intervals 6 --tracking-intervals 2 --set solver.max_iterations=0 --model $M
run bad synth c_synth_model_nan synth --phase max-velocity --output out/c_synth_model_nan/o --intervals 6 --tracking-intervals 2 --set solver.max_iterations=0 --model in/o_masscenter_nan.osim
run bad demo c_demo_nomarkers demo --output out/c_demo_nomarkers/o --model in/d_nomarkers.osim
run bad mot c_time_huge_msg id --model $M --kinematics in/m_time_huge.mot --cutoff 6 --output out/c_time_huge_msg/id.sto
