. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
RES=$FUZZ/confirm.tsv
cd "$W"; rm -rf out/c_height_1e308 out/c_report_out_file
run bad toml c_height_1e308 track in/s2_height_1e308.toml --no-report --output out/c_height_1e308/run
run bad report c_report_out_file report in/run_copy --output in/kin.mot
