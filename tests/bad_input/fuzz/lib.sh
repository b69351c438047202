# harness, sourced by the case scripts: run MODE FORMAT NAME ARGS, the checks of each case.
REPO=${SPRINTSIM_REPO:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)}
FUZZ=${FUZZ_DIR:-/tmp/sprintsim_fuzz}
TS=${TRACK_SPRINT:-$REPO/build/track_sprint}
W=$FUZZ/w
M0=$REPO/data/models/sprintsim_demo.osim
MS=$REPO/data/models/sprintsim_sprinter.osim
RES=$FUZZ/results.tsv
hashes() { find "$W/in" -type f -exec sha256sum {} + 2>/dev/null | sort; }
# run MODE FORMAT NAME ARGS...   MODE: bad (expect exit 2) | any (0/1/2 allowed)
# outputs go to $W/out/NAME/ (env O); checks nan/inf in every file written there.
run() {
  local mode=$1 fmt=$2 name=$3; shift 3
  local o=$W/out/$name; mkdir -p "$o"
  local before after rc lines why=""
  before=$(hashes)
  local try
  for try in 1 2 3 4 5 6; do
    ( cd "$W" && timeout -k 5 60 "$TS" "$@" >"$o/.stdout" 2>"$o/.stderr" </dev/null ); rc=$?
    if { [ "$rc" -eq 127 ] || [ "$rc" -eq 126 ]; } && grep -qE "shared libraries|failed to run command|Text file busy" "$o/.stderr"; then echo "  (library being rebuilt; retry $name)"; sleep 5; continue; fi
    break
  done
  after=$(hashes)
  lines=$(grep -c '' "$o/.stderr")
  local bytes=$(wc -c <"$o/.stderr")
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then why="hung"
  elif [ "$rc" -ge 128 ]; then why="crashed($rc)"
  elif [ "$rc" -eq 3 ]; then why="internal-error(3)"
  elif [ "$mode" = bad ] && [ "$rc" -ne 2 ]; then why="exit $rc, expected 2"
  elif [ "$rc" -eq 2 ] && { [ "$(grep -c ': error: ' "$o/.stderr")" -ne 1 ] || ! tail -n 1 "$o/.stderr" | grep -qE '^(track_sprint|sprintsim\.report): error: '; }; then
    why="not one error line, the last ($lines stderr lines)"
  elif [ "$rc" -eq 2 ] && [ "$(tail -n 1 "$o/.stderr" | wc -c)" -gt 600 ]; then why="error line of $(tail -n 1 "$o/.stderr" | wc -c) bytes (echo?)"
  fi
  if [ "$before" != "$after" ]; then
    local chg
    chg=$(join -1 2 -2 2 <(printf '%s\n' "$before" | sort -k2) <(printf '%s\n' "$after" | sort -k2) -a 1 -e GONE -o 0,1.1,2.1 | awk '$2!=$3{print $1}' | head -3 | tr '\n' ' ')
    if [ -n "$chg" ]; then why="$why input-changed:$chg"; else echo "  (note $name: new files only in input dir)"; fi
  fi
  # non-finite in outputs (any file written under $o or extra dirs in $EXTRA_OUT)
  local bad
  bad=$(find "$o" ${EXTRA_OUT:-} -type f ! -name '.stdout' ! -name '.stderr' ! -name '*.png' 2>/dev/null | xargs -r grep -IliwE 'nan|-?inf|infinity' 2>/dev/null | head -3)
  [ -n "$bad" ] && why="$why nonfinite-in:$bad"
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$fmt" "$name" "$rc" "${why:-ok}" "$*" "$(head -c 300 "$o/.stderr" | tr '\n\t' '  ')" >>"$RES"
  [ -n "$why" ] && echo "FAIL $name [$rc] $why :: $(head -c 200 "$o/.stderr")"
  return 0
}
