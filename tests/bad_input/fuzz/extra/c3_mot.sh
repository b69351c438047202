. "$(dirname "${BASH_SOURCE[0]}")/base.sh"
idk() { run "${2:-bad}" mot "k_$1" id --model $M --kinematics "in/$1.mot" --cutoff 6 --output "out/k_$1/id.sto"; }
g() { sed "s|<datafile>[^<]*<|<datafile>$1.mot<|" $X >in/$1.xml; run "${2:-bad}" mot "g_$1" id --model $M --kinematics $K --loads in/$1.xml --cutoff 6 --output "out/g_$1/id.sto"; }
sed '8,$s/$/\t/' $K >in/k_trailing_tab.mot; idk k_trailing_tab any
sed '7s/$/\t/' $K >in/k_label_trailing_tab.mot; idk k_label_trailing_tab any
sed 's/^endheader/DataType=double\nversion=3\nOpenSimVersion=4.4\nendheader/' $K >in/k_sto_header.mot; idk k_sto_header any
sed '20a\\' $K >in/k_blank_mid.mot; idk k_blank_mid any  # a blank line in a .mot is skipped
printf '\n\n\n' | cat $K - >in/k_blank_end.mot; idk k_blank_end any
sed '20a# a comment' $K >in/k_comment_mid.mot; idk k_comment_mid
printf '\xEF\xBB\xBF' | cat - $K >in/k_bom.mot; idk k_bom any
awk 'BEGIN{FS=OFS="\t"} {t=$1; $1=$2; $2=t; print}' $K >in/k_time_second.mot; idk k_time_second any
awk 'BEGIN{FS=OFS="\t"} NR==7{$0=$0"\tfoo"} NR>7{$0=$0"\t1"} {print}' $K >in/k_extra_col.mot; idk k_extra_col any
awk 'BEGIN{FS=OFS="\t"} NR==7{$0=$0"\tmtp_angle_r"} NR>7{$0=$0"\t1"} {print}' $K >in/k_unknown_coord_col.mot; idk k_unknown_coord_col any
awk 'BEGIN{FS=OFS="\t"} NR>7{$1=$1+0.001*((NR%3)-1)} {print}' $K >in/k_jitter.mot; idk k_jitter any
awk 'BEGIN{FS=OFS="\t"} NR>7{$1=sprintf("%.6f",$1+5e8)} {print}' $K >in/k_time_5e8.mot; idk k_time_5e8 any
awk 'BEGIN{FS=OFS="\t"} NR>7{$1=$1-1000} {print}' $K >in/k_time_neg.mot; idk k_time_neg any
awk 'BEGIN{FS=OFS="\t"} NR>7{for(i=2;i<=NF;i++)$i=0} {print}' $K >in/k_all_zero.mot; idk k_all_zero any
sed '8,$s/\t/,/g; 7s/\t/,/g' $K >in/k_commas.mot; idk k_commas
sed '8,$s/\t/;/g; 7s/\t/;/g' $K >in/k_semicolons.mot; idk k_semicolons
sed '8,$s/\./,/g' $K >in/k_decimal_comma.mot; idk k_decimal_comma
sed '8,$s/\t/\t\t/g' $K >in/k_double_tabs.mot; idk k_double_tabs any
python3 -c "
L=open('in/kin.mot').read().split('\n'); L[6]='\t'.join(['time']+[('c%d'%i)*1 for i in range(1,19)]); open('in/k_all_labels_unknown.mot','w').write('\n'.join(L))"; idk k_all_labels_unknown
python3 -c "
L=open('in/kin.mot').read().split('\n'); h=L[6].split('\t'); h[3]='Y'*5000; L[6]='\t'.join(h); open('in/k_long_label.mot','w').write('\n'.join(L))"; idk k_long_label any
python3 -c "
L=open('in/kin.mot').read().split('\n'); h=L[6].split('\t'); h[3]='pelvis_rotation\u00a0'; L[6]='\t'.join(h); open('in/k_nbsp_label.mot','w').write('\n'.join(L))"; idk k_nbsp_label any
python3 -c "
L=open('in/kin.mot').read().split('\n'); r=L[10].split('\t'); r[4]='1'*400; L[10]='\t'.join(r); open('in/k_long_number.mot','w').write('\n'.join(L))"; idk k_long_number
python3 -c "
L=open('in/kin.mot').read().split('\n'); r=L[10].split('\t'); r[4]='Z'*100000; L[10]='\t'.join(r); open('in/k_long_word.mot','w').write('\n'.join(L))"; idk k_long_word
python3 -c "
L=open('in/kin.mot').read().split('\n'); r=L[10].split('\t'); r[4]='\u00bd'; L[10]='\t'.join(r); open('in/k_unicode_cell.mot','w').write('\n'.join(L))"; idk k_unicode_cell
sed '10s/\t[^\t]*\t/\t\t/' $K >in/k_empty_cell.mot; idk k_empty_cell
sed 's/^nRows=121/nRows=121 extra/' $K >in/k_nrows_junk.mot; idk k_nrows_junk any
sed 's/^inDegrees=yes/inDegrees = yes/' $K >in/k_indeg_spaces.mot; idk k_indeg_spaces any
head -c 2000 $K >in/k_cut_mid_row.mot; idk k_cut_mid_row any
# time step exactly 1 us and just under
awk 'BEGIN{FS=OFS="\t"} NR>7{$1=sprintf("%.7f",(NR-8)*0.000001)} {print}' $K >in/k_step_1us.mot; idk k_step_1us any
# GRF variants
awk 'BEGIN{FS=OFS="\t"} NR==7{$3="ground_force_r_vx"} {print}' $G >in/gr_dup_label.mot; g gr_dup_label
awk 'BEGIN{FS=OFS="\t"} NR>=8{$2=0;$4=0;$8=0;$9=0;$10=0} {print}' $G >in/gr_only_vertical.mot; g gr_only_vertical any
awk 'BEGIN{FS=OFS="\t"} NR>=8{$5="";$6="";$7=""} {print}' $G >in/gr_empty_cop.mot; g gr_empty_cop
awk 'BEGIN{FS=OFS="\t"} NR>=8 && $3==0{$5="nan";$6="nan";$7="nan"} {print}' $G >in/gr_nan_cop_swing.mot; g gr_nan_cop_swing any
awk 'BEGIN{FS=OFS="\t"} NR>=8{$1=$1*1000} {print}' $G >in/gr_ms_time.mot; g gr_ms_time
awk 'BEGIN{FS=OFS="\t"} NR>=8{$3=$3*1000} {print}' $G >in/gr_big_force.mot; g gr_big_force any
awk 'BEGIN{FS=OFS="\t"} NR>=8 && NR%2==0{next} {print}' $G >in/gr_30pct.mot; g gr_30pct any
awk 'BEGIN{FS=OFS="\t"} NR>=8{$5=$5+1e8} {print}' $G >in/gr_cop_1e8.mot; g gr_cop_1e8 any
sed 's/\r*$/\r/' $G >in/gr_crlf.mot; g gr_crlf any
