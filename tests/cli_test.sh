#!/usr/bin/env bash
# Command-line behaviour: exit codes, one-line errors naming file/field/reason, no half-written output.
# Usage: cli_test.sh CLUNK_BINARY SOURCE_DIR
set -u
clunk=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check NAME EXPECTED_RC EXPECTED_STDERR_SUBSTRING -- command...
  local name=$1 want=$2 msg=$3
  shift 4
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ "$rc" -ne "$want" ]; then echo "FAIL $name: exit $rc, expected $want"; cat "$tmp/err"; fail=1; return; fi
  if [ -n "$msg" ] && ! grep -qF -- "$msg" "$tmp/err"; then echo "FAIL $name: stderr lacks '$msg'"; cat "$tmp/err"; fail=1; return; fi
  if [ "$want" -ne 0 ] && [ "$(wc -l <"$tmp/err")" -ne 1 ]; then echo "FAIL $name: error is not one line"; cat "$tmp/err"; fail=1; return; fi
  echo "ok   $name"
}

check modes-json 0 "" -- "$clunk" modes --json
grep -q '"undamped_hz"' "$tmp/out" || { echo "FAIL modes-json: no undamped_hz"; fail=1; }
check simulate-json 0 "" -- "$clunk" simulate --json
grep -q '"element": "k23"' "$tmp/out" || { echo "FAIL simulate-json: no k23 event"; fail=1; }
check shipped-scene 0 "" -- "$clunk" simulate --scene "$src/doc/scenes/paper.toml" --json
check csv 0 "" -- "$clunk" simulate --t-end 0.1 --csv "$tmp/a.csv" --rate 1000
[ "$(wc -l <"$tmp/a.csv")" -eq 102 ] || { echo "FAIL csv: expected header + 101 rows"; fail=1; }
head -1 "$tmp/a.csv" | grep -q '^t_s,theta_J1_rad,' || { echo "FAIL csv: header"; fail=1; }
check csv-no-overwrite 2 "exists already" -- "$clunk" simulate --t-end 0.1 --csv "$tmp/a.csv"
check csv-force 0 "" -- "$clunk" simulate --t-end 0.1 --csv "$tmp/a.csv" --force

sed 's/^k = 323000.0/k = -5.0/' "$src/doc/scenes/paper.toml" >"$tmp/bad.toml"
check bad-k 2 "bad.toml: element.k23.k: must be finite and >= 0, got -5" -- "$clunk" simulate --scene "$tmp/bad.toml" --csv "$tmp/b.csv"
[ ! -e "$tmp/b.csv" ] || { echo "FAIL bad-k: output file left behind"; fail=1; }
ls "$tmp" | grep -q '\.tmp\.' && { echo "FAIL: temporary file left behind"; fail=1; }
printf '[[inertia]]\nname = "A"\nJ = 1\n[time]\nt_end = "x"\n' >"$tmp/bad2.toml"
check bad-type 2 "bad2.toml: time.t_end: must be a number" -- "$clunk" simulate --scene "$tmp/bad2.toml"
printf '\xd0\x9b' >"$tmp/cyrillic.toml"  # "Л": toml++ 3.3.0 reaches __builtin_unreachable on it
check scene-non-ascii 2 "cyrillic.toml: line 1 (byte offset 0): non-ASCII character U+041B outside a string or comment" -- "$clunk" simulate --scene "$tmp/cyrillic.toml"
printf 'name = "x"\n\xff\n' >"$tmp/latin1.toml"
check scene-bad-utf8 2 "latin1.toml: line 2 (byte offset 11): invalid UTF-8: byte 0xFF never occurs in UTF-8" -- "$clunk" modes --scene "$tmp/latin1.toml"
printf '[\n' >"$tmp/header.toml"  # toml++ 3.3.0 violates an assertion on it
check scene-header 2 "header.toml: line 1 (byte offset 1): a table header needs a key after '[', saw a line break" -- "$clunk" simulate --scene "$tmp/header.toml"
check bad-open 2 "names no element" -- "$clunk" modes --open k99
check bad-tend 2 "t_end" -- "$clunk" simulate --t-end -1
check bad-option 2 "" -- "$clunk" simulate --no-such-option
check map-json 0 "" -- "$clunk" map --tm 60 --ratios 1,1.2 --json
grep -q '"Q1": "D(m)"' "$tmp/out" || { echo "FAIL map-json: no Q1"; fail=1; }
grep -q '"Q7star"' "$tmp/out" || { echo "FAIL map-json: no Q7star"; fail=1; }
check map-out 0 "" -- "$clunk" map --tm 60,80 --ratios 1,1.2 --out "$tmp/map" --threads 2
for f in map.json q1.csv metrics.csv deviations.csv fig9_d.png fig9_d.svg fig10_e.png; do
  [ -s "$tmp/map/$f" ] || { echo "FAIL map-out: $f missing"; fail=1; }
