#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"
# st NAME: in/NAME.toml from base with the body read from stdin replacing sections; uses $W/out/toml_NAME/run
base() { # base NAME [model-extra] [trial-extra] [top-extra]
cat <<T
$4
[model]
file = "model.osim"
muscles = false
$2

[contact]
calibrate = []

[solver]
max_iterations = 0

[output]
folder = "$W/out/toml_$1/run"

[[trial]]
name = "demo"
kinematics = "kin.mot"
loads = "loads.xml"
intervals = 4
$3
T
}
mk() { # mk NAME MODEL_EXTRA TRIAL_EXTRA [TOP]: writes in/s_NAME.toml only (a sed and a run follow)
  base "$1" "$2" "$3" "${4:-}" >in/s_$1.toml
}
tc() { # tc MODE NAME MODEL_EXTRA TRIAL_EXTRA [TOP] [-- extra args]
  local mode=$1 n=$2; base "$n" "$3" "$4" "${5:-}" >in/s_$n.toml; shift 5 2>/dev/null || shift $#
  run $mode toml toml_$n track in/s_$n.toml --no-report "$@"
}
mk model_file_int 'file2 = 1' '' ; sed -i 's/^file = "model.osim"/file = 3/' in/s_model_file_int.toml; run bad toml toml_model_file_int track in/s_model_file_int.toml --no-report
mk muscles_str '' '' ; sed -i 's/^muscles = false/muscles = "no"/' in/s_muscles_str.toml; run bad toml toml_muscles_str track in/s_muscles_str.toml --no-report
tc bad strength_neg 'strength_scale = -2' ''
tc bad strength_str 'strength_scale = "2"' ''
tc bad height_zero 'height = 0' ''
tc bad height_huge 'height = 1e308' ''
tc bad pzl_out 'passive_zero_length = 1.5' ''
tc bad damping_neg 'fiber_damping = -0.01' ''
tc bad vmax_zero 'max_contraction_velocity = 0' ''
mk intervals_neg '' 'intervals2 = 0'; sed -i 's/^intervals = 4/intervals = -4/' in/s_intervals_neg.toml; sed -i '/intervals2/d' in/s_intervals_neg.toml; run bad toml toml_intervals_neg track in/s_intervals_neg.toml --no-report
for v in 0 1 1000000000 4.5 '"4"' 99999999999999999999 '[4]' 'true' '{ a = 1 }'; do
  n=intervals_$(echo "$v" | tr -c 'a-z0-9' '_'); base $n '' '' '' | sed "s/^intervals = 4/intervals = $v/" >in/s_$n.toml
  mode=bad; [ "$v" = 1 ] && mode=ok  # one interval is a valid, if coarse, mesh
  run $mode toml toml_$n track in/s_$n.toml --no-report
