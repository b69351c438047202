. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
SY="--intervals 6 --tracking-intervals 2 --set solver.max_iterations=0 --model $M"
run bad synth sy_intervals_huge synth --phase max-velocity --output out/sy_intervals_huge/o --intervals 1000000000 --tracking-intervals 2 --set solver.max_iterations=0 --model $M
run bad synth sy_tracking_huge synth --phase max-velocity --output out/sy_tracking_huge/o --intervals 6 --tracking-intervals 1000000000 --set solver.max_iterations=0 --model $M
run bad synth sy_phase_nl synth --phase $'max-velocity\nx' --output out/sy_phase_nl/o $SY
run bad synth sy_phase_long synth --phase "$(printf 'p%.0s' {1..3000})" --output out/sy_phase_long/o $SY
run any synth sy_seed_2p32 synth --phase max-velocity --output out/sy_seed_2p32/o --seed 4294967296 $SY
run bad synth sy_set_name_dotdot synth --phase max-velocity --output out/sy_set_name_dotdot/o $SY --set 'trial.0.name="../x"'
run any synth sy_set_output_folder synth --phase max-velocity --output out/sy_set_output_folder/o $SY --set "output.folder=\"$W/in\""
run bad synth sy_poly_other_model synth --phase max-velocity --output out/sy_poly_other_model/o $SY --polynomials in/poly.txt
run bad synth sy_set_inject synth --phase max-velocity --output out/sy_set_inject/o --intervals 6 --tracking-intervals 2 --model $M --set $'solver.max_iterations=0\n[bogus]'
run any synth sy_model_weld synth --phase max-velocity --output out/sy_model_weld/o --intervals 6 --tracking-intervals 2 --set solver.max_iterations=0 --model in/e_weld_ankle.osim