done
ls -a "$tmp/map" | grep -q staging && { echo "FAIL map-out: staging left behind"; fail=1; }
check map-zero-tm 2 "--tm/--ratios: map.Tm[2]: must be finite and non-zero" -- "$clunk" map --tm 40,0 --out "$tmp/map2"
[ -z "$(ls -A "$tmp/map2" 2>/dev/null)" ] || { echo "FAIL map-zero-tm: output left behind"; fail=1; }
check map-window 2 "tw2" -- "$clunk" map --tm 40 --ratios 1 --tw2 -0.001
check map-element 2 "names no element" -- "$clunk" map --element k99
check map-no-overwrite 2 "exists already" -- "$clunk" map --tm 60,80 --ratios 1,1.2 --out "$tmp/map" --no-plots
check map-one-column 0 "" -- "$clunk" map --tm 60,80 --ratios 1 --out "$tmp/map3"
check compare 0 "" -- "$clunk" simulate --compare --t-end 0.15 --json
grep -q '"spurious"' "$tmp/out" || { echo "FAIL compare: no event comparison"; fail=1; }
check bdf 0 "" -- "$clunk" simulate --solver bdf --events located --rtol 1e-6 --t-end 0.1 --json --csv "$tmp/bdf.csv"
grep -q '"rhs_evaluations"' "$tmp/out" || { echo "FAIL bdf: no statistics"; fail=1; }
check bdf-bad-rtol 2 "rtol = -1" -- "$clunk" simulate --solver bdf --rtol -1
check bdf-bad-mode 2 "" -- "$clunk" simulate --solver bdf --events sometimes
check phase 0 "psi_hat_e" -- sh -c "'$clunk' phase --out '$tmp/ph' >&2"
[ -s "$tmp/ph/phase.png" ] && [ -s "$tmp/ph/phase_points.csv" ] || { echo "FAIL phase: outputs"; fail=1; }
check phase-window 2 "window" -- "$clunk" phase --out "$tmp/ph2" --t0 0.2 --t1 0.1
check controlled 0 "" -- "$clunk" controlled --cases 3e-4:0,0:-1.414 --json
grep -q '"gamma_deg"' "$tmp/out" || { echo "FAIL controlled: json"; fail=1; }
check controlled-bad 2 "inside the clearance" -- "$clunk" controlled --cases 0.001:0
check signal-csv 0 "" -- "$clunk" simulate --t-end 0.2 --csv "$tmp/sig.csv" --rate 50000
check signal 0 "" -- "$clunk" signal "$tmp/sig.csv" --column alpha_J3_rad_s2 --json
grep -q '"Q7star"' "$tmp/out" || { echo "FAIL signal: json"; fail=1; }
check signal-given 0 "" -- "$clunk" signal "$tmp/sig.csv" --column alpha_J3_rad_s2 --impacts 0.0789014,0.0829642
check signal-column 2 "no column 'nope'" -- "$clunk" signal "$tmp/sig.csv" --column nope
printf 't_s,a\n0,1\n0.2,2\n0.1,3\n' >"$tmp/bad.csv"
check signal-order 2 "row 4: time must increase" -- "$clunk" signal "$tmp/bad.csv" --column a
check paper 0 "" -- "$clunk" paper --out "$tmp/paper"
for f in report.md fig3.png fig4.png fig9_d.png fig10_e.png fig12.png fig13.png fig15.png fig16.png map.json; do
  [ -s "$tmp/paper/$f" ] || { echo "FAIL paper: $f missing"; fail=1; }
done
grep -q "D(1)" "$tmp/paper/report.md" || { echo "FAIL paper: no Q1 table"; fail=1; }
two="$src/doc/scenes/two-clearances.toml"
check two-map 0 "" -- "$clunk" map --scene "$two" --element k45 --body J4 --tm 100,120 --ratios 1.2,1.4 --json
grep -q '"element": "k45"' "$tmp/out" || { echo "FAIL two-map: element"; fail=1; }
check two-phase 0 "" -- "$clunk" phase --scene "$two" --element k45 --t0 0.06 --t1 0.1 --out "$tmp/ph45"
check two-modes 0 "" -- "$clunk" modes --scene "$two" --open k23 --open k45 --json
exit $fail
