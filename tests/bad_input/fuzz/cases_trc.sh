#!/usr/bin/env bash
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$W"; M=in/model.osim; T=in/markers.trc
cell() { awk -v L="$3" -v C="$4" -v V="$5" 'BEGIN{FS=OFS="\t"} NR==L{$C=V} {print}' "$2" >"in/$1"; }
ik() { run "${2:-bad}" trc "trc_$1" ik --model $M --markers "in/$1.trc" --output "out/trc_$1/ik.mot" --marker-errors "out/trc_$1/err.sto"; }
cell t_numframes_lie.trc $T 3 3 5000; ik t_numframes_lie any
cell t_numframes_neg.trc $T 3 3 -1; ik t_numframes_neg any
cell t_nummarkers_lie.trc $T 3 4 99; ik t_nummarkers_lie any
cell t_nummarkers_zero.trc $T 3 4 0; ik t_nummarkers_zero any
cell t_rate_neg.trc $T 3 1 -200; ik t_rate_neg
cell t_rate_huge.trc $T 3 1 1e308; ik t_rate_huge any
cell t_units_m.trc $T 3 5 m; ik t_units_m any
cell t_units_empty.trc $T 3 5 ""; ik t_units_empty
cell t_frame_word.trc $T 9 1 x; ik t_frame_word any
cell t_frame_dup.trc $T 9 1 2; ik t_frame_dup any
cell t_time_dup.trc $T 9 2 0.005; ik t_time_dup
cell t_time_inf.trc $T 9 2 inf; ik t_time_inf
cell t_cell_NaN.trc $T 9 5 NaN; ik t_cell_NaN any
cell t_cell_nanq.trc $T 9 5 nan\(ind\); ik t_cell_nanq any  # nan(ind) is how MSVC prints NaN: a gap
cell t_cell_1e999.trc $T 9 5 1e999; ik t_cell_1e999
cell t_cell_hexfloat.trc $T 9 5 0x1p3; ik t_cell_hexfloat any
cell t_cell_comma.trc $T 9 5 1,5; ik t_cell_comma
cell t_cell_empty_all.trc $T 9 3 ""; ik t_cell_empty_all any
awk 'BEGIN{FS=OFS="\t"} NR==9{for(i=3;i<=NF;i++)$i=""} {print}' $T >in/t_row_blank.trc; ik t_row_blank any
awk 'BEGIN{FS=OFS="\t"} NR>=8{for(i=3;i<=5;i++)$i="NaN"} {print}' $T >in/t_marker_all_nan.trc; ik t_marker_all_nan any
awk 'BEGIN{FS=OFS="\t"} NR>=8{for(i=3;i<=NF;i++)$i="NaN"} {print}' $T >in/t_all_nan.trc; ik t_all_nan any
head -7 $T >in/t_header_only.trc; ik t_header_only
head -3 $T >in/t_three_lines.trc; ik t_three_lines
head -8 $T >in/t_one_frame.trc; ik t_one_frame any
sed '4s/RASI/RTOE/' $T >in/t_dup_marker_label.trc; ik t_dup_marker_label
sed '4s/RASI\t\t\t//' $T >in/t_label_missing.trc; ik t_label_missing
sed '4s/\tLSHO\t*$/\tLSHO\tEXTRA/' $T >in/t_label_extra.trc; ik t_label_extra any
sed '4s/RASI/ZZZZ/; 4s/LASI/YYYY/; 4s/SACR/QQQQ/; 4s/RTHI/WWWW/' $T >in/t_unknown_markers.trc; ik t_unknown_markers any
awk 'BEGIN{FS=OFS="\t"} {$1=$1} 1' $T | sed 's/\t/ /g' >in/t_spaces.trc; ik t_spaces any
sed 's/$/\r/' $T >in/t_crlf.trc; ik t_crlf any
python3 -c "open('in/t_one_line_huge.trc','w').write('PathFileType\t4\t'+'x'*30000000)"; ik t_one_line_huge
python3 -c "open('in/t_huge_row.trc','w').write(open('in/markers.trc').read().split('\n',7)[7][:0] or '')"
python3 - <<'P'
L=open('in/markers.trc').read().split('\n')
L[8]=L[8]+'\t1.0'*2000000
open('in/t_huge_row.trc','w').write('\n'.join(L))
P
ik t_huge_row
sed '5s/.*/\tX1\tY1/' $T >in/t_subheader_short.trc; ik t_subheader_short any
sed '2,3d' $T >in/t_no_rate_lines.trc; ik t_no_rate_lines
printf 'PathFileType\t4\t(X/Y/Z)\tx\n' >in/t_only_first.trc; ik t_only_first
sed '9s/$/\t\xff\xfe/' $T >in/t_binary_tail.trc; ik t_binary_tail
sed '4s/RASI/RÄSI✓/' $T >in/t_unicode_label.trc; ik t_unicode_label any
# option edge cases on ik
run bad trc trc_ik_start_after_end ik --model $M --markers $T --output out/trc_ik_start_after_end/ik.mot --start 0.5 --end 0.1
run bad trc trc_ik_start_outside ik --model $M --markers $T --output out/trc_ik_start_outside/ik.mot --start 100
run bad trc trc_ik_lock_unknown ik --model $M --markers $T --output out/trc_ik_lock_unknown/ik.mot --lock nosuch=1
run bad trc trc_ik_lock_noeq ik --model $M --markers $T --output out/trc_ik_lock_noeq/ik.mot --lock lumbar_bending
run bad trc trc_ik_weights_missing ik --model $M --markers $T --output out/trc_ik_weights_missing/ik.mot --weights in/none.txt
printf 'RASI nan\n' >in/w_nan.txt; run bad trc trc_ik_weights_nan ik --model $M --markers $T --output out/trc_ik_weights_nan/ik.mot --weights in/w_nan.txt
printf 'RASI -1\n' >in/w_neg.txt; run bad trc trc_ik_weights_neg ik --model $M --markers $T --output out/trc_ik_weights_neg/ik.mot --weights in/w_neg.txt
printf 'NOPE 1\n' >in/w_unknown.txt; run bad trc trc_ik_weights_unknown ik --model $M --markers $T --output out/trc_ik_weights_unknown/ik.mot --weights in/w_unknown.txt
awk '{print $1" 0"}' <<<"RASI
LASI
SACR
RTHI
RTHF
RKNE
RTIB
RSHN
RANK
RHEE
RTOE
RMT5
LTHI
LTHF
LKNE
LTIB
LSHN
LANK
LHEE
LTOE
LMT5
C7
CLAV
RSHO
LSHO" >in/w_allzero.txt; run bad trc trc_ik_weights_allzero ik --model $M --markers $T --output out/trc_ik_weights_allzero/ik.mot --weights in/w_allzero.txt
run bad trc trc_ik_unknown_opt ik --model $M --markers $T --output out/trc_ik_unknown_opt/ik.mot --frobnicate
run bad trc trc_ik_missing_value ik --model $M --markers $T --output
run bad trc trc_ik_dup_output ik --model $M --markers $T --output out/trc_x1.mot --output out/trc_x2.mot
run bad trc trc_ik_empty_output ik --model $M --markers $T --output ""
