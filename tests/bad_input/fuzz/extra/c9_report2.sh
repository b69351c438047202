. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
R=out/base/run
rr() { local n=$1 mode=$2; shift 2; rm -rf in/$n; cp -r $R in/$n; ( cd in/$n && eval "$@" ); run $mode report $n report in/$n --output out/$n/rep; }
rr r_meas_inf bad "awk 'BEGIN{FS=OFS=\"\t\"} NR>8{\$3=\"inf\"} {print}' demo_kinematics_measured.mot >t && mv t demo_kinematics_measured.mot"
rr r_meas_huge any "awk 'BEGIN{FS=OFS=\"\t\"} NR>8{\$3=1e300} {print}' demo_grf_measured.mot >t && mv t demo_grf_measured.mot"
rr r_meas_fifo bad "rm demo_grf_measured.mot; mkfifo demo_grf_measured.mot"
rr r_meas_devzero bad "rm demo_grf_measured.mot; ln -s /dev/zero demo_grf_measured.mot"
rr r_sol_fifo bad "rm solution.csv; mkfifo solution.csv"
rr r_sol_inf bad "awk -F, 'NR==5{\$3=\"inf\"} {print}' OFS=, solution.csv >t && mv t solution.csv"
rr r_sol_huge any "awk -F, 'NR>1{\$3=\"1e300\"} {print}' OFS=, solution.csv >t && mv t solution.csv"
rr r_sol_garbage bad "head -c 3000 /dev/urandom >solution.csv"
rr r_meas_garbage bad "head -c 3000 /dev/urandom >demo_kinematics_measured.mot"
rr r_meas_cut bad "head -c 1500 demo_grf_measured.mot >t && mv t demo_grf_measured.mot"
rr r_layout_nan any "sed -i '0,/<radius>[^<]*</s//<radius>nan</' contact_layout.xml"
rr r_layout_empty bad ": >contact_layout.xml"
rr r_layout_fifo bad "rm contact_layout.xml; mkfifo contact_layout.xml"
rr r_sum_touchdown_str bad "sed -i 's/\"touchdown_s\": [^,]*/\"touchdown_s\": \"soon\"/' summary.json"
rr r_sum_rmsd_nan any "sed -i '0,/\"rmsd\": {/s//\"rmsd\": {\"x\": NaN, /' summary.json"
# trial name escaping the run folder: files there, figure written outside the report folder?
rm -rf in/r_esc in/victim; mkdir -p in/r_esc/run in/victim; cp -r $R/. in/r_esc/run/
for f in $R/demo_*; do b=$(basename $f); cp $f in/victim/${b/demo/x}; done
sed -i 's/"demo"/"..\/..\/victim\/x"/g' in/r_esc/run/summary.json; sed -i 's/@demo\./@..\/..\/victim\/x./g' in/r_esc/run/solution.csv
run bad report r_trial_escape report in/r_esc/run --output in/r_esc/rep
ls in/r_esc in/r_esc/rep in/victim 2>&1 | tr '\n' ' ' >out/r_trial_escape/listing.txt
