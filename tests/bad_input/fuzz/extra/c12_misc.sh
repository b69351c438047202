. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
# degenerate data through track (nonfinite outputs?)
awk 'BEGIN{FS=OFS="\t"} NR>=8{$2=0;$4=0;$5=0;$6=0;$7=0;$8=0;$9=0;$10=0} {print}' $G >in/gz.mot; sed 's|<datafile>[^<]*<|<datafile>gz.mot<|' $X >in/gz.xml
st d_grf_vertical_only 's|^loads = "loads.xml"|loads = "gz.xml"|'; tk any d_grf_vertical_only
awk 'BEGIN{FS=OFS="\t"} NR>=8{for(i=2;i<=NF;i++) if(i!=6) $i=0} {print}' $K >in/kz.mot
st d_kin_constant 's|^kinematics = "kin.mot"|kinematics = "kz.mot"|'; tk any d_kin_constant
st d_weights_zero '' '[weights]\nkinematics_grf = 0\njoint_moments = 0\neffort = 0\nreserves = 0\ncontrols = 0'; tk any d_weights_zero
st d_margin_zero '' '[bounds]\nmargin = 0'; tk any d_margin_zero --set trial.0.kinematics='"kz.mot"'
st d_coords_all_zero '' '[weights]\ncoordinates = { pelvis_tilt = 0, pelvis_list = 0, pelvis_rotation = 0, pelvis_tx = 0, pelvis_ty = 0, pelvis_tz = 0, hip_flexion_r = 0, hip_adduction_r = 0, hip_rotation_r = 0, knee_angle_r = 0, ankle_angle_r = 0, hip_flexion_l = 0, hip_adduction_l = 0, hip_rotation_l = 0, knee_angle_l = 0, ankle_angle_l = 0, lumbar_extension = 0, lumbar_bending = 0, lumbar_rotation = 0 }'; tk any d_coords_all_zero
st d_drag_on '' '[effects.drag]\nenabled = true\nwind = 50\ndrag_coefficient = 0'; tk any d_drag_on
st d_guess_so 's|^max_iterations = 0|max_iterations = 0\ninitial_guess = "static-optimization"|'; tk any d_guess_so
st d_guess_paper 's|^max_iterations = 0|max_iterations = 0\ninitial_guess = "paper"|'; tk any d_guess_paper
st d_iter3 's|^max_iterations = 0|max_iterations = 3|'; tk any d_iter3
# id / ik options
run any cli i_cutoff_huge id --model $M --kinematics $K --cutoff 1e6 --output out/i_cutoff_huge/x.sto
run any cli i_cutoff_tiny id --model $M --kinematics $K --cutoff 1e-300 --output out/i_cutoff_tiny/x.sto
run bad cli i_cutoff_word id --model $M --kinematics $K --cutoff 6Hz --output out/i_cutoff_word/x.sto
run bad cli i_lock_twice ik --model $M --markers $T --output out/i_lock_twice/x.mot --lock lumbar_bending=1 --lock lumbar_bending=2
run any cli i_lock_huge ik --model $M --markers $T --output out/i_lock_huge/x.mot --lock pelvis_tx=1e8
run bad cli i_lock_nl ik --model $M --markers $T --output out/i_lock_nl/x.mot --lock $'lumbar\nbending=1'
run bad cli i_lock_long ik --model $M --markers $T --output out/i_lock_long/x.mot --lock "$(printf 'L%.0s' {1..3000})=1"
run bad cli i_unknown_opt_long ik --model $M --markers $T --output out/i_unknown_opt_long/x.mot "--$(printf 'o%.0s' {1..3000})"
run bad cli i_unknown_cmd_long "$(printf 'c%.0s' {1..3000})"
run bad cli i_model_path_long model-info "in/$(printf 'p%.0s' {1..3000}).osim"
printf 'RASI 1\nRASI 2\n' >in/w_dup.txt; run bad cli i_weights_dup ik --model $M --markers $T --output out/i_weights_dup/x.mot --weights in/w_dup.txt
printf '# c\r\nRASI\t2\r\n\r\n' >in/w_crlf.txt; run any cli i_weights_crlf ik --model $M --markers $T --output out/i_weights_crlf/x.mot --weights in/w_crlf.txt
printf '' >in/w_empty.txt; run any cli i_weights_empty ik --model $M --markers $T --output out/i_weights_empty/x.mot --weights in/w_empty.txt
printf 'RASI 1 2\n' >in/w_three.txt; run bad cli i_weights_three ik --model $M --markers $T --output out/i_weights_three/x.mot --weights in/w_three.txt
printf "$(printf 'M%.0s' {1..3000}) 1\n" >in/w_long.txt; run bad cli i_weights_long ik --model $M --markers $T --output out/i_weights_long/x.mot --weights in/w_long.txt
run any cli i_ik_start_neg ik --model $M --markers $T --output out/i_ik_start_neg/x.mot --start -1e300
run bad cli i_id_scan_window id --model $M --kinematics $K --loads $X --cutoff 6 --output out/i_id_scan_window/x.sto --scan-grf-offset 0.05 --start 0.1 --end 0.1
run any cli i_id_scan_ok id --model $M --kinematics $K --loads $X --cutoff 6 --output out/i_id_scan_ok/x.sto --scan-grf-offset 0.02:0.005 --start 0.1 --end 0.3
run any mi mi_json_weird model-info in/e_xxe.osim --json
run any mi mi_json_huge model-info in/e_huge_chain.osim --json
