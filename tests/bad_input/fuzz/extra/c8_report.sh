. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
R=out/base/run
rr() { local n=$1 mode=$2; shift 2; rm -rf in/$n; cp -r $R in/$n; ( cd in/$n && eval "$@" ); run $mode report $n report in/$n --output out/$n/rep; }
run any report r_ok report $R --output out/r_ok/rep
rr r_sum_nan any "python3 -c \"import json; d=json.load(open('summary.json')); d['iterations']=float('nan'); json.dump(d,open('summary.json','w'))\"; sed -i 's/\"objective\": [^,]*/\"objective\": NaN/' summary.json"
rr r_sum_inf any "sed -i 's/\"objective\": [^,]*/\"objective\": Infinity/' summary.json"
rr r_sum_array bad "echo '[1,2,3]' >summary.json"
rr r_sum_types bad "python3 -c \"import json; d=json.load(open('summary.json')); d['converged']='yes'; d['trials']=5; json.dump(d,open('summary.json','w'))\""
rr r_sum_deep bad "python3 -c \"open('summary.json','w').write('['*100000+']'*100000)\""
rr r_sum_empty bad ": >summary.json"
rr r_sum_dir bad "rm summary.json; mkdir summary.json"
rr r_sum_fifo bad "rm summary.json; mkfifo summary.json"
rr r_kin_fifo bad "rm demo_kinematics.mot; mkfifo demo_kinematics.mot"
rr r_kin_devzero bad "rm demo_kinematics.mot; ln -s /dev/zero demo_kinematics.mot"
rr r_grf_missing any "rm demo_grf.mot"
rr r_kin_exp_missing any "rm demo_kinematics_experimental.mot"
rr r_mom_cols any "awk 'BEGIN{FS=OFS=\"\t\"} {NF=NF-2} {print}' demo_moments.sto >t && mv t demo_moments.sto"
rr r_kin_huge any "awk 'BEGIN{FS=OFS=\"\t\"} NR>8{\$3=1e300} {print}' demo_kinematics.mot >t && mv t demo_kinematics.mot"
rr r_kin_inf any "awk 'BEGIN{FS=OFS=\"\t\"} NR>8{\$3=\"inf\"} {print}' demo_kinematics.mot >t && mv t demo_kinematics.mot"
rr r_rmsd_nan any "sed -i '2s/,[^,]*$/,nan/' demo_rmsd.csv"
rr r_rmsd_garbage any "head -c 500 /dev/urandom >demo_rmsd.csv"
rr r_layout_bad bad "echo '<x' >contact_layout.xml"
rr r_params_bad any "echo 'a = = 1' >parameters.toml"
rr r_study_bad any "echo 'a = = 1' >study.toml"
rr r_sum_trial_unknown any "python3 -c \"import json; d=json.load(open('summary.json')); s=json.dumps(d).replace('\\\"demo\\\"','\\\"ghost\\\"'); open('summary.json','w').write(s)\""
rr r_sum_trial_dotdot bad "python3 -c \"import json; d=json.load(open('summary.json')); s=json.dumps(d).replace('\\\"demo\\\"','\\\"../../../../etc/passwd\\\"'); open('summary.json','w').write(s)\""
rr r_sum_trial_nl bad "python3 -c \"import json; d=json.load(open('summary.json')); s=json.dumps(d).replace('\\\"demo\\\"','\\\"de\\\\\\\\nmo\\\"'); open('summary.json','w').write(s)\""
rr r_kin_unicode any "sed -i '7s/pelvis_tilt/pélvis✓/' demo_kinematics.mot"
rr r_kin_one_row any "head -8 demo_kinematics.mot >t && mv t demo_kinematics.mot"
rr r_kin_symlink_out any "rm demo_kinematics.mot; ln -s ../../in/kin.mot demo_kinematics.mot"
rm -rf in/r_ro; cp -r $R in/r_ro; chmod -R a-w in/r_ro; run bad report r_readonly_default report in/r_ro
rm -rf in/r_rep; cp -r $R in/r_rep; run any report r_output_sub_of_run report in/r_rep --output in/r_rep/sub/rep
ln -sfn r_rep in/r_replink; run bad report r_output_symlink_to_run report in/r_rep --output in/r_replink
run any report r_output_parent report in/r_rep --output in
run bad report r_output_empty report in/r_rep --output ""
run bad report r_run_empty report ""
