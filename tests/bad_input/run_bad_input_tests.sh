#!/usr/bin/env bash
# Bad input never costs the user data: malformed variants of every format track_sprint reads,
# made from the bundled demo model and a demo trial, and bad command-line options. Each case must
# exit 2 with one stderr line naming the file (and line or key) or the option, must not crash
# (exit < 128, != 3) or hang (timeout), and must leave every input file's sha256 unchanged.
# usage: run_bad_input_tests.sh TRACK_SPRINT SOURCE_DIR WORK_DIR
set -u
TS=$1
SRC=$2
W=$3
TIMEOUT=${BAD_INPUT_TIMEOUT:-30}
rm -rf "$W"
mkdir -p "$W/in" "$W/out"
cd "$W" || exit 1

M0=$SRC/data/models/sprintsim_demo.osim
cp "$M0" in/model.osim
M=in/model.osim
if ! "$TS" demo --output "$W/demo" --model "$M0" >demo.log 2>&1; then
  echo "bad_input: track_sprint demo failed:"
  cat demo.log
  exit 1
fi
cp demo/demo_markers.trc in/markers.trc
cp demo/demo_truth.mot in/kin.mot
cp demo/demo_grf.mot in/grf.mot
sed 's|<datafile>[^<]*</datafile>|<datafile>grf.mot</datafile>|' demo/demo_grf.xml >in/loads.xml
mkfifo in/fifo
mkdir in/folder

cases=0
passed=0
failures=()

hashes() { find "$W/in" -type f -exec sha256sum {} + | sort; }

# expect NAME NEEDLE ARGS...: exit 2, one stderr line containing NEEDLE, inputs unchanged.
expect() {
  local name=$1 needle=$2
  shift 2
  cases=$((cases + 1))
  local before after rc err lines why=""
  before=$(hashes)
  timeout -k 5 "$TIMEOUT" "$TS" "$@" >"out/$name.stdout" 2>"out/$name.stderr" </dev/null
  rc=$?
  after=$(hashes)
  err=$(cat "out/$name.stderr")
  lines=$(grep -c '' "out/$name.stderr")
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then why="hung (timeout ${TIMEOUT}s)"
  elif [ "$rc" -ge 128 ]; then why="crashed (exit $rc)"
  elif [ "$rc" -ne 2 ]; then why="exit $rc, expected 2"
  elif [ "$lines" -ne 1 ]; then why="$lines stderr lines, expected 1"
  elif [[ "$err" != *"$needle"* ]]; then why="stderr lacks '$needle'"
  elif [ "$before" != "$after" ]; then why="an input file changed"
  fi
  if [ -z "$why" ]; then
    passed=$((passed + 1))
  else
    failures+=("$name: $why: track_sprint $* :: $(head -c 400 "out/$name.stderr")")
  fi
}

# variant NAME SOURCE SED-SCRIPT: in/NAME from SOURCE through sed.
variant() { sed -e "$3" "$2" >"in/$1"; }
# cell FILE LINE COLUMN VALUE: in/FILE's tab-separated cell replaced.
cell() {
  local out=$1 src=$2 line=$3 col=$4 val=$5
  awk -v L="$line" -v C="$col" -v V="$val" 'BEGIN{FS=OFS="\t"} NR==L{$C=V} {print}' "$src" >"in/$out"
}

# ---- .osim ------------------------------------------------------------------------------------
variant nan_mass.osim "$M" '0,/<mass>[^<]*</s//<mass>nan</'
variant inf_mass.osim "$M" '0,/<mass>[^<]*</s//<mass>inf</'
variant huge_mass.osim "$M" '0,/<mass>[^<]*</s//<mass>1e308</'
variant neg_mass.osim "$M" '0,/<mass>[^<]*</s//<mass>-3</'
variant neg_inertia.osim "$M" '0,/<inertia>[^<]*</s//<inertia>-0.1 0.09 0.06 0 0 0</'
variant triangle.osim "$M" '0,/<inertia>[^<]*</s//<inertia>0.01 0.01 1 0 0 0</'
variant nan_inertia.osim "$M" '0,/<inertia>[^<]*</s//<inertia>0.1 nan 0.06 0 0 0</'
variant short_inertia.osim "$M" '0,/<inertia>[^<]*</s//<inertia>0.1 0.06</'
variant nan_default.osim "$M" '0,/<default_value>[^<]*</s//<default_value>nan</'
variant inf_range.osim "$M" '0,/<range>[^<]*</s//<range>-inf 1</'
head -c 700 "$M" >in/truncated.osim
printf '' >in/empty.osim
head -c 3000 /dev/urandom >in/garbage.osim
for f in nan_mass inf_mass huge_mass neg_mass; do expect "osim_$f" "$f.osim:" model-info "in/$f.osim"; done
for f in neg_inertia nan_inertia short_inertia; do expect "osim_$f" "$f.osim:" model-info "in/$f.osim"; done
cases=$((cases + 1))  # inertia breaking the triangle inequality (as lab models have them): read, with a warning
if timeout -k 5 "$TIMEOUT" "$TS" model-info in/triangle.osim >out/triangle.stdout 2>&1 && grep -q "triangle inequality" out/triangle.stdout; then
  passed=$((passed + 1))
