#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"; M=in/model.osim; K=in/kin.mot; G=in/grf.mot; X=in/loads.xml
cell() { awk -v L="$3" -v C="$4" -v V="$5" 'BEGIN{FS=OFS="\t"} NR==L{$C=V} {print}' "$2" >"in/$1"; }
idk() { run "${2:-bad}" mot "mot_$1" id --model $M --kinematics "in/$1.mot" --cutoff 6 --output "out/mot_$1/id.sto"; }
sed 's/^nRows=.*/nRows=5/' $K >in/m_nrows_small.mot; idk m_nrows_small any
sed 's/^nRows=.*/nRows=99999999999/' $K >in/m_nrows_huge.mot; idk m_nrows_huge any
sed 's/^nRows=.*/nRows=-3/' $K >in/m_nrows_neg.mot; idk m_nrows_neg any
sed 's/^nColumns=.*/nColumns=3/' $K >in/m_ncols_lie.mot; idk m_ncols_lie any
sed 's/^nColumns=.*/nColumns=abc/' $K >in/m_ncols_word.mot; idk m_ncols_word any
sed 's/^inDegrees=yes/inDegrees=no/' $K >in/m_indeg_no.mot; idk m_indeg_no any
sed 's/^inDegrees=yes/inDegrees=/' $K >in/m_indeg_empty.mot; idk m_indeg_empty
sed 's/^inDegrees=yes/inDegrees=YES/' $K >in/m_indeg_caps.mot; idk m_indeg_caps any
sed '/^inDegrees/d' $K >in/m_indeg_missing.mot; idk m_indeg_missing any
sed 's/^inDegrees=yes/inDegrees=yes\ninDegrees=no/' $K >in/m_indeg_twice.mot; idk m_indeg_twice
sed 's/^version=1/version=99/' $K >in/m_version.mot; idk m_version any
sed 's/^endheader/endheader\nendheader/' $K >in/m_endheader_twice.mot; idk m_endheader_twice
cell m_dup_time.mot $K 10 1 0.01; sed -i '11s/^[^\t]*/0.01/' in/m_dup_time.mot; idk m_dup_time
cell m_time_nan.mot $K 10 1 nan; idk m_time_nan
cell m_time_huge.mot $K 128 1 1e300; idk m_time_huge any
awk 'BEGIN{FS=OFS="\t"} NR>=8{$1=0.005*(NR-8)*1e-12} {print}' $K >in/m_tiny_dt.mot; idk m_tiny_dt any
awk 'BEGIN{FS=OFS="\t"} NR==7{$2="pelvis_list"} {print}' $K >in/m_dup_column.mot; idk m_dup_column
awk 'BEGIN{FS=OFS="\t"} {NF=NF-1} {print}' $K | sed 's/^nColumns=19/nColumns=18/' >in/m_missing_col.mot; idk m_missing_col any
awk 'BEGIN{FS=OFS="\t"} {$3=""; print}' $K | sed 's/\t\t/\t/' >in/m_drop_pelvis_list.mot; idk m_drop_pelvis_list any
awk 'BEGIN{FS=OFS="\t"} NR==7{$3="pélvis_líst✓"} {print}' $K >in/m_unicode_col.mot; idk m_unicode_col any
awk 'BEGIN{FS=OFS="\t"} NR==7{$3=""} {print}' $K >in/m_empty_label.mot; idk m_empty_label
awk 'BEGIN{FS=OFS="\t"} NR>=8{$12=1e6} {print}' $K >in/m_knee_huge.mot; idk m_knee_huge any
awk 'BEGIN{FS=OFS="\t"} NR>=8{$12=1e300} {print}' $K >in/m_knee_1e300.mot; idk m_knee_1e300
head -8 $K >in/m_one_row.mot; idk m_one_row
head -9 $K >in/m_two_rows.mot; idk m_two_rows any
head -7 $K >in/m_no_rows.mot; idk m_no_rows
sed '8,$s/\t/ /g' $K >in/m_space_sep.mot; idk m_space_sep any
sed 's/$/\r/' $K >in/m_crlf.mot; idk m_crlf any
python3 -c "open('in/m_huge_line.mot','w').write('x\nversion=1\n'+'y'*30000000+'\nendheader\n')"; idk m_huge_line
printf 'only\nendheader\ntime\n' >in/m_time_only.mot; idk m_time_only
printf '\xff\xfe\x00\x01garbage' >in/m_binary.mot; idk m_binary
# .sto kinematics for ik/id/trial-info
run bad mot mot_trialinfo_kin_dup_time trial-info --loads $X --kinematics in/m_dup_time.mot
run bad mot mot_trialinfo_kin_one_row trial-info --loads $X --kinematics in/m_one_row.mot
# GRF .mot through loads xml
g() { sed "s|<datafile>[^<]*<|<datafile>$1.mot<|" $X >in/$1.xml; run "${2:-bad}" mot "grf_$1" id --model $M --kinematics $K --loads in/$1.xml --cutoff 6 --output "out/grf_$1/id.sto"; }
awk 'BEGIN{FS=OFS="\t"} NR==7{$2="ground_force_r_wx"} {print}' $G >in/g_wrong_col.mot; g g_wrong_col
awk 'BEGIN{FS=OFS="\t"} {NF=NF-3} {print}' $G | sed 's/^nColumns=10/nColumns=7/' >in/g_no_torque.mot; g g_no_torque any
cell g_back_time.mot $G 300 1 0.1; g g_back_time
awk 'BEGIN{FS=OFS="\t"} NR>=8{$1=$1+100} {print}' $G >in/g_shift.mot; g g_shift
awk 'BEGIN{FS=OFS="\t"} NR>=8{$3=0} {print}' $G >in/g_no_force.mot; g g_no_force any
awk 'BEGIN{FS=OFS="\t"} NR>=8{$3=-$3} {print}' $G >in/g_neg_vert.mot; g g_neg_vert any
awk 'BEGIN{FS=OFS="\t"} NR>=8{$3=$3*1e300} {print}' $G >in/g_huge.mot; g g_huge
awk 'BEGIN{FS=OFS="\t"} NR>=8 && NR%2{$1=$1} NR>=8 && NR%2==0{next} {print}' $G >in/g_half.mot; g g_half any
sed 's/^nRows=601/nRows=2/' $G >in/g_nrows.mot; g g_nrows any
# ExternalLoads XML
xl() { run "${2:-bad}" xml "xml_$1" id --model $M --kinematics $K --loads in/$1.xml --cutoff 6 --output "out/xml_$1/id.sto"; }
sed 's|<datafile>[^<]*</datafile>||' $X >in/x_no_datafile.xml; xl x_no_datafile
sed 's|<datafile>[^<]*<|<datafile><|' $X >in/x_empty_datafile.xml; xl x_empty_datafile
sed 's|<datafile>[^<]*<|<datafile>.<|' $X >in/x_dot_datafile.xml; xl x_dot_datafile
sed 's|<datafile>[^<]*<|<datafile>loads.xml<|' $X >in/x_self_datafile.xml; xl x_self_datafile
sed 's|<datafile>[^<]*<|<datafile>/dev/null<|' $X >in/x_devnull.xml; xl x_devnull
sed 's|calcn_r|nobody|' $X >in/x_missing_body.xml; xl x_missing_body
sed 's|<applied_to_body>calcn_r|<applied_to_body>|' $X >in/x_empty_body.xml; xl x_empty_body
sed 's|ground_force_r_v<|ground_force_q_v<|' $X >in/x_wrong_force_id.xml; xl x_wrong_force_id
sed 's|ground_force_r_p<|nope_p<|' $X >in/x_wrong_point_id.xml; xl x_wrong_point_id
sed 's|ground_torque_r_<|nope_t<|' $X >in/x_wrong_torque_id.xml; xl x_wrong_torque_id
sed 's|<force_expressed_in_body>ground|<force_expressed_in_body>moon|' $X >in/x_expr_missing.xml; xl x_expr_missing
python3 -c "import re,sys; s=open('$X').read(); open('in/x_no_forces.xml','w').write(re.sub(r'<ExternalForce name=\"RightGRF\">.*?</ExternalForce>', '', s, flags=re.S))"; xl x_no_forces
python3 - <<'P'
s=open('in/loads.xml').read()
i=s.index('<ExternalForce'); j=s.index('</ExternalForce>')+len('</ExternalForce>')
open('in/x_dup_force.xml','w').write(s[:j]+s[i:j]+s[j:])
open('in/x_two_datafiles.xml','w').write(s.replace('</datafile>','</datafile><datafile>kin.mot</datafile>'))
P
xl x_dup_force; xl x_two_datafiles
sed 's|ExternalLoads>|ExternalLaods>|g' $X >in/x_wrong_root.xml; xl x_wrong_root
printf '<?xml version="1.0"?>\n' >in/x_decl_only.xml; xl x_decl_only
sed 's|<datafile>|<datafile>\xc3\x28|' $X >in/x_badutf8.xml; xl x_badutf8
ln -sf x_loop_a.xml in/x_loop_b.xml; ln -sf x_loop_b.xml in/x_loop_a.xml; xl x_loop_a
ln -sf ../in in/dirlink; sed 's|<datafile>[^<]*<|<datafile>dirlink<|' $X >in/x_datafile_dirlink.xml; xl x_datafile_dirlink
run bad xml xml_trialinfo_missing_body trial-info --loads in/x_missing_body.xml
run bad xml xml_trialinfo_wrong_force trial-info --loads in/x_wrong_force_id.xml
run bad xml xml_trialinfo_foot_x trial-info --loads $X --foot x
run bad xml xml_trialinfo_foot_l trial-info --loads $X --foot l
run bad xml xml_trialinfo_thresh_huge trial-info --loads $X --threshold 1e9
run bad xml xml_trialinfo_search_huge trial-info --loads $X --search-frames 99999999999999999999
