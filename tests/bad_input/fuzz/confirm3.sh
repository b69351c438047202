. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
RES=$FUZZ/confirm.tsv
cd "$W"; rm -rf out/c_report_out_file
run bad report c_report_out_file report in/run_copy --output in/kin.mot