else
  failures+=("osim_triangle: not read with a triangle-inequality warning: $(head -c 400 out/triangle.stdout)")
fi
for f in nan_default inf_range truncated empty garbage; do expect "osim_$f" "$f.osim:" model-info "in/$f.osim"; done
expect osim_nan_mass_ik "nan_mass.osim:" ik --model in/nan_mass.osim --markers in/markers.trc --output out/x.mot
# Finite but out of every physical range, duplicate names, reversed ranges, impossible muscles.
variant denormal_mass.osim "$M" 's|<mass>[^<]*</mass>|<mass>1e-320</mass>|g'
variant huge_translation.osim "$M" '0,/<translation>-0.07 -0.066 0.083</s//<translation>1e300 -0.066 0.083</'
variant huge_gravity.osim "$M" 's|<gravity>[^<]*</gravity>|<gravity>0 -1e300 0</gravity>|'
variant huge_spline.osim "$M" '0,/<y>-0.0030 /s//<y>1e300 /'
variant reversed_range.osim "$M" '0,/<range>[^<]*</s//<range>1 -1</'
variant dup_joint.osim "$M" 's|<CustomJoint name="hip_l">|<CustomJoint name="hip_r">|'
variant dup_marker.osim "$M" 's|<Marker name="LASI">|<Marker name="RASI">|'
S0=$SRC/data/models/sprintsim_sprinter.osim
variant muscle_fmax_neg.osim "$S0" '0,/<max_isometric_force>[^<]*</s//<max_isometric_force>-1</'
variant muscle_lopt_zero.osim "$S0" '0,/<optimal_fiber_length>[^<]*</s//<optimal_fiber_length>0</'
variant muscle_penn_90.osim "$S0" '0,/<pennation_angle_at_optimal>[^<]*</s//<pennation_angle_at_optimal>1.5707963267948966</'
for f in denormal_mass huge_translation huge_gravity huge_spline reversed_range dup_joint dup_marker muscle_fmax_neg \
  muscle_lopt_zero muscle_penn_90; do
  expect "osim_$f" "$f.osim:" model-info "in/$f.osim"
done
expect osim_huge_translation_id "huge_translation.osim:" id --model in/huge_translation.osim --kinematics in/kin.mot --cutoff -1 --output out/h.sto
expect osim_fifo "in/fifo: is not a regular file" model-info in/fifo
expect osim_dev_zero "/dev/zero: is not a regular file" model-info /dev/zero
expect osim_directory "in/folder: is a directory" model-info in/folder
expect osim_missing "in/none.osim: cannot open the model file" model-info in/none.osim

# ---- .trc -------------------------------------------------------------------------------------
T=in/markers.trc
awk 'NR==8{sub(/\t[^\t]*$/, "")} {print}' "$T" >in/short_row.trc
awk 'NR==8{$0=$0"\t1.0\t2.0"} {print}' "$T" >in/long_row.trc
cell inf_cell.trc "$T" 9 5 inf
cell word_cell.trc "$T" 9 5 abc
cell nan_time.trc "$T" 9 2 nan
cell back_time.trc "$T" 9 2 0
cell nan_rate.trc "$T" 3 1 nan
cell zero_rate.trc "$T" 3 1 0
cell units.trc "$T" 3 5 furlong
variant not_trc.trc "$T" '1s/.*/PathFileTipe 4/'
printf '\xEF\xBB\xBF' | cat - "$T" | LC_ALL=C sed '1s/PathFileType/PathFileTipe/' >in/bom_bad.trc
printf '\xEF\xBB\xBF' | cat - "$T" >in/bom_ok.trc
cell huge_cell.trc "$T" 9 5 1e300
for f in short_row long_row inf_cell huge_cell word_cell nan_time back_time nan_rate zero_rate units not_trc; do
  expect "trc_$f" "$f.trc:" ik --model "$M" --markers "in/$f.trc" --output "out/$f.mot"
done
cases=$((cases + 1))  # a BOM is skipped: this file reads (and IK runs on its frames)
if timeout -k 5 "$TIMEOUT" "$TS" ik --model "$M" --markers in/bom_ok.trc --output out/bom_ok.mot >out/bom_ok.stdout 2>&1; then
  passed=$((passed + 1))
else
  failures+=("trc_bom_ok: a .trc with a byte-order mark did not read: $(head -c 400 out/bom_ok.stdout)")
fi
expect trc_bom_bad "bom_bad.trc:1: not a .trc file" ik --model "$M" --markers in/bom_bad.trc --output out/b.mot
expect trc_fifo "in/fifo: is not a regular file" ik --model "$M" --markers in/fifo --output out/f.mot
expect trc_dev_zero "/dev/zero: is not a regular file" ik --model "$M" --markers /dev/zero --output out/f.mot
expect trc_directory "in/folder: is a directory" ik --model "$M" --markers in/folder --output out/f.mot

