. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
st t_height_arr 's/^muscles = false/muscles = false\nheight = [1.8]/'; tk bad t_height_arr
st t_maxit_arr 's/^max_iterations = 0/max_iterations = [0]/'; tk bad t_maxit_arr
st t_folder_arr 's|^folder = .*|folder = ["a"]|'; tk bad t_folder_arr
st t_model_file_table 's|^file = "model.osim"||' '[model.file]\npath = "model.osim"'; tk bad t_model_file_table
st t_datetime 's/^muscles = false/muscles = false\nheight = 1979-05-27/'; tk bad t_datetime
st t_time_local 's/^muscles = false/muscles = false\nheight = 07:32:00/'; tk bad t_time_local
st t_maxit_i64 's/^max_iterations = 0/max_iterations = 9223372036854775807/'; tk bad t_maxit_i64
st t_maxit_hex 's/^max_iterations = 0/max_iterations = 0x0/'; tk any t_maxit_hex
st t_maxit_float 's/^max_iterations = 0/max_iterations = 0.0/'; tk any t_maxit_float
st t_model_dotted_collision '1i model.file = "model.osim"'; tk bad t_model_dotted_collision
st t_model_inline_collision '' 'model = { file = "model.osim" }'; tk bad t_model_inline_collision
st t_kin_nul 's|^kinematics = "kin.mot"|kinematics = "kin.mot\\u0000evil"|'; tk bad t_kin_nul
st t_kin_newline 's|^kinematics = "kin.mot"|kinematics = "ki\\nn.mot"|'; tk bad t_kin_newline
st t_kin_long 's|^kinematics = "kin.mot"|kinematics = "'"$(printf 'k%.0s' {1..3000})"'.mot"|'; tk bad t_kin_long
st t_kin_devstdin 's|^kinematics = "kin.mot"|kinematics = "/dev/stdin"|'; tk bad t_kin_devstdin
st t_kin_procfd 's|^kinematics = "kin.mot"|kinematics = "/proc/self/fd/0"|'; tk bad t_kin_procfd
st t_loads_devnull 's|^loads = "loads.xml"|loads = "/dev/null"|'; tk bad t_loads_devnull
st t_kin_tilde 's|^kinematics = "kin.mot"|kinematics = "~/kin.mot"|'; tk bad t_kin_tilde
st t_kin_relative_up 's|^kinematics = "kin.mot"|kinematics = "../in/folder/../kin.mot"|'; tk any t_kin_relative_up
st t_loads_is_kin 's|^loads = "loads.xml"|loads = "kin.mot"|'; tk bad t_loads_is_kin
st t_kin_is_loads 's|^kinematics = "kin.mot"|kinematics = "loads.xml"|'; tk bad t_kin_is_loads
st t_model_is_study 's|^file = "model.osim"|file = "x_t_model_is_study.toml"|'; tk bad t_model_is_study
st t_foot_nl 's|^intervals = 2|intervals = 2\nfoot = "r\\nl"|'; tk bad t_foot_nl
st t_foot_long 's|^intervals = 2|intervals = 2\nfoot = "'"$(printf 'f%.0s' {1..3000})"'"|'; tk bad t_foot_long
st t_guess_nl 's|^max_iterations = 0|max_iterations = 0\ninitial_guess = "pa\\nper"|'; tk bad t_guess_nl
st t_guess_long 's|^max_iterations = 0|max_iterations = 0\ninitial_guess = "'"$(printf 'g%.0s' {1..3000})"'"|'; tk bad t_guess_long
st t_hessian_long 's|^max_iterations = 0|max_iterations = 0\nhessian = "'"$(printf 'h%.0s' {1..3000})"'"|'; tk bad t_hessian_long
st t_calib_nl 's|^calibrate = \[\]|calibrate = ["stiff\\nness"]|'; tk bad t_calib_nl
st t_calib_long 's|^calibrate = \[\]|calibrate = ["'"$(printf 'c%.0s' {1..3000})"'"]|'; tk bad t_calib_long
st t_locks_key_nl 's|^intervals = 2|intervals = 2\ntrack_constant = ["a\\nb"]|'; tk bad t_locks_key_nl
st t_weights_key_nl '' '[weights]\ncoordinates = { "hip\\nflexion_r" = 1 }'; tk bad t_weights_key_nl
st t_weights_key_long '' "[weights]\ncoordinates = { $(printf 'w%.0s' {1..3000}) = 1 }"; tk bad t_weights_key_long
st t_unknown_key_nl '' '[model2]\n"a\\nb" = 1'; tk bad t_unknown_key_nl
st t_unknown_key_quoted_nl 's/^muscles = false/muscles = false\n"he\\night" = 1/'; tk bad t_unknown_key_quoted_nl
st t_mu_long 's|^max_iterations = 0|max_iterations = 0\nmu_strategy = "'"$(printf 'm%.0s' {1..3000})"'"|'; tk bad t_mu_long
st t_ipopt_opt_long 's|^max_iterations = 0|max_iterations = 0\nipopt = { '"$(printf 'o%.0s' {1..3000})"' = 1 }|'; tk bad t_ipopt_opt_long
st t_ipopt_val_long 's|^max_iterations = 0|max_iterations = 0\nipopt = { linear_solver = "'"$(printf 'v%.0s' {1..3000})"'" }|'; tk bad t_ipopt_val_long
st t_ipopt_optfile 's|^max_iterations = 0|max_iterations = 0\nipopt = { option_file_name = "kin.mot" }|'; tk bad t_ipopt_optfile
st t_ipopt_hsllib 's|^max_iterations = 0|max_iterations = 0\nipopt = { hsllib = "kin.mot" }|'; tk bad t_ipopt_hsllib
st t_ipopt_outfile_upper 's|^max_iterations = 0|max_iterations = 0\nipopt = { OUTPUT_FILE = "kin.mot" }|'; tk bad t_ipopt_outfile_upper
st t_ipopt_print_user 's|^max_iterations = 0|max_iterations = 0\nipopt = { print_user_options = "yes", print_options_documentation = "yes" }|'; tk any t_ipopt_print_user
st t_ipopt_nl_val 's|^max_iterations = 0|max_iterations = 0\nipopt = { mu_strategy = "adap\\ntive" }|'; tk bad t_ipopt_nl_val
st t_ipopt_maxiter_big 's|^max_iterations = 0|max_iterations = 0\nipopt = { max_iter = 2 }|'; tk any t_ipopt_maxiter_big
st t_ipopt_tol_nan 's|^max_iterations = 0|max_iterations = 0\nipopt = { tol = nan }|'; tk bad t_ipopt_tol_nan
st t_ipopt_bool 's|^max_iterations = 0|max_iterations = 0\nipopt = { tol = true }|'; tk bad t_ipopt_bool
st t_ipopt_timing 's|^max_iterations = 0|max_iterations = 0\nipopt = { max_cpu_time = 1e-9 }|'; tk any t_ipopt_timing
st t_stage_1000 '' "$(for i in $(seq 300); do printf '[[solver.stage]]\\nmax_iterations = 0\\n'; done)"; tk any t_stage_1000
st t_stage_inline '' '[solver]\nstage = [{ max_iterations = 0 }]'; tk bad t_stage_inline
st t_stage_ipopt_outfile '' '[[solver.stage]]\nmax_iterations = 0\nipopt = { output_file = "kin.mot" }'; tk bad t_stage_ipopt_outfile
st t_stage_hess_bad '' '[[solver.stage]]\nhessian = "exact"'; tk bad t_stage_hess_bad
st t_trial_emg_table '' '[[trial.emg]]\nfile = "emg.csv"'; tk bad t_trial_emg_table
st t_trial_table_array_mix '' '[trial.0]\nintervals = 3'; tk bad t_trial_table_array_mix
st t_stance_1 's|^intervals = 2|intervals = 2\nstance = 1|'; tk bad t_stance_1
st t_offset_neg 's|^intervals = 2|intervals = 2\ngrf_time_offset = -0.5|'; tk bad t_offset_neg
st t_offset_small 's|^intervals = 2|intervals = 2\ngrf_time_offset = 0.01|'; tk any t_offset_small
st t_end_edge 's|^intervals = 2|intervals = 2\nstart = 0.05\nend = 0.6|'; tk any t_end_edge
st t_end_beyond 's|^intervals = 2|intervals = 2\nstart = 0.05\nend = 0.6000001|'; tk any t_end_beyond
st t_start_inside_stance 's|^intervals = 2|intervals = 2\nstart = 0.2\nend = 0.3|'; tk bad t_start_inside_stance
st t_search_0 's|^intervals = 2|intervals = 2\nsearch_frames = 0|'; tk any t_search_0
st t_cutoff_0 's|^intervals = 2|intervals = 2\nkinematics_cutoff = 0\ngrf_cutoff = -1|'; tk any t_cutoff_0
st t_filter_order_2 's|^intervals = 2|intervals = 2\nfilter_order = 2|'; tk any t_filter_order_2
st t_foot_l_leftgrf "s|^loads = \"loads.xml\"|loads = \"xl_left_foot.xml\"\nfoot = \"l\"|"; tk any t_foot_l_leftgrf
st t_foot_r_leftgrf "s|^loads = \"loads.xml\"|loads = \"xl_left_foot.xml\"|"; tk bad t_foot_r_leftgrf
st t_torso_grf "s|^loads = \"loads.xml\"|loads = \"xl_body_torso.xml\"|"; tk bad t_torso_grf
