. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
for f in e_muscle_pts_same e_muscle_far e_muscle_lopt_tiny e_muscle_tsl_huge e_muscle_strain_zero; do
  run any fit fit_$f fit-polynomials --model in/$f.osim --output out/fit_$f/p.txt --report out/fit_$f/r.txt --samples 30 --validation-samples 10 --max-order 2
done
run any fit fit_pose_huge fit-polynomials --model $S --output out/fit_pose_huge/p.txt --samples 30 --validation-samples 10 --max-order 2 --pose hip_flexion_r=1e8
run any fit fit_strength_1e9 fit-polynomials --model $S --output out/fit_strength_1e9/p.txt --samples 30 --validation-samples 10 --max-order 2 --strength-scale 1e9
run any fit fit_strength_0 fit-polynomials --model $S --output out/fit_strength_0/p.txt --samples 30 --validation-samples 10 --max-order 2 --strength-scale 0
run any fit fit_samples_1 fit-polynomials --model $S --output out/fit_samples_1/p.txt --samples 1 --validation-samples 1 --max-order 2
run any fit fit_pose_twice fit-polynomials --model $S --output out/fit_pose_twice/p.txt --samples 30 --validation-samples 10 --max-order 2 --pose hip_flexion_r=10 --pose hip_flexion_r=20
run bad fit fit_report_dir fit-polynomials --model $S --output out/fit_report_dir/p.txt --samples 30 --report in/folder
run bad fit fit_pose_newline fit-polynomials --model $S --output out/fit_pose_newline/p.txt --samples 30 --pose $'no\nsuch=1'
run bad fit fit_pose_long fit-polynomials --model $S --output out/fit_pose_long/p.txt --samples 30 --pose "$(printf 'z%.0s' {1..3000})=1"
for f in e_range_zero e_axis_nonunit e_spatial_4axes e_weld_ankle e_slider_ankle e_no_ground e_two_grounds e_huge_chain e_version_3 e_socket_abs_path e_locked_all e_orientation_huge; do
  run any osim id_$f id --model in/$f.osim --kinematics $K --loads $X --cutoff 6 --output out/id_$f/id.sto
done
for f in e_range_zero e_weld_ankle e_slider_ankle e_locked_all e_huge_chain; do
  st trk_$f "s|^file = \"model.osim\"|file = \"$f.osim\"|"; tk any trk_$f
done