# ---- .mot / .sto (kinematics and, through the loads .xml, GRF) --------------------------------
K=in/kin.mot
cell nan_cell.mot "$K" 10 3 nan
cell inf_cell.mot "$K" 10 3 -inf
cell overflow_cell.mot "$K" 10 3 1e999
cell word_cell.mot "$K" 10 3 x1
cell back_time.mot "$K" 10 1 0
awk 'NR==10{sub(/\t[^\t]*$/, "")} {print}' "$K" >in/short_row.mot
variant in_degrees.mot "$K" 's/^inDegrees=yes/inDegrees=maybe/'
variant no_endheader.mot "$K" '/^endheader/d'
variant first_label.mot "$K" 's/^time\t/tiem\t/'
cell huge_cell.mot "$K" 10 3 1e300
for f in nan_cell inf_cell overflow_cell huge_cell word_cell back_time short_row in_degrees no_endheader first_label; do
  expect "mot_$f" "$f.mot:" id --model "$M" --kinematics "in/$f.mot" --cutoff -1 --output "out/$f.sto"
done
expect mot_fifo "in/fifo: is not a regular file" id --model "$M" --kinematics in/fifo --cutoff -1 --output out/f.sto
cell nan_grf.mot in/grf.mot 20 3 nan
variant nan_grf.xml in/loads.xml 's|<datafile>[^<]*<|<datafile>nan_grf.mot<|'
variant fifo_grf.xml in/loads.xml 's|<datafile>[^<]*<|<datafile>fifo<|'
variant dir_grf.xml in/loads.xml 's|<datafile>[^<]*<|<datafile>folder<|'
variant missing_grf.xml in/loads.xml 's|<datafile>[^<]*<|<datafile>none.mot<|'
variant malformed.xml in/loads.xml 's|</ExternalForce>|</ExternalFarce>|'
variant nan_cutoff.xml in/loads.xml 's|<datafile>|<lowpass_cutoff_frequency_for_load_kinematics>nan</lowpass_cutoff_frequency_for_load_kinematics><datafile>|'
expect grf_nan_cell "nan_grf.mot:20:3" id --model "$M" --kinematics "$K" --loads in/nan_grf.xml --cutoff -1 --output out/g.sto
cell huge_grf.mot in/grf.mot 20 3 1e300
variant huge_grf.xml in/loads.xml 's|<datafile>[^<]*<|<datafile>huge_grf.mot<|'
expect grf_huge_cell "huge_grf.mot:20:3" id --model "$M" --kinematics "$K" --loads in/huge_grf.xml --cutoff -1 --output out/g.sto
expect grf_fifo "in/fifo: is not a regular file" id --model "$M" --kinematics "$K" --loads in/fifo_grf.xml --cutoff -1 --output out/g.sto
expect grf_directory "in/folder: is a directory" id --model "$M" --kinematics "$K" --loads in/dir_grf.xml --cutoff -1 --output out/g.sto
expect grf_missing "none.mot: cannot open" id --model "$M" --kinematics "$K" --loads in/missing_grf.xml --cutoff -1 --output out/g.sto
expect xml_malformed "malformed.xml:" id --model "$M" --kinematics "$K" --loads in/malformed.xml --cutoff -1 --output out/g.sto
expect xml_nan_cutoff "nan_cutoff.xml:" id --model "$M" --kinematics "$K" --loads in/nan_cutoff.xml --cutoff -1 --output out/g.sto
expect xml_fifo "in/fifo: is not a regular file" trial-info --loads in/fifo
cell nan_stance_grf.mot in/grf.mot 150 3 nan
variant nan_stance_grf.xml in/loads.xml 's|<datafile>[^<]*<|<datafile>nan_stance_grf.mot<|'
expect trial_info_nan_grf "nan_stance_grf.mot" trial-info --loads in/nan_stance_grf.xml

# ---- outputs never replace inputs -------------------------------------------------------------
expect guard_errors_is_trc "output would overwrite an input" ik --model "$M" --markers "$T" --output out/g.mot --marker-errors "$T"
expect guard_errors_is_model "output would overwrite an input" ik --model "$M" --markers "$T" --output out/g.mot --marker-errors "$M"
expect guard_output_dotdot "output would overwrite an input" ik --model "$M" --markers "$T" --output in/../in/./markers.trc
expect guard_output_absolute "output would overwrite an input" id --model "$M" --kinematics in/kin.mot --cutoff -1 --output "$W/in/kin.mot"
ln -s kin.mot in/kin_link.mot
expect guard_output_link "in/kin_link.mot: --output is a symbolic link" id --model "$M" --kinematics "$K" --cutoff -1 --output in/kin_link.mot
expect guard_id_output_is_grf "output would overwrite an input" id --model "$M" --kinematics "$K" --loads in/loads.xml --cutoff -1 --output in/grf.mot
expect guard_same_outputs "same file as --output" ik --model "$M" --markers "$T" --output out/same.mot --marker-errors out/./same.mot
expect guard_fit_output_is_model "output would overwrite an input" fit-polynomials --model "$M" --output "$W/in/model.osim"
printf 'keep me\n' >in/readonly.sto
chmod 444 in/readonly.sto
expect guard_readonly "readonly.sto: the file is read-only" id --model "$M" --kinematics "$K" --cutoff -1 --output in/readonly.sto
expect guard_readonly_errors "readonly.sto: the file is read-only" ik --model "$M" --markers "$T" --output out/r.mot --marker-errors in/readonly.sto
expect guard_output_directory "in/folder: is a directory" id --model "$M" --kinematics "$K" --cutoff -1 --output in/folder
expect guard_output_fifo "in/fifo: is not a regular file" id --model "$M" --kinematics "$K" --cutoff -1 --output in/fifo

