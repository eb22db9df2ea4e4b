#!/usr/bin/env bash
# clunk study zero-crossing | clearance-location | friction on the command line: the outputs, the same bytes for any
# thread count, quiet in a pipe (no progress bar), bad input a one-line error with exit 2 and no output.
# Usage: cli_study_test.sh CLUNK_BINARY
set -u
clunk=$1
. "$(dirname "$0")/cli_lib.sh"
same() {  # same NAME FILE1 FILE2: the same bytes but for the provenance's command line (the thread count)
  if cmp -s <(grep -v '^# command_line: ' "$2") <(grep -v '^# command_line: ' "$3"); then echo "ok   $1"; else
    echo "FAIL $1: $2 and $3 differ"; fail=1; fi
}
same-json() {  # same-json NAME FILE1 FILE2: the same JSON text but for provenance.command_line
  local strip='import json,sys; j=json.load(open(sys.argv[1])); del j["provenance"]["command_line"]; print(json.dumps(j))'
  if cmp -s <(python3 -c "$strip" "$2") <(python3 -c "$strip" "$3"); then echo "ok   $1"; else
    echo "FAIL $1: $2 and $3 differ"; fail=1; fi
}
zc=(study zero-crossing --tm 60,100 --ratios 0.8,1.2 --ramp-times 0.01:0.05:3)

check zc-out 0 "" -- "$clunk" "${zc[@]}" --out "$tmp/zc1" --threads 1
for f in zero_crossing.json cases.csv phase_bins.csv zc_severity_tip-out.png zc_severity_tip-in.svg zc_map_tip-out.png; do
  [ -s "$tmp/zc1/$f" ] || { echo "FAIL zc-out: $f missing"; fail=1; }
