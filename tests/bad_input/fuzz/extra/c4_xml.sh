. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
xl() { run "${2:-bad}" xml "x_$1" id --model $M --kinematics $K --loads in/$1.xml --cutoff 6 --output "out/x_$1/id.sto"; }
py() { python3 -c "
s=open('in/loads.xml').read()
$2
open('in/$1.xml','w').write(s)"; }
py xl_left_foot "s=s.replace('calcn_r','calcn_l')"; xl xl_left_foot any
py xl_two_feet "i=s.index('<ExternalForce'); j=s.index('</ExternalForce>')+16; f=s[i:j].replace('RightGRF','LeftGRF').replace('calcn_r','calcn_l'); s=s[:j]+f+s[j:]"; xl xl_two_feet any
py xl_same_name "i=s.index('<ExternalForce'); j=s.index('</ExternalForce>')+16; f=s[i:j].replace('calcn_r','calcn_l'); s=s[:j]+f+s[j:]"; xl xl_same_name any
py xl_body_torso "s=s.replace('<applied_to_body>calcn_r','<applied_to_body>torso')"; xl xl_body_torso any
py xl_expr_body "s=s.replace('<force_expressed_in_body>ground','<force_expressed_in_body>calcn_r')"; xl xl_expr_body any
py xl_point_body "s=s.replace('<point_expressed_in_body>ground','<point_expressed_in_body>tibia_r')"; xl xl_point_body any
py xl_no_point "s=s.replace('<point_identifier>ground_force_r_p</point_identifier>','')"; xl xl_no_point any
py xl_no_torque "s=s.replace('<torque_identifier>ground_torque_r_</torque_identifier>','')"; xl xl_no_torque any
py xl_data_source "s=s.replace('<force_identifier>','<data_source_name>Unassigned</data_source_name><force_identifier>')"; xl xl_data_source any
py xl_abs_datafile "s=s.replace('<datafile>grf.mot','<datafile>$FUZZ/w/in/grf.mot')"; xl xl_abs_datafile any
py xl_dotdot_datafile "s=s.replace('<datafile>grf.mot','<datafile>../in/./grf.mot')"; xl xl_dotdot_datafile any
py xl_space_datafile "s=s.replace('<datafile>grf.mot','<datafile>  grf.mot  ')"; xl xl_space_datafile any
py xl_datafile_newline "s=s.replace('<datafile>grf.mot','<datafile>gr&#10;f.mot')"; xl xl_datafile_newline
py xl_datafile_long "s=s.replace('<datafile>grf.mot','<datafile>'+'d'*5000+'.mot')"; xl xl_datafile_long
py xl_datafile_trc "s=s.replace('<datafile>grf.mot','<datafile>markers.trc')"; xl xl_datafile_trc
py xl_datafile_osim "s=s.replace('<datafile>grf.mot','<datafile>model.osim')"; xl xl_datafile_osim
py xl_datafile_fifo "s=s.replace('<datafile>grf.mot','<datafile>fifo')"; xl xl_datafile_fifo
py xl_datafile_devzero "s=s.replace('<datafile>grf.mot','<datafile>/dev/zero')"; xl xl_datafile_devzero
py xl_datafile_urandom "s=s.replace('<datafile>grf.mot','<datafile>/dev/urandom')"; xl xl_datafile_urandom
py xl_body_newline "s=s.replace('<applied_to_body>calcn_r','<applied_to_body>cal&#10;cn_r')"; xl xl_body_newline
py xl_body_long "s=s.replace('<applied_to_body>calcn_r','<applied_to_body>'+'B'*5000)"; xl xl_body_long
py xl_force_id_long "s=s.replace('ground_force_r_v<','F'*5000+'<')"; xl xl_force_id_long
py xl_opensim3 "s=s.replace('<objects>','<objects>').replace('Version=\"40000\"','Version=\"30000\"')"; xl xl_opensim3 any
py xl_ext_entity "s=s.replace('<OpenSimDocument','<!DOCTYPE d [<!ENTITY e SYSTEM \"/etc/hostname\">]>\n<OpenSimDocument',1).replace('<applied_to_body>calcn_r','<applied_to_body>&e;')"; xl xl_ext_entity
py xl_cutoff_neg "s=s.replace('<datafile>','<external_loads_model_kinematics_file>kin.mot</external_loads_model_kinematics_file><lowpass_cutoff_frequency_for_load_kinematics>-1</lowpass_cutoff_frequency_for_load_kinematics><datafile>')"; xl xl_cutoff_neg any
py xl_kinfile_missing "s=s.replace('<datafile>','<external_loads_model_kinematics_file>nope.mot</external_loads_model_kinematics_file><datafile>')"; xl xl_kinfile_missing any
py xl_empty_objects "import re; s=re.sub(r'<objects>.*</objects>','<objects/>',s,flags=re.S)"; xl xl_empty_objects
py xl_force_attr_only "s=s.replace('<ExternalForce name=\"RightGRF\">','<ExternalForce>')"; xl xl_force_attr_only any
# trial-info on them
run bad xml ti_datafile_newline trial-info --loads in/xl_datafile_newline.xml
run any xml ti_left trial-info --loads in/xl_left_foot.xml --foot l
run any xml ti_two_feet trial-info --loads in/xl_two_feet.xml --foot l --json
run bad xml ti_threshold_neg trial-info --loads $X --threshold -1
run any xml ti_threshold_0 trial-info --loads $X --threshold 0
run any xml ti_search_0 trial-info --loads $X --search-frames 0
run bad xml ti_kin_trc trial-info --loads $X --kinematics $T
run bad xml ti_kin_is_loads trial-info --loads $X --kinematics $X
run bad xml ti_foot_empty trial-info --loads $X --foot ""
run bad xml ti_foot_long trial-info --loads $X --foot "$(printf 'f%.0s' {1..3000})"
run bad xml ti_foot_nl trial-info --loads $X --foot $'r\nl'
run bad xml ti_threshold_huge trial-info --loads $X --threshold 1e300
run bad xml ti_search_frac trial-info --loads $X --search-frames 1.5