# ---- command-line numbers ---------------------------------------------------------------------
expect opt_cutoff_nan "--cutoff nan" id --model "$M" --kinematics "$K" --cutoff nan --output out/o.sto
expect opt_cutoff_inf "--cutoff inf" id --model "$M" --kinematics "$K" --cutoff inf --output out/o.sto
expect opt_cutoff_zero "--cutoff 0" id --model "$M" --kinematics "$K" --cutoff 0 --output out/o.sto
expect opt_cutoff_negative "--cutoff -5" id --model "$M" --kinematics "$K" --cutoff -5 --output out/o.sto
expect opt_lock_nan "--lock lumbar_bending=nan" ik --model "$M" --markers "$T" --output out/o.mot --lock lumbar_bending=nan
expect opt_lock_inf "--lock lumbar_bending=inf" ik --model "$M" --markers "$T" --output out/o.mot --lock lumbar_bending=inf
expect opt_lock_word "--lock lumbar_bending=x" ik --model "$M" --markers "$T" --output out/o.mot --lock lumbar_bending=x
expect opt_ik_start_nan "--start" ik --model "$M" --markers "$T" --output out/o.mot --start nan
expect opt_scan_nan "--scan-grf-offset" id --model "$M" --kinematics "$K" --loads in/loads.xml --cutoff -1 --output out/o.sto --scan-grf-offset nan
for n in 0 -5 100000000000 abc; do
  expect "opt_samples_$n" "--samples" fit-polynomials --model "$M" --output out/p.txt --samples "$n"
done
expect opt_validation_samples_0 "--validation-samples 0" fit-polynomials --model "$M" --output out/p.txt --validation-samples 0
expect opt_samples_huge "--samples 2000000" fit-polynomials --model "$M" --output out/p.txt --samples 2000000
expect opt_max_order_0 "--max-order 0" fit-polynomials --model "$M" --output out/p.txt --max-order 0
expect opt_strength_nan "--strength-scale nan" fit-polynomials --model "$M" --output out/p.txt --strength-scale nan
expect opt_threshold_nan "--threshold" trial-info --loads in/loads.xml --threshold nan
expect opt_search_frames "--search-frames -1" trial-info --loads in/loads.xml --search-frames -1

# ---- study files ------------------------------------------------------------------------------
study() {  # study NAME [EXTRA TOML LINES]: in/NAME.toml, a tiny torque-driven study of the demo trial
  local name=$1
  shift
  {
    printf '[model]\nfile = "model.osim"\nmuscles = false\n\n[contact]\ncalibrate = []\n\n'
    printf '[solver]\nmax_iterations = 0\n\n'
    printf '[output]\nfolder = "%s"\n\n' "$W/out/run_$name"
    printf '[[trial]]\nname = "%s"\nkinematics = "%s"\nloads = "%s"\nintervals = 4\n' "${TRIAL_NAME:-demo}" \
      "${TRIAL_KIN:-kin.mot}" "${TRIAL_LOADS:-loads.xml}"
    for l in "$@"; do printf '%s\n' "$l"; done
  } >"in/$name.toml"
}
TRIAL_NAME=../../x/sprint study name_dotdot
expect study_name_dotdot "name_dotdot.toml: trial.0.name: '../../x/sprint'" track in/name_dotdot.toml --no-report
TRIAL_NAME=a/b study name_slash
expect study_name_slash "name_slash.toml: trial.0.name" track in/name_slash.toml --no-report
TRIAL_KIN=fifo study kin_fifo
expect study_kin_fifo "in/fifo: is not a regular file" track in/kin_fifo.toml --no-report
TRIAL_KIN=folder study kin_dir
expect study_kin_dir "folder" track in/kin_dir.toml --no-report
cell nan_window.mot "$K" 40 3 nan
TRIAL_KIN=nan_window.mot study kin_nan
expect study_kin_nan "nan_window.mot:" track in/kin_nan.toml --no-report
TRIAL_LOADS=nan_stance_grf.xml study grf_nan
expect study_grf_nan "nan_stance_grf.mot" track in/grf_nan.toml --no-report
study bad_toml
printf 'intervals = "\n' >>in/bad_toml.toml
expect study_bad_toml "bad_toml.toml:" track in/bad_toml.toml --no-report
study bad_value
printf '[solver]\nmax_iterations = nan\n' >in/bad_value_tail
cat in/bad_value_tail >>in/bad_value.toml
expect study_bad_value "bad_value.toml:" track in/bad_value.toml --no-report
printf '\xEF\xBB\xBF' >in/bom_study.toml
printf '[model]\nfile = "model.osim"\nbogus = 1\n' >>in/bom_study.toml
expect study_bom "bom_study.toml:3" track in/bom_study.toml --no-report
expect study_fifo "in/fifo: is not a regular file" track in/fifo --no-report
study warm_fifo 'warm_start = "fifo"'
sed -i 's/^max_iterations = 0$/max_iterations = 0\nwarm_start = "fifo"/' in/warm_fifo.toml
sed -i '$d' in/warm_fifo.toml
expect study_warm_start_fifo "fifo" track in/warm_fifo.toml --no-report
study emg_fifo 'emg = ["fifo"]'
expect study_emg_fifo "in/fifo: is not a regular file" track in/emg_fifo.toml --no-report
study model_fifo
sed -i 's|^file = "model.osim"|file = "fifo"|' in/model_fifo.toml
expect study_model_fifo "in/fifo: is not a regular file" track in/model_fifo.toml --no-report

