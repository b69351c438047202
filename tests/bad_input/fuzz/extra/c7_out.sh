. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
# inputs named like run-folder outputs, inside the output folder (--force)
mkdir -p in/o1; cp $G in/o1/demo_grf_measured.mot; sed 's|<datafile>[^<]*<|<datafile>demo_grf_measured.mot<|' $X >in/o1/l.xml
st o_grf_in_run "s|^loads = \"loads.xml\"|loads = \"o1/l.xml\"|"; tk bad o_grf_in_run --output in/o1 --force
mkdir -p in/o2; cp $G in/o2/demo_grf.mot; sed 's|<datafile>[^<]*<|<datafile>demo_grf.mot<|' $X >in/o2/l.xml
st o_grf_in_run2 "s|^loads = \"loads.xml\"|loads = \"o2/l.xml\"|"; tk bad o_grf_in_run2 --output in/o2 --force
mkdir -p in/o3; cp $X in/o3/contact_layout.xml; sed -i 's|<datafile>[^<]*<|<datafile>../grf.mot<|' in/o3/contact_layout.xml
st o_loads_named_layout "s|^loads = \"loads.xml\"|loads = \"o3/contact_layout.xml\"|"; tk bad o_loads_named_layout --output in/o3 --force
mkdir -p in/o4; cp in/emg.csv in/o4/demo_rmsd.csv
st o_emg_named_rmsd "s|^intervals = 2|intervals = 2\nemg = [\"o4/demo_rmsd.csv\"]|"; tk bad o_emg_named_rmsd --output in/o4 --force
mkdir -p in/o5; cp $M in/o5/parameters.toml
st o_model_named_params "s|^file = \"model.osim\"|file = \"o5/parameters.toml\"|"; tk bad o_model_named_params --output in/o5 --force
mkdir -p in/o6; cp $M in/o6/solver_log.txt
st o_model_named_log "s|^file = \"model.osim\"|file = \"o6/solver_log.txt\"|"; tk bad o_model_named_log --output in/o6 --force
mkdir -p in/o7; cp in/emg.csv in/o7/demo_emg_measured.sto
st o_emg_named_emgsto "s|^intervals = 2|intervals = 2\nemg = [\"o7/demo_emg_measured.sto\"]|"; tk bad o_emg_named_emgsto --output in/o7 --force
# the study file itself named summary.json in the output folder
mkdir -p in/o8; st o8tmp; sed "s|^file = \"model.osim\"|file = \"../model.osim\"|; s|^kinematics = \"kin.mot\"|kinematics = \"../kin.mot\"|; s|^loads = \"loads.xml\"|loads = \"../loads.xml\"|" in/x_o8tmp.toml >in/o8/summary.json
run bad out o_study_named_summary track in/o8/summary.json --output in/o8 --force --no-report
mkdir -p in/o9; cp in/o8/summary.json in/o9/solution.csv
run bad out o_study_named_solution track in/o9/solution.csv --output in/o9 --force --no-report
# hard link of kinematics inside the output folder under an output name
mkdir -p in/o10; ln -f $K in/o10/demo_kinematics_measured.mot
st o10s "s|^kinematics = \"kin.mot\"|kinematics = \"o10/demo_kinematics_measured.mot\"|"; run bad out o_hardlink_kin_in_run track in/x_o10s.toml --output in/o10 --force --no-report 2>/dev/null || true
# output folder is a symlink to the input folder
ln -sfn o2 in/o2link
st o_out_symlink_folder "s|^loads = \"loads.xml\"|loads = \"o2/l.xml\"|"; tk bad o_out_symlink_folder --output in/o2link --force
# check-derivatives --output = folder holding the study's EMG under a name it writes
run bad out o_cd_emg_in_output check-derivatives in/x_o_emg_named_rmsd.toml --output in/o4 --set trial.0.intervals=2
# validate --output holding parameters under another name