done
tc bad foot_x '' 'foot = "x"'
tc bad foot_arr '' 'foot = ["r"]'
tc bad stance_neg '' 'stance = -1'
tc bad stance_big '' 'stance = 7'
tc bad cutoff_nan '' 'kinematics_cutoff = nan'
tc bad cutoff_inf '' 'grf_cutoff = inf'
tc bad cutoff_nyquist '' 'kinematics_cutoff = 150'
tc bad grf_cutoff_nyquist '' 'grf_cutoff = 5000'
tc bad filter_order_0 '' 'filter_order = 0'
tc bad filter_order_huge '' 'filter_order = 1000000'
tc ok filter_order_odd '' 'filter_order = 3'
tc bad offset_huge '' 'grf_time_offset = 1e9'
tc bad offset_str '' 'grf_time_offset = "0"'
tc bad search_neg '' 'search_frames = -5'
tc bad search_huge '' 'search_frames = 1000000000'
tc bad start_after_end '' $'start = 0.3\nend = 0.1'
tc bad start_only '' 'start = 0.1'
tc bad start_outside '' $'start = -10\nend = 10'
tc bad start_nan '' $'start = nan\nend = 0.3'
tc bad locks_array '' 'ik_locks = ["a"]'
tc bad locks_unknown '' 'ik_locks = { nosuch = 1 }'
tc bad track_const_str '' 'track_constant = "pelvis_tz"'
tc bad track_const_unknown '' 'track_constant = ["nosuch"]'
tc bad emg_str '' 'emg = "emg.csv"'
tc bad emg_missing '' 'emg = ["nope.csv"]'
tc bad emg_dir '' 'emg = ["folder"]'
tc bad emg_muscles_bad '' 'emg_muscles = { TA = "tib_ant_r" }'
tc bad kin_and_markers '' 'markers = "markers.trc"'
mk kin_empty_str '' '' ; sed -i 's/^kinematics = "kin.mot"/kinematics = ""/' in/s_kin_empty_str.toml; run bad toml toml_kin_empty_str track in/s_kin_empty_str.toml --no-report
mk loads_missing '' '' ; sed -i '/^loads = /d' in/s_loads_missing.toml; run bad toml toml_loads_missing track in/s_loads_missing.toml --no-report
tc bad unknown_trial_key '' 'intervalz = 4'
tc bad unknown_section '' '' '[bogus]
x = 1'
mk trial_table_not_array '' ''; sed -i 's/^\[\[trial\]\]/[trial]/' in/s_trial_table_not_array.toml; run bad toml toml_trial_table_not_array track in/s_trial_table_not_array.toml --no-report
base no_trials | sed '/^\[\[trial\]\]/,$d' >in/s_no_trials.toml; run bad toml toml_no_trials track in/s_no_trials.toml --no-report
base empty_trial_arr | sed '/^\[\[trial\]\]/,$d' >in/s_empty_trial_arr.toml; echo 'trial = []' | cat - in/s_empty_trial_arr.toml >in/s_e.toml; mv in/s_e.toml in/s_empty_trial_arr.toml; run bad toml toml_empty_trial_arr track in/s_empty_trial_arr.toml --no-report
base dup_trials >in/s_dup_trials.toml; sed -n '/^\[\[trial\]\]/,$p' in/s_dup_trials.toml >>in/s_dup_trials.toml; run bad toml toml_dup_trials calibrate in/s_dup_trials.toml --no-report
base two_trials_track >in/s_two_trials_track.toml; sed -n '/^\[\[trial\]\]/,$p' in/s_two_trials_track.toml | sed 's/name = "demo"/name = "demo2"/' >>in/s_two_trials_track.toml; run bad toml toml_two_trials_track track in/s_two_trials_track.toml --no-report
mk name_empty '' ''; sed -i 's/^name = "demo"/name = ""/' in/s_name_empty.toml; run bad toml toml_name_empty track in/s_name_empty.toml --no-report
mk name_dot '' ''; sed -i 's/^name = "demo"/name = "."/' in/s_name_dot.toml; run bad toml toml_name_dot track in/s_name_dot.toml --no-report
mk name_nul '' ''; sed -i 's/^name = "demo"/name = "de\\u0000mo"/' in/s_name_nul.toml; run bad toml toml_name_nul track in/s_name_nul.toml --no-report
mk name_newline '' ''; sed -i 's/^name = "demo"/name = "de\\nmo"/' in/s_name_newline.toml; run bad toml toml_name_newline track in/s_name_newline.toml --no-report
mk name_129 '' ''; sed -i "s/^name = \"demo\"/name = \"$(printf 'a%.0s' {1..129})\"/" in/s_name_129.toml; run bad toml toml_name_129 track in/s_name_129.toml --no-report
mk kin_dir_path '' ''; sed -i 's|^kinematics = "kin.mot"|kinematics = "folder/"|' in/s_kin_dir_path.toml; run bad toml toml_kin_dir_path track in/s_kin_dir_path.toml --no-report
ln -sf s_loopy2.toml in/s_loopy1.toml; ln -sf s_loopy1.toml in/s_loopy2.toml; run bad toml toml_symlink_loop track in/s_loopy1.toml --no-report
ln -sf kloop2.mot in/kloop1.mot; ln -sf kloop1.mot in/kloop2.mot
mk kin_symlink_loop '' ''; sed -i 's|^kinematics = "kin.mot"|kinematics = "kloop1.mot"|' in/s_kin_symlink_loop.toml; run bad toml toml_kin_symlink_loop track in/s_kin_symlink_loop.toml --no-report
mk model_dir '' ''; sed -i 's|^file = "model.osim"|file = "folder"|' in/s_model_dir.toml; run bad toml toml_model_dir track in/s_model_dir.toml --no-report
mk output_table '' ''; sed -i "s|^folder = .*|folder = { a = 1 }|" in/s_output_table.toml; run bad toml toml_output_table track in/s_output_table.toml --no-report
mk output_is_file '' ''; sed -i "s|^folder = .*|folder = \"kin.mot\"|" in/s_output_is_file.toml; run bad toml toml_output_is_file track in/s_output_is_file.toml --no-report
mk output_empty '' ''; sed -i "s|^folder = .*|folder = \"\"|" in/s_output_empty.toml; run bad toml toml_output_empty track in/s_output_empty.toml --no-report
tc bad weights_neg '' '' '[weights]
effort = -1'
tc bad weights_coord_unknown '' '' '[weights]
coordinates = { nosuch = 1 }'
tc bad weights_coord_nan '' '' '[weights]
coordinates = { hip_flexion_r = nan }'
tc bad weights_arr '' '' '[weights]
grf = [1, 2]'
tc bad weights_floor_frac '' '' '[weights]
grf_floor_fraction = 2'
tc bad weights_huge '' '' '[weights]
kinematics_grf = 1e308'
tc bad bounds_act_1 '' '' '[bounds]
activation = 1'
tc bad bounds_margin_neg '' '' '[bounds]
margin = -1'
tc bad bounds_reserve_0 '' '' '[bounds]
reserve = 0'
tc bad bounds_grf_inf '' '' '[bounds]
grf_bw = inf'
tc bad contact_stiff_bad '' '' '[contact.stiffness]
value = 1e6
lower = 1e7
upper = 1e5'
tc bad contact_stiff_str '' '' '[contact.stiffness]
value = "big"'
mk contact_calibrate_unknown '' '' ''; sed -i 's/^calibrate = \[\]/calibrate = ["wheels"]/' in/s_contact_calibrate_unknown.toml; run bad toml toml_contact_calibrate_unknown track in/s_contact_calibrate_unknown.toml --no-report
mk contact_calibrate_table '' '' ''; sed -i 's/^calibrate = \[\]/calibrate = { a = 1 }/' in/s_contact_calibrate_table.toml; run bad toml toml_contact_calibrate_table track in/s_contact_calibrate_table.toml --no-report
mk contact_layout_missing '' '' ''; sed -i 's/^calibrate = \[\]/calibrate = []\nlayout = "nope.xml"/' in/s_contact_layout_missing.toml; run bad toml toml_contact_layout_missing track in/s_contact_layout_missing.toml --no-report
mk contact_layout_is_model '' '' ''; sed -i 's/^calibrate = \[\]/calibrate = []\nlayout = "model.osim"/' in/s_contact_layout_is_model.toml; run bad toml toml_contact_layout_is_model track in/s_contact_layout_is_model.toml --no-report
mk transition_neg '' '' ''; sed -i 's/^calibrate = \[\]/calibrate = []\ntransition_velocity = -1/' in/s_transition_neg.toml; run bad toml toml_transition_neg track in/s_transition_neg.toml --no-report
tc bad drag_wind_nan '' '' '[effects.drag]
enabled = true
wind = nan'
tc bad drag_enabled_str '' '' '[effects.drag]
enabled = "yes"'
tc bad mtp_stiff_neg '' '' '[effects.mtp_spring]
stiffness = -65'
tc bad effects_array '' '' 'effects = [1]'
mk solver_hessian '' '' ''; sed -i 's/^max_iterations = 0/max_iterations = 0\nhessian = "exact"/' in/s_solver_hessian.toml; run bad toml toml_solver_hessian track in/s_solver_hessian.toml --no-report
mk solver_tol_neg '' '' ''; sed -i 's/^max_iterations = 0/max_iterations = 0\ntolerance = -1/' in/s_solver_tol_neg.toml; run bad toml toml_solver_tol_neg track in/s_solver_tol_neg.toml --no-report
mk solver_maxit_neg '' '' ''; sed -i 's/^max_iterations = 0/max_iterations = -1/' in/s_solver_maxit_neg.toml; run bad toml toml_solver_maxit_neg track in/s_solver_maxit_neg.toml --no-report
mk solver_guess '' '' ''; sed -i 's/^max_iterations = 0/max_iterations = 0\ninitial_guess = "random"/' in/s_solver_guess.toml; run bad toml toml_solver_guess track in/s_solver_guess.toml --no-report
mk solver_ipopt_unknown '' '' ''; sed -i 's/^max_iterations = 0/max_iterations = 0\nipopt = { no_such_option = 1 }/' in/s_solver_ipopt_unknown.toml; run bad toml toml_solver_ipopt_unknown track in/s_solver_ipopt_unknown.toml --no-report
mk solver_ipopt_badval '' '' ''; sed -i 's/^max_iterations = 0/max_iterations = 0\nipopt = { linear_solver = "nonexistent" }/' in/s_solver_ipopt_badval.toml; run bad toml toml_solver_ipopt_badval track in/s_solver_ipopt_badval.toml --no-report
mk solver_ipopt_maxiter '' '' ''; sed -i 's/^max_iterations = 0/max_iterations = 0\nipopt = { max_iter = "x" }/' in/s_solver_ipopt_maxiter.toml; run bad toml toml_solver_ipopt_maxiter track in/s_solver_ipopt_maxiter.toml --no-report
mk stage_bad_key '' '' ''; printf '\n[[solver.stage]]\nhesian = "gauss-newton"\n' >>in/s_stage_bad_key.toml; run bad toml toml_stage_bad_key track in/s_stage_bad_key.toml --no-report
mk stage_maxit_neg '' '' ''; printf '\n[[solver.stage]]\nmax_iterations = -3\n' >>in/s_stage_maxit_neg.toml; run bad toml toml_stage_maxit_neg track in/s_stage_maxit_neg.toml --no-report
mk stage_table '' '' ''; printf '\n[solver.stage]\nmax_iterations = 0\n' >>in/s_stage_table.toml; run bad toml toml_stage_table track in/s_stage_table.toml --no-report
mk stage_folder_key '' '' ''; printf '\n[[solver.stage]]\nmax_iterations = 0\nwarm_start = "x"\n' >>in/s_stage_folder_key.toml; run bad toml toml_stage_folder_key track in/s_stage_folder_key.toml --no-report
mk dup_key '' '' ''; sed -i 's/^max_iterations = 0/max_iterations = 0\nmax_iterations = 1/' in/s_dup_key.toml; run bad toml toml_dup_key track in/s_dup_key.toml --no-report
mk dup_table '' '' ''; printf '\n[solver]\ntolerance = 1e-3\n' >>in/s_dup_table.toml; run bad toml toml_dup_table track in/s_dup_table.toml --no-report
printf '' >in/s_empty.toml; run bad toml toml_empty track in/s_empty.toml --no-report
head -c 2000 /dev/urandom >in/s_random.toml; run bad toml toml_random track in/s_random.toml --no-report
python3 -c "open('in/s_deep.toml','w').write('x = '+'['*100000+']'*100000+'\n')"; run bad toml toml_deep_array track in/s_deep.toml --no-report
python3 -c "open('in/s_deep_inline.toml','w').write('x = '+'{a='*50000+'1'+'}'*50000+'\n')"; run bad toml toml_deep_inline track in/s_deep_inline.toml --no-report
python3 -c "open('in/s_longkey.toml','w').write('[model]\n'+'k'*5000000+' = 1\n')"; run bad toml toml_longkey track in/s_longkey.toml --no-report
python3 -c "open('in/s_secret.toml','w').write('[model]\nfile = \"model.osim\"\nmuscles = \"SECRET-PASSWORD-1234567890-abcdefghijklmnopqrstuvwxyz-SECRET\"\n')"; run bad toml toml_secret track in/s_secret.toml --no-report