mkdir -p in/runf
cp in/kin.mot in/runf/demo_kinematics.mot
TRIAL_KIN=runf/demo_kinematics.mot study in_run_folder
sed -i "s|^folder = .*|folder = \"$W/in/runf\"|" in/in_run_folder.toml
expect study_input_in_run_folder "demo_kinematics.mot: trial.0.kinematics is in the run folder" track in/in_run_folder.toml --force --no-report

# The commands that fill a whole folder (synth, demo, check-derivatives): even with --force no
# input inside it is replaced.
mkdir -p in/synthdir in/demodir
cp "$M0" in/synthdir/model.osim
cp "$M0" in/demodir/model.osim
expect guard_synth_model_inside "lies inside the output folder" synth --phase max-velocity --model in/synthdir/model.osim --output in/synthdir --force
expect guard_synth_model_inside_dotdot "lies inside the output folder" synth --phase max-velocity --model in/synthdir/model.osim --output "$W/in/../in" --force
expect guard_demo_model_inside "lies inside the output folder" demo --model in/demodir/model.osim --output in/demodir --force
expect guard_check_output_run_folder "demo_kinematics.mot: trial.0.kinematics is in the run folder" check-derivatives in/in_run_folder.toml --output in/runf
TRIAL_NAME=$(head -c 10000000 /dev/zero | tr '\0' a) study name_10mb
expect study_name_10mb "a name of 10000000 characters" track in/name_10mb.toml --no-report

# Found by the fuzz corpus (tests/bad_input/fuzz): unbounded numbers, a huge direction count, a
# damaged run folder for the report, id's scan window without the scan.
study height_huge 'height = 1e308'
sed -i 's/^muscles = false$/muscles = false\nheight = 1e308/' in/height_huge.toml
sed -i '$d' in/height_huge.toml
expect study_height_huge "model.height' must be in [0.5, 3]" track in/height_huge.toml --no-report
expect study_margin_huge "bounds.margin' must be in [0, 10]" track in/in_run_folder.toml --output out/margin --no-report --set bounds.margin=1e308
expect check_directions_huge "--directions 1000000000, expected 1 to 1000" check-derivatives in/in_run_folder.toml --output out/dirs --directions 1000000000
expect id_start_nan "--start" id --model "$M" --kinematics "$K" --cutoff -1 --output out/s.sto --start nan
expect id_start_without_scan "--start and --end set the window of --scan-grf-offset" id --model "$M" --kinematics "$K" --cutoff -1 --output out/s.sto --start 0.1 --end 0.2
# Names the study gives the model, the layout, Ipopt and the warm start are checked before any
# trial is prepared: one stderr line, no preprocessing output first.
study weights_unknown '[weights]' 'coordinates = { nosuch = 1 }'
expect study_weights_coordinate_unknown "weights.coordinates names coordinate 'nosuch'" track in/weights_unknown.toml --no-report
study weight_huge '[weights]' 'kinematics_grf = 1e308'
expect study_weight_huge "expected a number of magnitude at most 1e9" track in/weight_huge.toml --no-report
study locks_kinematics 'ik_locks = { hip_flexion_r = 1 }'
expect study_ik_locks_without_markers "ik_locks holds coordinates in the inverse kinematics of a marker file" track in/locks_kinematics.toml --no-report
study calibrate_unknown
sed -i 's/^calibrate = \[\]$/calibrate = ["wheels"]/' in/calibrate_unknown.toml
expect study_calibrate_unknown "contact.calibrate: effect 'foot_contact' has no parameter 'wheels'" track in/calibrate_unknown.toml --no-report
study ipopt_unknown
sed -i 's/^max_iterations = 0$/max_iterations = 0\nipopt = { no_such_option = 1 }/' in/ipopt_unknown.toml
expect study_ipopt_unknown "solver.ipopt: Ipopt option 'no_such_option' = '1' was refused" track in/ipopt_unknown.toml --no-report
printf 'variable,time,value\nq_pelvis_tx,0.1,abc\n' >in/warm_bad.csv
study warm_bad_format
sed -i 's/^max_iterations = 0$/max_iterations = 0\nwarm_start = "warm_bad.csv"/' in/warm_bad_format.toml
expect study_warm_start_format "warm_bad.csv:2:3: column 'value': found 'abc', expected a number" track in/warm_bad_format.toml --no-report
TRIAL_NAME=$(printf 'de\tmo') study name_tab
expect study_name_control_character "holds a control character" track in/name_tab.toml --no-report
study stiffness_huge
sed -i 's/^calibrate = \[\]$/calibrate = []\nstiffness = { value = 1e300, upper = 1e300 }/' in/stiffness_huge.toml
expect study_contact_stiffness_huge "'contact.stiffness.value' = 1e+300, expected a number of magnitude at most 1e9" track in/stiffness_huge.toml --no-report
study ipopt_int_wrap
sed -i 's/^max_iterations = 0$/max_iterations = 0\nipopt = { max_iter = 4294967297 }/' in/ipopt_int_wrap.toml
expect study_ipopt_integer_range "an integer out of Ipopt's range" track in/ipopt_int_wrap.toml --no-report
study stage_typo
printf '\n[[solver.stage]]\nhesian = "gauss-newton"\n' >>in/stage_typo.toml
expect study_stage_unknown_key "unknown key 'solver.stage[0].hesian'" track in/stage_typo.toml --no-report