done
[ -s "$tmp/err" ] && { echo "FAIL zc-out: stderr not empty in a pipe (progress bar?)"; cat "$tmp/err"; fail=1; }
grep -q "tip-out: 12 cases" "$tmp/out" || { echo "FAIL zc-out: summary"; cat "$tmp/out"; fail=1; }
[ "$(grep -vc "^#" "$tmp/zc1/cases.csv")" -eq 25 ] || { echo "FAIL zc-out: cases.csv rows"; fail=1; }
check zc-threads 0 "" -- "$clunk" "${zc[@]}" --out "$tmp/zc2" --threads 3 --no-plots
same zc-threads-cases "$tmp/zc1/cases.csv" "$tmp/zc2/cases.csv"
same-json zc-threads-json "$tmp/zc1/zero_crossing.json" "$tmp/zc2/zero_crossing.json"
check zc-json 0 "" -- "$clunk" "${zc[@]}" --direction tip-out --json
grep -q '"direction": "tip-out"' "$tmp/out" || { echo "FAIL zc-json: no summary"; fail=1; }
grep -q '"tip-in"' "$tmp/out" && { echo "FAIL zc-json: tip-in not asked for"; fail=1; }

# the linear reference of the scene's own case: its first crossing is the clearance scene's gap entry c
# (doc/paper.md: c at 0.074979426352348 s, d at 0.078901423875394 s)
check zc-reference 0 "" -- "$clunk" study zero-crossing --reference
# each within 1e-13 s, the bound on how far a change of the root refinement may move an event
near() {  # near NAME PATTERN VALUE: the number after PATTERN (a line's start if empty) in $tmp/out is VALUE +- 1e-13
  awk -v pat="$2" -v want="$3" 'BEGIN { ok = 0 } {
      i = pat == "" ? 1 : index($0, pat); if (pat == "" && $0 !~ /^  [0-9]/) next; if (i == 0) next
      split(substr($0, i + length(pat)), f, " "); d = f[1] - want; if (d < 1e-13 && d > -1e-13) ok = 1 }
    END { exit !ok }' "$tmp/out" || { echo "FAIL $1"; cat "$tmp/out"; fail=1; }
}
near zc-reference-first-crossing "" 0.074979426352348
near zc-reference-c "first gap entry c at " 0.074979426352348
near zc-reference-d "first primary impact d at " 0.078901423875394
check zc-reference-json 0 "" -- "$clunk" study zero-crossing --reference --json
grep -q '"phase_deg"' "$tmp/out" || { echo "FAIL zc-reference-json"; fail=1; }
check zc-reference-tm 2 "command line: --tm: does not apply" -- "$clunk" study zero-crossing --reference --tm 50
check zc-reference-mode 2 "mode: mode 6 requested" -- "$clunk" study zero-crossing --reference --mode 6
check zc-bad-tm 2 "--tm: '-5': every value must be > 0" -- "$clunk" study zero-crossing --tm -5 --out "$tmp/zcbad"
[ -e "$tmp/zcbad" ] && { echo "FAIL zc-bad-tm: output left behind"; fail=1; }
check zc-bad-ratio 2 "--ratios: '0': every value must be > 0" -- "$clunk" study zero-crossing --ratios 0,1
check zc-bad-spec 2 "--ramp-times: '0.01:0.02:2.5': n must be a whole number" -- "$clunk" study zero-crossing --ramp-times 0.01:0.02:2.5
check zc-bad-junk 2 "--tm: '60x': is not a number" -- "$clunk" study zero-crossing --tm 40,60x
check zc-ramp-too-long 2 "--ramp-times: '0.5': the ramp would end at or after the scene's time.t_end" -- "$clunk" study zero-crossing --ramp-times 0.5
check zc-bad-element 2 "--element: k12: has no clearance" -- "$clunk" study zero-crossing --element k12
check zc-bad-mode 2 "mode: mode 9 requested" -- "$clunk" study zero-crossing --mode 9 --tm 60 --ratios 1 --ramp-times 0.05
check zc-bad-direction 2 "--direction" -- "$clunk" study zero-crossing --direction sideways
check zc-force-no-out 2 "command line: --force: applies only with --out" -- "$clunk" study zero-crossing --force
check zc-no-sub 2 "" -- "$clunk" study
sed 's/^type = "ramp".*/type = "table"\nt = [0.025, 0.075]\ntorque = [80.0, 0.0]/; /^Tm = /d; /^dTm = /d; /^ta = /d; /^tb = /d' \
  "$(dirname "$0")/../doc/scenes/paper.toml" >"$tmp/table.toml"
check zc-not-ramp 2 "table.toml: excitation: the zero-crossing study needs a single ramp excitation" -- "$clunk" study zero-crossing --scene "$tmp/table.toml"
check zc-no-overwrite 2 "exists already" -- "$clunk" "${zc[@]}" --out "$tmp/zc1" --no-plots

cl=(study clearance-location --tm 60,120 --ratios 1,1.4)
check cl-out 0 "" -- "$clunk" "${cl[@]}" --out "$tmp/cl1" --threads 1
for f in clearance_location.json ranking.csv cases.csv location_ranking.png location_ranking.svg; do
  [ -s "$tmp/cl1/$f" ] || { echo "FAIL cl-out: $f missing"; fail=1; }
