#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"
mk() { # mk NAME SEDSCRIPT [APPEND]
cat >in/s2_$1.toml <<T
[model]
file = "model.osim"
muscles = false

[contact]
calibrate = []

[solver]
max_iterations = 0

[output]
folder = "$W/out/toml2_$1/run"

[[trial]]
name = "demo"
kinematics = "kin.mot"
loads = "loads.xml"
intervals = 4
T
[ -n "$2" ] && sed -i "$2" in/s2_$1.toml
[ -n "${3:-}" ] && printf '%b\n' "$3" >>in/s2_$1.toml
return 0
}
t2() { local mode=$1 n=$2; shift 2; run $mode toml toml2_$n track in/s2_$n.toml --no-report "$@"; }
mk cal_unknown 's/^calibrate = \[\]/calibrate = ["wheels"]/'; t2 bad cal_unknown
mk layout_missing 's/^calibrate = \[\]/calibrate = []\nlayout = "nope.xml"/'; t2 bad layout_missing
mk layout_is_model 's/^calibrate = \[\]/calibrate = []\nlayout = "model.osim"/'; t2 bad layout_is_model
mk layout_dir 's/^calibrate = \[\]/calibrate = []\nlayout = "folder"/'; t2 bad layout_dir
mk ipopt_unknown 's/^max_iterations = 0/max_iterations = 0\nipopt = { no_such_option = 1 }/'; t2 bad ipopt_unknown
mk ipopt_badval 's/^max_iterations = 0/max_iterations = 0\nipopt = { linear_solver = "nonexistent" }/'; t2 bad ipopt_badval
mk ipopt_maxiter 's/^max_iterations = 0/max_iterations = 0\nipopt = { max_iter = "x" }/'; t2 bad ipopt_maxiter
mk ipopt_array 's/^max_iterations = 0/max_iterations = 0\nipopt = { tol = [1] }/'; t2 bad ipopt_array
mk ipopt_output_file 's/^max_iterations = 0/max_iterations = 0\nipopt = { output_file = "kin.mot" }/'; t2 bad ipopt_output_file
mk warm_missing 's/^max_iterations = 0/max_iterations = 0\nwarm_start = "nope"/'; t2 bad warm_missing
mk warm_int 's/^max_iterations = 0/max_iterations = 0\nwarm_start = 5/'; t2 bad warm_int
mk warm_self 's|^max_iterations = 0|max_iterations = 0\nwarm_start = "s2_warm_self.toml"|'; t2 bad warm_self
mk mu_bad 's/^max_iterations = 0/max_iterations = 0\nmu_strategy = "sideways"/'; t2 bad mu_bad
mk print_level_huge 's/^max_iterations = 0/max_iterations = 0\nprint_level = 99/'; t2 bad print_level_huge
mk height_1e308 's/^muscles = false/muscles = false\nheight = 1e308/'; t2 bad height_1e308
mk height_1e20 's/^muscles = false/muscles = false\nheight = 1e20/'; t2 bad height_1e20
mk height_tiny 's/^muscles = false/muscles = false\nheight = 1e-300/'; t2 bad height_tiny
mk strength_huge 's/^muscles = false/muscles = false\nstrength_scale = 1e308/'; t2 bad strength_huge
mk reserve_huge '' '[bounds]\nreserve = 1e308'; t2 bad reserve_huge
mk grf_bw_tiny '' '[bounds]\ngrf_bw = 1e-300'; t2 bad grf_bw_tiny
mk margin_huge '' '[bounds]\nmargin = 1e308'; t2 bad margin_huge
mk stiff_huge '' '[contact.stiffness]\nvalue = 1e308'; t2 bad stiff_huge
mk drag_huge '' '[effects.drag]\nenabled = true\nwind = 1e200'; t2 bad drag_huge
mk intervals_2 's/^intervals = 4/intervals = 2/'; t2 any intervals_2
mk intervals_2000 's/^intervals = 4/intervals = 2000/'; t2 any intervals_2000
mk tiny_window 's/^intervals = 4/intervals = 4\nstart = 0.1\nend = 0.1001/'; t2 bad tiny_window
mk markers_path 's|^kinematics = "kin.mot"|markers = "markers.trc"|'; t2 any markers_path
mk markers_with_locks 's|^kinematics = "kin.mot"|markers = "markers.trc"\nik_locks = { nosuch = 3 }|'; t2 bad markers_with_locks
mk stance_foot_l 's|^intervals = 4|intervals = 4\nfoot = "l"|'; t2 bad stance_foot_l
mk unicode_key '' '[weights]\n"wéights" = 1'; t2 bad unicode_key
mk name_unicode 's/^name = "demo"/name = "démo✓"/'; t2 any name_unicode  # a Unicode name is a valid name
mk emg_garbage 's|^intervals = 4|intervals = 4\nemg = ["kin.mot"]|'; t2 bad emg_garbage
printf 'time,TA\n0,1\n0,2\n' >in/emg_duptime.csv; mk emg_duptime 's|^intervals = 4|intervals = 4\nemg = ["emg_duptime.csv"]|'; t2 bad emg_duptime
printf 'time,TA\n0,nan\n1,2\n' >in/emg_nan.csv; mk emg_nan 's|^intervals = 4|intervals = 4\nemg = ["emg_nan.csv"]|'; t2 bad emg_nan
# --set odd values
for s in 'solver.max_iterations=' 'solver.max_iterations=abc' 'solver.max_iterations=1e3' 'nosuch.key=1' '=1' 'solver' 'trial.intervals=5' 'trial[0].intervals=nan' 'model.height=inf' 'model.height="1.8"' 'solver.ipopt={tol=1}' 'solver.hessian=exact' 'output.folder=/proc/self' 'model.file=/dev/null' 'weights.coordinates.nosuch=1' 'solver.max_iterations=0=0' 'contact.calibrate=[' 'solver.tolerance=-0.0'; do
  n=set_$(printf '%s' "$s" | tr -c 'a-zA-Z0-9' '_' | cut -c1-40)
  mode=bad; [ "$s" = 'solver.ipopt={tol=1}' ] && mode=any  # tol = 1 is a valid (loose) Ipopt tolerance
  mk $n ''; t2 $mode $n --set "$s"
done
mk set_twice ''; t2 any set_twice --set solver.max_iterations=0 --set solver.max_iterations=1
mk output_opt_file ''; t2 bad output_opt_file --output in/kin.mot
mk output_opt_empty ''; t2 bad output_opt_empty --output ""