mkdir -p in/badrun
printf '{"converged": tru' >in/badrun/summary.json
if [ -z "${BAD_INPUT_SKIP_REPORT:-}" ]; then
  expect report_bad_summary "badrun/summary.json:1:" report in/badrun --output out/badrun_report
  expect report_output_is_file "is a file, expected a folder" report in/badrun --output in/kin.mot
else
  echo "bad_input: the 2 report cases skipped (no Python module for this build)"
fi

# ---- polynomial file (model.polynomials of a muscle-driven study) -----------------------------
poly() {  # poly NAME BODY: in/NAME.txt and in/NAME.toml naming it
  printf '%b' "$2" >"in/$1.txt"
  study "$1"
  sed -i "s|^muscles = false|polynomials = \"$1.txt\"|" "in/$1.toml"
}
P='# sprintsim MTU length polynomials, version 1\nmuscle m\ncoordinates hip_flexion_r\norder 1\nsamples 10\nerrors 0 0 0 0 0 0\nterms 2\n'
poly poly_terms "${P/terms 2/terms -5}0 0.1\n1 0.2\nend\n"
poly poly_exponent "${P}0 0.1\n1e9 0.2\nend\n"
poly poly_nan "${P}0 nan\n1 0.2\nend\n"
poly poly_keyword "${P/order 1/ordr 1}0 0.1\n1 0.2\nend\n"
poly poly_truncated "${P}0 0.1\n"
for f in poly_terms poly_exponent poly_nan poly_keyword poly_truncated; do
  expect "$f" "$f.txt:" track "in/$f.toml" --no-report
done

# ---- cases from the fuzz corpus (tests/bad_input/fuzz) ----------------------------------------
cell tiny_step.trc "$T" 8 2 1e-9
cell numframes.trc "$T" 3 3 5000
variant dup_label.trc "$T" '4s/\tLASI\t/\tRASI\t/'
for f in tiny_step numframes dup_label; do expect "trc_$f" "$f.trc:" ik --model "$M" --markers "in/$f.trc" --output "out/$f.mot"; done
expect trc_tiny_step_message "follows the previous row by 1e-09 s, expected a step of at least 1e-06 s" ik --model "$M" --markers in/tiny_step.trc --output out/ts.mot
sed 's/^inDegrees=yes/inDegrees=yes\ninDegrees=no/' in/kin.mot >in/indeg_twice.mot
expect mot_indegrees_twice "indeg_twice.mot:" id --model "$M" --kinematics in/indeg_twice.mot --cutoff 6 --output out/i.sto
python3 - <<'P'
s = open('in/loads.xml').read()
i = s.index('<ExternalForce'); j = s.index('</ExternalForce>') + len('</ExternalForce>')
open('in/dup_force.xml', 'w').write(s[:j] + s[i:j] + s[j:])
open('in/two_datafiles.xml', 'w').write(s.replace('</datafile>', '</datafile><datafile>grf.mot</datafile>'))
P
expect xml_dup_force "dup_force.xml:" id --model "$M" --kinematics in/kin.mot --loads in/dup_force.xml --cutoff 6 --output out/d.sto
expect xml_two_datafiles "two_datafiles.xml:" id --model "$M" --kinematics in/kin.mot --loads in/two_datafiles.xml --cutoff 6 --output out/d.sto
expect trialinfo_foot_without_stance "no stance of foot 'l'" trial-info --loads in/loads.xml --foot l
sed 's|calcn_r|nobody|' in/loads.xml >in/nobody.xml
expect trialinfo_body_no_foot "applied to 'nobody', expected a body whose name ends in _r" trial-info --loads in/nobody.xml
variant unknown_function.osim "$M" '0,/<Constant name="function">\(.*\)<\/Constant>/s//<MysteryFunction name="function">\1<\/MysteryFunction>/'
variant mass_hex.osim "$M" '0,/<mass>[^<]*</s//<mass>0x1p4</'
variant muscle_dup.osim "$S0" '0,/<DeGrooteFregly2016Muscle name="gem_r">/s//<DeGrooteFregly2016Muscle name="glut_med1_r">/'
variant muscle_no_name.osim "$S0" '0,/<DeGrooteFregly2016Muscle name="gem_r">/s//<DeGrooteFregly2016Muscle name="">/'
variant muscle_type.osim "$S0" '0,/<DeGrooteFregly2016Muscle name="gem_r">/s//<FooMuscle name="gem_r">/; 0,/<\/DeGrooteFregly2016Muscle>/s//<\/FooMuscle>/'
for f in unknown_function mass_hex muscle_dup muscle_no_name muscle_type; do expect "osim_$f" "$f.osim:" model-info "in/$f.osim"; done
expect cli_flag_value "--json takes no value" model-info "$M" --json=yes
expect cli_option_twice "--output given more than once" ik --model "$M" --markers "$T" --output out/a.mot --output out/b.mot
expect cli_empty_output "--output: expected a value, found ''" ik --model "$M" --markers "$T" --output ""
ln -sfn kin.mot in/kin_link.mot
expect guard_output_symlink "in/kin_link.mot: --marker-errors is a symbolic link" ik --model "$M" --markers "$T" --output out/a.mot --marker-errors in/kin_link.mot
expect guard_output_no_folder "--output names a file in out/none, which is not a folder" ik --model "$M" --markers "$T" --output out/none/a.mot
mkdir -p in/readonly && chmod 555 in/readonly
expect guard_output_readonly_folder "read-only folder in/readonly" ik --model "$M" --markers "$T" --output in/readonly/a.mot
expect guard_synth_readonly_folder "readonly is read-only" synth --phase max-velocity --output in/readonly/sub --model "$M"
printf 'NOPE 1\n' >in/w_unknown.txt
expect ik_weights_unknown "marker weights name marker 'NOPE'" ik --model "$M" --markers "$T" --output out/a.mot --weights in/w_unknown.txt
expect ik_no_frames "no frames inside the requested time range" ik --model "$M" --markers "$T" --output out/a.mot --start 100
study ipopt_output_file
sed -i 's/^max_iterations = 0$/max_iterations = 0\nipopt = { output_file = "kin.mot" }/' in/ipopt_output_file.toml
expect study_ipopt_output_file "Ipopt option 'output_file' names a file" track in/ipopt_output_file.toml --no-report
for opt in 'linear_solver = "ma57"' 'nlp_scaling_method = "equilibration-based"' 'linear_system_scaling = "mc19"' \
  'derivative_test = "second-order"'; do
  n=ipopt_$(printf '%s' "$opt" | cut -d' ' -f1)
  study "$n"
  sed -i "s/^max_iterations = 0$/max_iterations = 0\nipopt = { $opt }/" "in/$n.toml"
  expect "study_$n" "solver.ipopt: Ipopt option '$(printf '%s' "$opt" | cut -d' ' -f1)'" track "in/$n.toml" --no-report