done
[ "$(grep -vc "^#" "$tmp/cl1/ranking.csv")" -eq 16 ] || { echo "FAIL cl-out: 15 placements expected"; fail=1; }
grep -q "k23+k45" "$tmp/cl1/ranking.csv" || { echo "FAIL cl-out: no k23+k45 row"; fail=1; }
check cl-threads 0 "" -- "$clunk" "${cl[@]}" --out "$tmp/cl2" --threads 2 --no-plots
same cl-threads-cases "$tmp/cl1/cases.csv" "$tmp/cl2/cases.csv"
same cl-threads-ranking "$tmp/cl1/ranking.csv" "$tmp/cl2/ranking.csv"
check cl-singles 0 "" -- "$clunk" "${cl[@]}" --singles --json
grep -q '"placement": "k23"' "$tmp/out" || { echo "FAIL cl-singles: no k23"; fail=1; }
grep -q '+' "$tmp/out" && grep -q '"placement": "k[0-9]*+' "$tmp/out" && { echo "FAIL cl-singles: a pair"; fail=1; }
check cl-bad-delta 2 "--delta" -- "$clunk" study clearance-location --delta -0.001
check cl-bad-body 2 "--body: J9: names no inertia" -- "$clunk" study clearance-location --body J9
check cl-second-singles 2 "command line: --second-delta: applies only to pairs" -- "$clunk" study clearance-location --singles --second-delta 0.005
check cl-bad-tm 2 "--tm/--ratios: map.Tm[1]: must be finite and non-zero" -- "$clunk" study clearance-location --tm 0 --out "$tmp/clbad"
[ -e "$tmp/clbad" ] && { echo "FAIL cl-bad-tm: output left behind"; fail=1; }
# the progress bar appears on a terminal only (a pseudo-terminal from script(1), where installed)
if command -v script >/dev/null 2>&1; then
  script -qec "\"$clunk\" study clearance-location --tm 60 --ratios 1 --singles" /dev/null >"$tmp/pty" 2>&1
  if tr '\r' '\n' <"$tmp/pty" | grep -q "5/5 cases .*ETA"; then echo "ok   progress-on-terminal"
  else echo "FAIL progress-on-terminal: no progress bar"; cat "$tmp/pty"; fail=1; fi
  check progress-quiet 0 "" -- script -qec "\"$clunk\" study clearance-location --tm 60 --ratios 1 --singles --quiet" /dev/null
  grep -q "ETA" "$tmp/out" && { echo "FAIL progress-quiet: a progress bar with --quiet"; fail=1; }
else
  echo "skip progress-on-terminal: script(1) is not installed"
fi
# clunk study friction: the paper's k12 given friction (it has none): the outputs, the same bytes for any
# thread count, and at T_f = 0 the first impact of the plain paper scene (doc/paper.md: d at 0.078901423875394 s)
fr=(study friction --element k12 --friction 0,20,400)
check fr-out 0 "" -- "$clunk" "${fr[@]}" --out "$tmp/fr1" --threads 1
for f in friction.json friction.csv friction.dat friction.png friction.svg; do
  [ -s "$tmp/fr1/$f" ] || { echo "FAIL fr-out: $f missing"; fail=1; }
done
[ "$(grep -vc '^#' "$tmp/fr1/friction.csv")" -eq 4 ] || { echo "FAIL fr-out: friction.csv rows"; fail=1; }
grep -v '^#' "$tmp/fr1/friction.csv" | awk -F, 'NR == 2 && $1 == 0 { d = $8 - 0.078901423875394; ok = d < 1e-13 && d > -1e-13 } END { exit !ok }' \
  || { echo "FAIL fr-out: T_f = 0 is not the paper's d"; grep -v '^#' "$tmp/fr1/friction.csv"; fail=1; }
check fr-threads 0 "" -- "$clunk" "${fr[@]}" --out "$tmp/fr2" --threads 3 --no-plots
grep -v '^#' "$tmp/fr1/friction.csv" >"$tmp/fr1.rows"; grep -v '^#' "$tmp/fr2/friction.csv" >"$tmp/fr2.rows"
same fr-threads-csv "$tmp/fr1.rows" "$tmp/fr2.rows"  # the provenance differs by the command line only
check fr-bad-value 2 "--friction: '-1': every value must be >= 0" -- "$clunk" study friction --element k12 --friction -1,2 --out "$tmp/frbad"
[ -e "$tmp/frbad" ] && { echo "FAIL fr-bad-value: output left behind"; fail=1; }
check fr-no-element 2 "--element: element: 'nope' is no element of the scene" -- "$clunk" study friction --element nope
check fr-default-element 2 "is required: the scene has no friction element" -- "$clunk" study friction
check fr-body 2 "--body" -- "$clunk" study friction --element k12 --body J3

exit $fail
