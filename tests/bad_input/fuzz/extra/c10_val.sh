. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
P=out/base/run/parameters.toml; cat $P | head -20 >out/params_head.txt
cp $P in/p_ok.toml
st vbase
va() { local n=$1 mode=$2; shift 2; run $mode val $n validate in/x_vbase.toml --output out/$n/run --no-report "$@"; }
va v_ok any --parameters in/p_ok.toml
pp() { printf "$2" >in/$1.toml; }
pp p_str '[foot_contact]\nstiffness = "1e6"\n'; va v_str bad --parameters in/p_str.toml
pp p_arr '[foot_contact]\nstiffness = [1e6]\n'; va v_arr bad --parameters in/p_arr.toml
pp p_deep '[foot_contact.stiffness]\nvalue = 1e6\n'; va v_deep bad --parameters in/p_deep.toml
pp p_neg '[foot_contact]\nstiffness = -1e6\n'; va v_neg bad --parameters in/p_neg.toml
pp p_zero '[foot_contact]\nstiffness = 0\ndissipation = 0\n'; va v_zero any --parameters in/p_zero.toml
pp p_huge '[foot_contact]\nstiffness = 9e8\n'; va v_huge any --parameters in/p_huge.toml
pp p_unknownparam '[foot_contact]\nwheels = 1\n'; va v_unknownparam bad --parameters in/p_unknownparam.toml
pp p_pos_far '[foot_contact]\ns1_x = 1e8\n'; va v_pos_far any --parameters in/p_pos_far.toml
pp p_empty ''; va v_empty any --parameters in/p_empty.toml
pp p_top 'stiffness = 1\n'; va v_top bad --parameters in/p_top.toml
pp p_nlkey '[foot_contact]\n"stiff\\nness" = 1\n'; va v_nlkey bad --parameters in/p_nlkey.toml
pp p_mtp '[mtp_spring]\nstiffness = nan\n'; va v_mtp bad --parameters in/p_mtp.toml
va v_dir bad --parameters in/folder
va v_fifo bad --parameters in/fifo
va v_study_as_params bad --parameters in/x_vbase.toml
va v_model_as_params bad --parameters in/model.osim
va v_params_twice bad --parameters in/p_ok.toml --parameters in/p_ok.toml
# calibrate
st cal2 "" "\n[[trial]]\nname = \"demo2\"\nkinematics = \"kin.mot\"\nloads = \"loads.xml\"\nintervals = 2"; run any cal cal_two calibrate in/x_cal2.toml --no-report
st cal1; run any cal cal_one calibrate in/x_cal1.toml --no-report
st calfeet "" "\n[[trial]]\nname = \"left\"\nkinematics = \"kin.mot\"\nloads = \"xl_left_foot.xml\"\nfoot = \"l\"\nintervals = 2"; run any cal cal_mixed_feet calibrate in/x_calfeet.toml --no-report
st calsp "" "\n[[trial]]\nname = \"demo \"\nkinematics = \"kin.mot\"\nloads = \"loads.xml\"\nintervals = 2"; run any cal cal_name_space calibrate in/x_calsp.toml --no-report
st calcase "" "\n[[trial]]\nname = \"DEMO\"\nkinematics = \"kin.mot\"\nloads = \"loads.xml\"\nintervals = 2"; run any cal cal_name_case calibrate in/x_calcase.toml --no-report
st calset "" "\n[[trial]]\nname = \"demo2\"\nkinematics = \"kin.mot\"\nloads = \"loads.xml\"\nintervals = 2"; run bad cal cal_set_trial2_bad calibrate in/x_calset.toml --no-report --set trial.1.foot='"x"'
st calnoname '/^name = "demo"/d' "\n[[trial]]\nkinematics = \"kin.mot\"\nloads = \"loads.xml\"\nintervals = 2"; run any cal cal_default_names calibrate in/x_calnoname.toml --no-report
st calclash 's/^name = "demo"/name = "trial1"/' "\n[[trial]]\nkinematics = \"kin.mot\"\nloads = \"loads.xml\"\nintervals = 2"; run bad cal cal_default_name_clash calibrate in/x_calclash.toml --no-report
# check-derivatives
run any cd cd_entries check-derivatives in/x_vbase.toml --output out/cd_entries/o --entries
run bad cd cd_entries_val check-derivatives in/x_vbase.toml --output out/cd_entries_val/o --entries=yes
run bad cd cd_dir_frac check-derivatives in/x_vbase.toml --output out/cd_dir_frac/o --directions 1.5
run bad cd cd_dir_empty check-derivatives in/x_vbase.toml --output out/cd_dir_empty/o --directions ""
run any cd cd_dir_1 check-derivatives in/x_vbase.toml --output out/cd_dir_1/o --directions 1
run any cd cd_two_trials check-derivatives in/x_cal2.toml --output out/cd_two_trials/o
run bad cd cd_output_is_study_dir check-derivatives in/x_vbase.toml --output in --force
st cddrag "" "\n[effects.drag]\nenabled = true\ncalibrate = true"; run any cd cd_drag check-derivatives in/x_cddrag.toml --output out/cd_drag/o