done
study grf_bw_tiny '[bounds]' 'grf_bw = 1e-300'
expect study_grf_bound_tiny "bounds.grf_bw" track in/grf_bw_tiny.toml --no-report
warm() {  # warm NAME CSV-BODY NEEDLE: a study warm-started from in/NAME.csv
  printf 'variable,time,value\n%b' "$2" >"in/$1.csv"
  study "$1"
  sed -i "s/^max_iterations = 0$/max_iterations = 0\nwarm_start = \"$1.csv\"/" "in/$1.toml"
  expect "study_$1" "$3" track "in/$1.toml" --no-report
}
warm warm_long 'q[pelvis_tx]@demo.node0,0.1,1,7\n' "warm_long.csv:2: a row of 4 comma-separated fields, expected 3"
warm warm_dup 'q[pelvis_tx]@demo.node0,0.1,1\nq[pelvis_tx]@demo.node0,0.1,1\n' "warm_dup.csv:3: variable 'q[pelvis_tx]@demo.node0' appears again"
warm warm_same_time 'q[pelvis_tx]@demo.node0,0.1,1\nq[pelvis_tx]@demo.node1,0.1,2\n' "warm_same_time.csv:3: series 'q[pelvis_tx]@demo' has two values at time 0.1"
warm warm_empty '' "warm_empty.csv: no rows after the header"
warm warm_foreign 'zz_q[pelvis_tx]@demo.node0,0.1,1\n' "warm_foreign.csv: no series of this study's trials ('demo')"
warm warm_huge 'q[pelvis_tx]@demo.node0,0.1,1e308\n' "warm_huge.csv:2:3: column 'value': found '1e308'"
printf '[foot_contact]\nstiffness = nan\n' >in/params_nan.toml
study validate_base
expect validate_parameters_nan "params_nan.toml:2: 'foot_contact.stiffness' = nan" validate in/validate_base.toml --parameters in/params_nan.toml --no-report
printf '[contact]\nstiffness = 1\n' >in/params_effect.toml
expect validate_parameters_effect "params_effect.toml:1: effect 'contact' is not in this study" validate in/validate_base.toml --parameters in/params_effect.toml --no-report
expect synth_set_unknown "override 'no.such=1': unknown key" synth --phase max-velocity --output out/synth_set --model "$M" --set no.such=1
expect synth_polynomials_missing "in/none.txt: cannot open the polynomial file" synth --phase max-velocity --output out/synth_poly --model "$M" --polynomials in/none.txt
if [ -z "${BAD_INPUT_SKIP_REPORT:-}" ]; then
  expect report_output_is_run "is the run folder itself" report in/badrun --output in/badrun
  mkdir -p in/run_array in/run_nan in/run_escape in/run_fifo
  printf '[1, 2, 3]' >in/run_array/summary.json
  expect report_summary_shape "run_array/summary.json: expected an object whose 'trials'" report in/run_array --output out/ra
  printf '{"converged": true, "objective": NaN, "trials": {"demo": {}}}' >in/run_nan/summary.json
  expect report_summary_nan "run_nan/summary.json: the number NaN" report in/run_nan --output out/rn
  printf '{"converged": true, "trials": {"../../victim/x": {}}}' >in/run_escape/summary.json
  expect report_trial_escape "would leave the run folder" report in/run_escape --output out/re
  printf '{"converged": true, "trials": {"demo": {}}}' >in/run_fifo/summary.json
  mkfifo in/run_fifo/solution.csv
  expect report_fifo "run_fifo/solution.csv: is not a regular file" report in/run_fifo --output out/rf
