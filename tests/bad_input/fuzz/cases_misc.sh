#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"
mk() { # mk NAME SEDSCRIPT [APPEND]
cat >in/s3_$1.toml <<T
[model]
file = "model.osim"
muscles = false

[contact]
calibrate = []

[solver]
max_iterations = 0

[output]
folder = "$W/out/misc_$1/run"

[[trial]]
name = "demo"
kinematics = "kin.mot"
loads = "loads.xml"
intervals = 4
T
[ -n "$2" ] && sed -i "$2" in/s3_$1.toml
[ -n "${3:-}" ] && printf '%b\n' "$3" >>in/s3_$1.toml
return 0
}
mk ipopt_abs_input "s|^max_iterations = 0|max_iterations = 0\nipopt = { output_file = \"$W/in/kin.mot\" }|"; run bad toml misc_ipopt_abs_input track in/s3_ipopt_abs_input.toml --no-report
mk ipopt_abs_input2 "s|^max_iterations = 0|max_iterations = 0\nipopt = { output_file = \"$W/in/emg.csv\", print_level = 5 }|"; run bad toml misc_ipopt_abs_input2 track in/s3_ipopt_abs_input2.toml --no-report
# ---------- warm start solution.csv ----------
SOL=out/misc_base/run/solution.csv
mk base ''; run any warm misc_base track in/s3_base.toml --no-report
cp $SOL in/sol.csv; head -3 in/sol.csv >"$W/sol_head.txt"
w() { mk $1 "s|^max_iterations = 0|max_iterations = 0\nwarm_start = \"$2\"|"; run bad warm misc_$1 track in/s3_$1.toml --no-report; }
awk -F, 'NR==5{$3="nan"} {print}' OFS=, in/sol.csv >in/sol_nan.csv; w warm_nan sol_nan.csv
awk -F, 'NR==5{$3="1e999"} {print}' OFS=, in/sol.csv >in/sol_ovf.csv; w warm_ovf sol_ovf.csv
awk -F, 'NR==5{$3="abc"} {print}' OFS=, in/sol.csv >in/sol_word.csv; w warm_word sol_word.csv
awk -F, 'NR==5{NF=2} {print}' OFS=, in/sol.csv >in/sol_short.csv; w warm_short sol_short.csv
awk -F, 'NR==5{$0=$0",7"} {print}' OFS=, in/sol.csv >in/sol_long.csv; w warm_long sol_long.csv
head -1 in/sol.csv >in/sol_header_only.csv; w warm_header_only sol_header_only.csv
printf '' >in/sol_empty.csv; w warm_empty sol_empty.csv
awk -F, 'NR>1{$1="zz_"$1} {print}' OFS=, in/sol.csv >in/sol_unknown_vars.csv; w warm_unknown_vars sol_unknown_vars.csv
awk -F, 'NR>1 && $2!=""{$2=-$2} {print}' OFS=, in/sol.csv >in/sol_neg_time.csv; w warm_neg_time sol_neg_time.csv
awk -F, 'NR>1 && $2!=""{$2=0} {print}' OFS=, in/sol.csv >in/sol_same_time.csv; w warm_same_time sol_same_time.csv
awk -F, 'NR>1 && $2!=""{$2="nan"} {print}' OFS=, in/sol.csv >in/sol_nan_time.csv; w warm_nan_time sol_nan_time.csv
awk -F, 'NR>1{$3="1e308"} {print}' OFS=, in/sol.csv >in/sol_huge.csv; w warm_huge sol_huge.csv
sed 's/,/;/g' in/sol.csv >in/sol_semicolon.csv; w warm_semicolon sol_semicolon.csv
mkdir -p in/runlike; cp in/sol.csv in/runlike/; w warm_runfolder runlike
mkdir -p in/emptyrun; w warm_empty_folder emptyrun
w warm_fifo_path fifo
python3 -c "
L=open('in/sol.csv').read().split('\n'); L.insert(5,L[4]); open('in/sol_dup.csv','w').write('\n'.join(L))"; w warm_dup_row sol_dup.csv
# ---------- polynomial files (muscle-driven sprinter study) ----------
pmk() { # pmk NAME [MODE] ; study with sprinter + polynomials in/NAME.txt
cat >in/p_$1.toml <<T
[model]
file = "sprinter.osim"
polynomials = "$1.txt"
[contact]
calibrate = []
[solver]
max_iterations = 0
[output]
folder = "$W/out/poly_$1/run"
[[trial]]
name = "sprint"
kinematics = "skin.mot"
loads = "sloads.xml"
intervals = 2
search_frames = 120
T
run "${2:-bad}" poly poly_$1 track in/p_$1.toml --no-report
}
cp in/poly.txt in/pl_ok.txt; pmk pl_ok any  # the unedited file: exit 1 (no iterations), never 2
python3 - <<'P'
import re
W='in/'
s=open(W+'poly.txt').read()
def out(n,t): open(W+n+'.txt','w').write(t)
out('pl_missing_muscle', re.sub(r'muscle glut_med1_r\n.*?(?=\nmuscle )', '', s, count=1, flags=re.S))
out('pl_dup_muscle', s + s[s.index('muscle glut_med1_r'):s.index('\nmuscle ',s.index('muscle glut_med1_r'))+1])
out('pl_unknown_muscle', s.replace('muscle glut_med1_r','muscle nosuch_r',1))
out('pl_unknown_coord', s.replace('coordinates hip_flexion_r hip_adduction_r hip_rotation_r','coordinates hip_flexion_r hip_adduction_r nosuch',1))
out('pl_terms_lie_big', s.replace('terms 84','terms 85',1))
out('pl_terms_lie_small', s.replace('terms 84','terms 83',1))
out('pl_terms_huge', s.replace('terms 84','terms 99999999999',1))
out('pl_order_neg', s.replace('order 6','order -1',1))
out('pl_exponent_neg', s.replace('\n0 0 1 -0.012573433765611038','\n0 0 -1 -0.012573433765611038',1))
out('pl_exponent_frac', s.replace('\n0 0 1 -0.012573433765611038','\n0 0 1.5 -0.012573433765611038',1))
out('pl_coef_inf', s.replace('\n0 0 1 -0.012573433765611038','\n0 0 1 inf',1))
out('pl_coef_huge', s.replace('\n0 0 1 -0.012573433765611038','\n0 0 1 1e300',1))
out('pl_coef_missing', s.replace('\n0 0 1 -0.012573433765611038','\n0 0 1',1))
out('pl_errors_nan', re.sub(r'errors [^\n]*','errors nan 0 0 0 0 0',s,count=1))
out('pl_no_header', s.split('\n',4)[4])
out('pl_bad_version', s.replace('version 1','version 99',1))
out('pl_switch_bad', s.replace('terms 84','switch hip_flexion_r nan\nterms 84',1))
out('pl_switch_unknown', s.replace('terms 84','switch nosuch 0.1\nterms 84',1))
out('pl_segment_neg', s.replace('terms 84','segment 0 1 -1\nterms 84',1))
out('pl_segment_range', s.replace('terms 84','segment 5 99 0.01\nterms 84',1))
out('pl_empty', '')
out('pl_only_comments', '# sprintsim MTU length polynomials, version 1\n')
out('pl_crlf', s.replace('\n','\r\n'))
out('pl_coords_empty', s.replace('coordinates hip_flexion_r hip_adduction_r hip_rotation_r','coordinates',1))
out('pl_coords_dup', s.replace('coordinates hip_flexion_r hip_adduction_r hip_rotation_r','coordinates hip_flexion_r hip_flexion_r hip_rotation_r',1))
P
for f in pl_missing_muscle pl_dup_muscle pl_unknown_muscle pl_unknown_coord pl_terms_lie_big pl_terms_lie_small pl_terms_huge pl_order_neg pl_exponent_neg pl_exponent_frac pl_coef_inf pl_coef_huge pl_coef_missing pl_errors_nan pl_no_header pl_bad_version pl_switch_bad pl_switch_unknown pl_segment_neg pl_segment_range pl_empty pl_only_comments pl_coords_empty pl_coords_dup; do pmk $f; done
pmk pl_crlf any  # Windows line ends are the same file