fi
# Names with a line break or thousands of characters: still one line, at most 600 bytes.
variant newline_name.osim "$M" '0,/<Body name="torso">/s//<Body name="tor\&#10;so">/'
expect osim_newline_in_name "newline_name.osim:" model-info in/newline_name.osim
LONG=$(head -c 5000 /dev/zero | tr '\0' 'b')
variant long_ref.osim "$M" "0,/<socket_parent>\/bodyset\/pelvis<\/socket_parent>/s//<socket_parent>\/bodyset\/$LONG<\/socket_parent>/"
expect osim_long_name "long_ref.osim:" model-info in/long_ref.osim
expect cli_long_option "unknown option" model-info "$M" "--$LONG"
expect id_cutoff_tiny "expected at least 1e-4 of the sampling rate" id --model "$M" --kinematics in/kin.mot --cutoff 1e-300 --output out/c.sto
expect synth_intervals_huge "--intervals 1000000000, expected at most 2000" synth --phase max-velocity --output out/sy_huge --model "$M" --intervals 1000000000
expect study_set_line_break "holds a control character" track in/validate_base.toml --no-report --set $'solver.max_iterations=0\nmodel.file="x.osim"'
study kin_nul
sed -i 's|^kinematics = "kin.mot"|kinematics = "kin.mot\\u0000evil"|' in/kin_nul.toml
expect study_string_nul "holds a control character" track in/kin_nul.toml --no-report
printf 'time,TA,TA\n0,1,2\n0.5,1,2\n' >in/emg_dup.csv
study emg_dup 'emg = ["emg_dup.csv"]'
expect study_emg_duplicate_channel "emg_dup.csv:1: channel 'TA' is named twice" track in/emg_dup.toml --no-report
awk 'BEGIN{FS=OFS="\t"} NR>=8{$1=$1*1000} {print}' in/grf.mot >in/grf_ms.mot
sed 's|<datafile>[^<]*<|<datafile>grf_ms.mot<|' in/loads.xml >in/loads_ms.xml
expect id_grf_milliseconds "grf_ms.mot: sampled at" id --model "$M" --kinematics in/kin.mot --loads in/loads_ms.xml --cutoff 6 --output out/ms.sto
study ipopt_manual
sed -i 's/^max_iterations = 0$/max_iterations = 0\nipopt = { print_options_documentation = "yes" }/' in/ipopt_manual.toml
expect study_ipopt_manual "Ipopt option 'print_options_documentation'" track in/ipopt_manual.toml --no-report
expect ik_lock_twice "names coordinate 'lumbar_bending' twice" ik --model "$M" --markers "$T" --output out/l.mot --lock lumbar_bending=1 --lock lumbar_bending=2
# diagnose: its own options and names, checked before the baseline is solved.
expect diagnose_unknown_candidate "--candidates: 'nosuch' is not a candidate of this study" diagnose in/validate_base.toml --output out/dg --candidates drag.drag_area,nosuch
expect diagnose_resolves_zero "--resolves in [1, 10]" diagnose in/validate_base.toml --output out/dg --resolves 0
expect diagnose_threshold_nan "--null-threshold must be in [0, 1)" diagnose in/validate_base.toml --output out/dg --null-threshold nan
expect diagnose_mesh_check_zero "--mesh-check must be in [1, 8]" diagnose in/validate_base.toml --output out/dg --mesh-check 0
expect diagnose_probe_negative "--probe-wrench must be in [0, 2]" diagnose in/validate_base.toml --output out/dg --probe-wrench -1
expect study_pelvis_wrench_range "bounds.pelvis_wrench" track in/validate_base.toml --no-report --set bounds.pelvis_wrench=5
expect diagnose_output_is_a_file "the diagnosis folder: in/kin.mot is not a folder" diagnose in/validate_base.toml --output in/kin.mot
printf '[effects.drag]\ndrag_coefficient = 0.8\narea = 3\n' >in/effects_key.toml
expect synth_effects_unknown_key "effects_key.toml:3: 'effects.drag.area' is not a settable effect" synth --phase max-velocity --output out/se --effects in/effects_key.toml
printf '[effects.mtp_spring]\nstiffness = -5\n' >in/effects_range.toml
expect synth_effects_out_of_range "effects_range.toml:2: 'effects.mtp_spring.stiffness' must be a number in [0, 1000]" synth --phase max-velocity --output out/se --effects in/effects_range.toml
printf 'drag = 1\n' >in/effects_top.toml
expect synth_effects_top_level "effects_top.toml:1: key 'drag', expected [effects.*] tables" synth --phase max-velocity --output out/se --effects in/effects_top.toml

echo "bad_input: $passed of $cases cases passed"
if [ "${#failures[@]}" -gt 0 ]; then
  printf '  FAILED %s\n' "${failures[@]}"
  exit 1
fi
