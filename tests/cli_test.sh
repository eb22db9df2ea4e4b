#!/usr/bin/env bash
# Command-line behaviour: exit codes, one-line errors naming file/field/reason, no half-written output.
# Usage: cli_test.sh CLUNK_BINARY SOURCE_DIR
set -u
clunk=$1
src=$2
. "$(dirname "$0")/cli_lib.sh"

# Each subcommand is registered alone when it is named first (tools/clunk.cpp): its help, so registered,
# is its own, with the description that the whole help (every subcommand registered) lists for that name.
check help 0 "" -- "$clunk" --help
sed -n '/^Subcommands:/,$p' "$tmp/out" | sed -n 's/^  \([a-z-]*\)  *\(.*\)$/\1\t\2/p' >"$tmp/subcommands"
[ "$(wc -l <"$tmp/subcommands")" -eq 12 ] || { echo "FAIL help: expected 12 subcommands"; cat "$tmp/subcommands"; fail=1; }
while IFS=$'\t' read -r name description; do
  check "help-$name" 0 "" -- "$clunk" "$name" --help
  [ "$(head -1 "$tmp/out")" = "$description" ] || { echo "FAIL help-$name: first line is not '$description'"; fail=1; }
  grep -qF "Usage: $clunk $name [OPTIONS]" "$tmp/out" || { echo "FAIL help-$name: no usage line of $name"; fail=1; }
done <"$tmp/subcommands"
# doc/cli.md holds every command's --help verbatim (tests/cli_doc.py; --write regenerates it)
/usr/bin/python3 "$src/tests/cli_doc.py" "$clunk" "$src/doc/cli.md" || fail=1
check modes-json 0 "" -- "$clunk" modes --json
grep -q '"undamped_f_Hz"' "$tmp/out" || { echo "FAIL modes-json: no undamped_f_Hz"; fail=1; }
check simulate-json 0 "" -- "$clunk" simulate --json
grep -q '"element": "k23"' "$tmp/out" || { echo "FAIL simulate-json: no k23 event"; fail=1; }
check shipped-scene 0 "" -- "$clunk" simulate --scene "$src/doc/scenes/paper.toml" --json
grep -q '"nvh"' "$tmp/out" && { echo "FAIL shipped-scene: nvh without --nvh"; fail=1; }
check nvh 0 "" -- "$clunk" simulate --scene "$src/doc/scenes/paper.toml" --json --nvh
grep -q '"t_first_impact_s"' "$tmp/out" || { echo "FAIL nvh: no first impact"; fail=1; }
check nvh-no-json 2 "command line: --nvh: applies only with --json" -- "$clunk" simulate --nvh
check nvh-bdf 2 "command line: --nvh: applies only to the exact solver" -- "$clunk" simulate --json --nvh --solver bdf
{ cat "$src/doc/scenes/paper.toml"; printf '\n[vehicle]\nbody = "car"\nwheel_radius = 0.3\n'; } >"$tmp/veh-body.toml"
check vehicle-body 2 "veh-body.toml: vehicle.body: names no inertia: 'car'" -- "$clunk" simulate --scene "$tmp/veh-body.toml" --json --nvh
{ cat "$src/doc/scenes/paper.toml"; printf '\n[vehicle]\nbody = "J5"\nwheel_radius = 0\n'; } >"$tmp/veh-r.toml"
check vehicle-radius 2 "veh-r.toml: vehicle.wheel_radius: must be > 0 (m)" -- "$clunk" simulate --scene "$tmp/veh-r.toml" --json --nvh
{ cat "$src/doc/scenes/paper.toml"; printf '\n[vehicle]\nbody = "J5"\nwheel_radius = inf\n'; } >"$tmp/veh-inf.toml"
check vehicle-inf 2 "veh-inf.toml: vehicle.wheel_radius: must be finite" -- "$clunk" simulate --scene "$tmp/veh-inf.toml" --json --nvh
check csv 0 "" -- "$clunk" simulate --t-end 0.1 --csv "$tmp/a.csv" --rate 1000
[ "$(grep -vc '^#' "$tmp/a.csv")" -eq 102 ] || { echo "FAIL csv: expected header + 101 rows after the provenance lines"; fail=1; }
grep -v '^#' "$tmp/a.csv" | head -1 | grep -q '^t_s,theta_J1_rad,' || { echo "FAIL csv: header"; fail=1; }
head -1 "$tmp/a.csv" | grep -q '^# clunk_version: ' || { echo "FAIL csv: no provenance lines"; fail=1; }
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
printf 'a = [}1]\n' >"$tmp/brace.toml"  # toml++ 3.3.0 violates an assertion on it
check scene-array-brace 2 "brace.toml: line 1 (byte offset 5): an array needs a value or ']' here, saw '}'" -- "$clunk" simulate --scene "$tmp/brace.toml"
check bad-open 2 "names no element" -- "$clunk" modes --open k99
check bad-tend 2 "t_end" -- "$clunk" simulate --t-end -1
check bad-option 2 "" -- "$clunk" simulate --no-such-option
check map-json 0 "" -- "$clunk" map --tm 60 --ratios 1,1.2 --json
grep -q '"Q1": "D(m)"' "$tmp/out" || { echo "FAIL map-json: no Q1"; fail=1; }
grep -q '"Q7star_rad_s2"' "$tmp/out" || { echo "FAIL map-json: no Q7star_rad_s2"; fail=1; }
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
# --set PATH=VALUE on every command that takes a scene; the changed scene is the one a file with that value gives.
sed 's/^clearance = 0.001$/clearance = 0.002/' "$src/doc/scenes/paper.toml" >"$tmp/wide.toml"
grep -q '^clearance = 0.002$' "$tmp/wide.toml" || { echo "FAIL set: sed did not change the clearance"; fail=1; }
# The JSON without wall times, the scene's source and the provenance (whose command line and source differ).
nowall() { python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); j.pop("provenance"); j.pop("scene"); j["summary"].pop("wall_time_s"); print(json.dumps(j, indent=1))' "$1"; }
check set-json 0 "" -- "$clunk" simulate --set element.k23.clearance=0.002 --json
cp "$tmp/out" "$tmp/set.json"
check set-file-json 0 "" -- "$clunk" simulate --scene "$tmp/wide.toml" --json
if ! diff <(nowall "$tmp/set.json") <(nowall "$tmp/out") >/dev/null; then echo "FAIL set-json: differs from the scene file"; fail=1; fi
cmp -s "$tmp/set.json" "$tmp/out" && { echo "FAIL set-json: identical with the scene field (not compared?)"; fail=1; }
[ "$(grep -c '"from"' "$tmp/set.json")" -ne 94 ] || { echo "FAIL set-json: same 94 events as the 0.001 clearance"; fail=1; }
check set-unknown 2 "clunk: <paper scene> (--set): element.k99.clearance: unknown parameter path; valid paths: inertia.{J1,J2,J3,J4,J5}.J, element.{k12,k23,k34,k45}.{k,c,clearance,friction,ratio}, element.k5.{k,c,clearance,friction}, excitation.0.{Tm,dTm,ta,tb}, time.{t_begin,t_end}, metrics.{tw1,tw2,min_depth,element,body}" -- "$clunk" simulate --set element.k99.clearance=1
check set-negative 2 "clunk: <paper scene> (--set): element.k23.clearance: must be finite and >= 0, got -0.001" -- "$clunk" simulate --set element.k23.clearance=-0.001
check set-no-equals 2 "clunk: --set: foo: expected PATH=VALUE, got no '='" -- "$clunk" simulate --set foo
check set-file-source 2 "wide.toml (--set): time.t_end: " -- "$clunk" simulate --scene "$tmp/wide.toml" --set time.t_end=-1
check set-modes 0 "" -- "$clunk" modes --set element.k23.k=100000 --json
grep -q '"undamped_f_Hz"' "$tmp/out" || { echo "FAIL set-modes: no modes"; fail=1; }
check set-modes-bad 2 "(--set): inertia.J9.J: unknown parameter path" -- "$clunk" modes --set inertia.J9.J=1
check set-map-bad 2 "(--set): inertia.J9.J: unknown parameter path" -- "$clunk" map --tm 60 --ratios 1 --set inertia.J9.J=1
check set-phase-bad 2 "(--set): element.k23.clearance: must be finite" -- "$clunk" phase --out "$tmp/ph" --set element.k23.clearance=-1
check set-controlled-bad 2 "(--set): inertia.J9.J: unknown parameter path" -- "$clunk" controlled --set inertia.J9.J=1
check set-converge-bad 2 "(--set): inertia.J9.J: unknown parameter path" -- "$clunk" converge --set inertia.J9.J=1
check set-paper-bad 2 "(--set): inertia.J9.J: unknown parameter path" -- "$clunk" paper --out "$tmp/pp" --set inertia.J9.J=1
[ ! -e "$tmp/pp" ] || [ -z "$(ls -A "$tmp/pp")" ] || { echo "FAIL set-paper-bad: output left behind"; fail=1; }
check set-two 0 "" -- "$clunk" simulate --set element.k23.clearance=0.002 --set element.k23.clearance=0.001 --json
[ "$(grep -c '"from"' "$tmp/out")" -eq 94 ] || { echo "FAIL set-two: the later assignment should win (94 events)"; fail=1; }

# --max-scan-intervals: the exact solver's work cap, a strict integer > 0.
check scan-cap 3 "clunk: numerical error: scan limit: more than 10 scan intervals (max_scan_intervals) before t = " -- "$clunk" simulate --max-scan-intervals 10
# A cap of exactly the run's own count of intervals suffices, and one fewer does not.
check scan-count 0 "" -- "$clunk" simulate --json
n=$(grep -o '"scan_intervals": [0-9]*' "$tmp/out" | grep -o '[0-9]*$')
[ "${n:-0}" -gt 100 ] || { echo "FAIL scan-count: no scan interval count in the summary"; fail=1; n=101; }
check scan-cap-enough 0 "" -- "$clunk" simulate --max-scan-intervals "$n" --json
grep -q "\"scan_intervals\": $n," "$tmp/out" || { echo "FAIL scan-cap-enough: expected $n scan intervals"; fail=1; }
check scan-cap-one-less 3 "scan limit: more than $((n - 1)) scan intervals (max_scan_intervals)" -- "$clunk" simulate --max-scan-intervals "$((n - 1))"
check scan-cap-zero 2 "--max-scan-intervals: '0' must be > 0" -- "$clunk" simulate --max-scan-intervals 0
check scan-cap-exp 2 "--max-scan-intervals: '1e3' is not a whole decimal number" -- "$clunk" simulate --max-scan-intervals 1e3
check scan-cap-neg 2 "--max-scan-intervals: '-5' is not a whole decimal number" -- "$clunk" simulate --max-scan-intervals=-5
check scan-cap-bdf 2 "clunk: command line: --max-scan-intervals: applies only to the exact solver" -- "$clunk" simulate --solver bdf --max-scan-intervals 10

check bdf-bad-rtol 2 "--rtol: '-1' must be > 0" -- "$clunk" simulate --solver bdf --rtol -1
check bdf-big-rtol 2 "rtol = 2. Violated constraint: 0 < rtol < 1" -- "$clunk" simulate --solver bdf --rtol 2
check bdf-bad-mode 2 "" -- "$clunk" simulate --solver bdf --events sometimes
check phase 0 "psi_hat_e" -- sh -c "'$clunk' phase --out '$tmp/ph' >&2"
[ -s "$tmp/ph/phase.png" ] && [ -s "$tmp/ph/phase_points.csv" ] || { echo "FAIL phase: outputs"; fail=1; }
check phase-window 2 "window" -- "$clunk" phase --out "$tmp/ph2" --t0 0.2 --t1 0.1
check controlled 0 "" -- "$clunk" controlled --cases 3e-4:0,0:-1.414 --json
grep -q '"gamma_deg"' "$tmp/out" || { echo "FAIL controlled: json"; fail=1; }
check controlled-bad 2 "inside the clearance" -- "$clunk" controlled --cases 0.001:0
check signal-csv 0 "" -- "$clunk" simulate --t-end 0.2 --csv "$tmp/sig.csv" --rate 50000
check signal 0 "" -- "$clunk" signal "$tmp/sig.csv" --column alpha_J3_rad_s2 --json
grep -q '"Q7star_signal"' "$tmp/out" || { echo "FAIL signal: json"; fail=1; }
check signal-given 0 "" -- "$clunk" signal "$tmp/sig.csv" --column alpha_J3_rad_s2 --impacts 0.0789014,0.0829642
check signal-column 2 "no column 'nope'" -- "$clunk" signal "$tmp/sig.csv" --column nope
printf 't_s,a\n0,1\n0.2,2\n0.1,3\n' >"$tmp/bad.csv"
check signal-order 2 "bad.csv: line 4, column 1: time must increase (0.1 after 0.2)" -- "$clunk" signal "$tmp/bad.csv" --column a
# Every numeric flag strict and finite; output size estimated before starting; BDF steps capped.
check rate-nan 2 "command line: --rate: 'nan' must be finite" -- "$clunk" simulate --csv "$tmp/n.csv" --rate nan
check rate-huge 2 "--rate: output size: the CSV would be about 384000000001536 bytes (500000000002 rows x 32 columns), above --max-output-bytes 1073741824" -- "$clunk" simulate --csv "$tmp/n.csv" --rate 1e12
check rate-1e8 2 "above --max-output-bytes 1073741824" -- "$clunk" simulate --csv "$tmp/n.csv" --rate 1e8
check max-output-bytes 2 "--rate: output size: the CSV would be about 78336 bytes (102 rows x 32 columns), above --max-output-bytes 78000" -- "$clunk" simulate --t-end 0.1 --rate 1000 --csv "$tmp/n.csv" --max-output-bytes 78000
check max-output-bytes-fits 0 "" -- "$clunk" simulate --t-end 0.1 --rate 1000 --csv "$tmp/n.csv" --max-output-bytes 79000
rm -f "$tmp/n.csv"
check max-output-bytes-bad 2 "--max-output-bytes: '1GiB' is not a number" -- "$clunk" simulate --csv "$tmp/n.csv" --max-output-bytes 1GiB
[ ! -e "$tmp/n.csv" ] || { echo "FAIL rate checks: output file left behind"; fail=1; }
check bdf-hmax-tiny 2 "--hmax: 1e-09: the span needs at least 5e+08 BDF steps, above the storage cap of 4628197 steps (--bdf-max-bytes 1073741824)" -- "$clunk" simulate --solver bdf --hmax 1e-9
# 0.1 s at hmax 4e-5 passes the check before the run (at least 2500 steps, cap 2508) but takes 2517 steps.
check bdf-max-bytes 3 "numerical error: BDF stored steps would exceed max_stored_bytes = 582000 (2508 steps) at t = " -- "$clunk" simulate --solver bdf --t-end 0.1 --bdf-max-bytes 582000
check bdf-max-bytes-range 2 "--bdf-max-bytes: '10' must be within [1e3, 1e18]" -- "$clunk" simulate --solver bdf --bdf-max-bytes 10
check compare-grid 2 "--rate: 1e+09: the --compare grid would have 500000002 points, more than 1e+07" -- "$clunk" simulate --compare --rate 1e9
check tend-inf 2 "command line: --t-end: 'inf' must be finite" -- "$clunk" simulate --t-end inf
check tend-huge 2 "clunk: --t-end: 1e+300: must be within +-1e+06 s (the time range of the solver)" -- "$clunk" simulate --t-end 1e300
check tm-huge 2 "clunk: --tm/--dtm: static initial state: reaches 8.686835993254612e+296 rad, beyond 4503599.627370496 rad" -- "$clunk" simulate --tm 1e300
check phase-tm-huge 2 "clunk: --tm/--dtm: static initial state: reaches" -- "$clunk" phase --out "$tmp/ph4" --tm 1e300
check tm-junk 2 "--tm: '80abc' is not a number" -- "$clunk" simulate --tm 80abc
check converge-nan 2 "--ratio: 'nan' must be finite" -- "$clunk" converge --ratio nan
check map-list-nan 2 "--tm: 'nan': must be finite" -- "$clunk" map --tm 40,nan
check map-list-empty 2 "--ratios: '': is not a number" -- "$clunk" map --ratios 1,,2
check map-list-junk 2 "--tm: '60x': is not a number" -- "$clunk" map --tm 40,60x
check map-depth 2 "--min-depth: '2' must be within [0, 1]" -- "$clunk" map --min-depth 2
check phase-inf 2 "--t1: '-inf' must be finite" -- "$clunk" phase --out "$tmp/ph3" --t1 -inf
check controlled-velocity 2 "--velocity: '1e999' is out of the range of double" -- "$clunk" controlled --velocity 1e999
check controlled-overflow 2 "controlled: case[1]: the torque of eq 20 overflows (impact velocity 1e+300 rad/s, beta 0 rad/s)" -- "$clunk" controlled --velocity 1e300 --cases 0:0
check signal-tw 2 "--tw1: '0x10' is not a number" -- "$clunk" signal "$tmp/sig.csv" --column alpha_J3_rad_s2 --tw1 0x10

# Item 9: a signal whose Q7 overflows is numerical trouble, never printed.
awk 'BEGIN { print "t_s,a"; for (i = 0; i <= 200; ++i) printf "%.6f,%s\n", i * 1e-4, (i % 7 + 1) "e200" }' >"$tmp/huge.csv"
check signal-huge 3 "numerical error: $tmp/huge.csv: window at t = 0.001: Q7 (the windowed mean square) overflows the largest double (values up to 7e+200)" -- "$clunk" signal "$tmp/huge.csv" --column a --impacts 0.001
grep -qi "nan\|inf" "$tmp/out" && { echo "FAIL signal-huge: non-finite value printed"; fail=1; }

# Item 10: strict lists, conflicting and inapplicable flags, messages naming what the user wrote.
check impacts-junk 2 "--impacts: '0.08xyz': is not a number" -- "$clunk" signal "$tmp/sig.csv" --column alpha_J3_rad_s2 --impacts 0.08xyz
check impacts-empty 2 "--impacts: '': is not a number" -- "$clunk" signal "$tmp/sig.csv" --column alpha_J3_rad_s2 --impacts 0.08,
check threshold-given 2 "command line: --threshold: applies only with --impacts auto" -- "$clunk" signal "$tmp/sig.csv" --column alpha_J3_rad_s2 --impacts 0.08 --threshold 0.5
check cases-junk 2 "--cases: case 2: '0:-1.4x' is not a pair of finite numbers" -- "$clunk" controlled --cases 3e-4:0,0:-1.4x
check cases-trailing 2 "--cases: case 2: is empty" -- "$clunk" controlled --cases 3e-4:0,
check events-exact 2 "command line: --events: applies only with --solver bdf or --compare" -- "$clunk" simulate --events located
check events-exact2 2 "command line: --events: applies only with --solver bdf or --compare" -- "$clunk" simulate --solver exact --events located
check hmax-exact 2 "command line: --hmax: applies only with --solver bdf or --compare" -- "$clunk" simulate --hmax 1e-5
check bdf-compare 2 "command line: --solver: conflicts: --compare always runs both solvers" -- "$clunk" simulate --solver bdf --compare
check csv-compare 2 "command line: --csv: conflicts: --compare writes no CSV" -- "$clunk" simulate --compare --csv "$tmp/c.csv"
check rate-no-csv 2 "command line: --rate: applies only with --csv or --compare" -- "$clunk" simulate --rate 1000
check force-no-csv 2 "command line: --force: applies only with --csv" -- "$clunk" simulate --force
check map-force-no-out 2 "command line: --force: applies only with --out" -- "$clunk" map --tm 60 --ratios 1 --force
check map-noplots-no-out 2 "command line: --no-plots: applies only with --out" -- "$clunk" map --tm 60 --ratios 1 --no-plots
check controlled-force-no-out 2 "command line: --force: applies only with --out" -- "$clunk" controlled --force
long=$(printf 'k%.0s' $(seq 1 64))  # the longest name allowed; the map's lines have no fixed buffer
sed "s/\"k23\"/\"$long\"/" "$src/doc/scenes/paper.toml" >"$tmp/long.toml"
check map-long-name 0 "" -- "$clunk" map --scene "$tmp/long.toml" --tm 60 --ratios 1
grep -q "element $long, body J3, min depth" "$tmp/out" || { echo "FAIL map-long-name: line cut"; fail=1; }
printf '[[inertia]]\nname = "A"\nJ = 1\n[[element]]\nname = "k"\nfrom = "A"\nto = "ground"\nk = 10\n[excitation]\ntype = "table"\ninertia = "A"\nt = [0, 0.1, 0.1, 0.1]\ntorque = [0, 1, 2, 3]\n' >"$tmp/table.toml"
check table-field 2 "table.toml: excitation.t[4]: at most two breakpoints may share a time" -- "$clunk" simulate --scene "$tmp/table.toml"
printf 't_s,"a, quoted"\r\n# comment\r\n0,1\r\n0.001,"2"\r\n' >"$tmp/quoted.csv"
check signal-quoted 2 "quoted.csv: window at t = 0: leaves the record" -- "$clunk" signal "$tmp/quoted.csv" --column "a, quoted" --impacts 0
printf 't_s,a\n0,1\n0.001,"2\n' >"$tmp/open.csv"
check signal-unclosed 2 "open.csv: line 3, column 2: quoted field is not closed" -- "$clunk" signal "$tmp/open.csv" --column a
shared_paper
ln -s "$paper" "$tmp/paper"
for f in report.md fig3.png fig4.png fig9_d.png fig10_e.png fig12.png fig13.png fig15.png fig16.png map.json; do
  [ -s "$tmp/paper/$f" ] || { echo "FAIL paper: $f missing"; fail=1; }
done
grep -q "D(1)" "$tmp/paper/report.md" || { echo "FAIL paper: no Q1 table"; fail=1; }
two="$src/doc/scenes/two-clearances.toml"
check two-map 0 "" -- "$clunk" map --scene "$two" --element k45 --body J4 --tm 100,120 --ratios 1.2,1.4 --json
grep -q '"element": "k45"' "$tmp/out" || { echo "FAIL two-map: element"; fail=1; }
check two-map-set 0 "" -- "$clunk" map --scene "$two" --set metrics.element=k45 --set metrics.body=J4 --tm 100,120 --ratios 1.2,1.4 --json
grep -q '"element": "k45"' "$tmp/out" && grep -q '"body": "J4"' "$tmp/out" || { echo "FAIL two-map-set: element or body"; fail=1; }
check set-name-bad 2 "two-clearances.toml (--set): metrics.element: 'k12' has no clearance" -- "$clunk" simulate --scene "$two" --set metrics.element=k12
check two-phase 0 "" -- "$clunk" phase --scene "$two" --element k45 --t0 0.06 --t1 0.1 --out "$tmp/ph45"
check two-modes 0 "" -- "$clunk" modes --scene "$two" --open k23 --open k45 --json
# Sample times: an interval of one ulp gives one row, never an empty list or a crash.
sed 's/^t_end = 0.5$/t_begin = -1.0000000000000002\nt_end = -1.0/' "$src/doc/scenes/paper.toml" >"$tmp/ulp.toml"
check csv-one-ulp 0 "" -- "$clunk" simulate --scene "$tmp/ulp.toml" --csv "$tmp/ulp.csv"
[ "$(grep -vc '^#' "$tmp/ulp.csv")" -eq 2 ] || { echo "FAIL csv-one-ulp: expected header + 1 row"; fail=1; }
# The scene refuses |t| > 1e6 s; within it, a sample interval below ulp(t) (1.16e-10 s at 1e6 s) is refused.
sed 's/^t_end = 0.5$/t_begin = 999999.99999\nt_end = 1000000.0/' "$src/doc/scenes/paper.toml" >"$tmp/late.toml"
check csv-below-resolution 2 "--rate: rate: 1/rate = 9.9999999999999994e-12 s is below the resolution of time at t = 999999.99999000004 s" -- \
  "$clunk" simulate --scene "$tmp/late.toml" --csv "$tmp/late.csv" --rate 1e11
[ ! -e "$tmp/late.csv" ] || { echo "FAIL csv-below-resolution: output file left behind"; fail=1; }
check csv-too-many 2 "--rate: rate: gives more than 10000000 samples over [0, 0.10000000000000001] s" -- \
  "$clunk" simulate --t-end 0.1 --csv "$tmp/many.csv" --rate 1e9 --max-output-bytes 1e18  # past the size estimate
[ ! -e "$tmp/many.csv" ] || { echo "FAIL csv-too-many: output file left behind"; fail=1; }

# A failed write (here: the file-size limit) is exit 3 with no file, not a truncated file and exit 0.
check csv-write-fails 3 "big.csv: output: write failed: File too large" -- \
  bash -c "trap '' XFSZ; ulimit -f 64; exec '$clunk' simulate --csv '$tmp/big.csv' --rate 100000"
[ ! -e "$tmp/big.csv" ] || { echo "FAIL csv-write-fails: output file left behind"; fail=1; }

# Targets: a link or a special file is never written through or replaced, not even with --force.
ln -s "$tmp/victim" "$tmp/link.csv"
check csv-symlink 2 "link.csv: output: is a symbolic link, which clunk never replaces (not even with --force)" -- \
  "$clunk" simulate --t-end 0.1 --csv "$tmp/link.csv" --force
[ -L "$tmp/link.csv" ] && [ ! -e "$tmp/victim" ] || { echo "FAIL csv-symlink: link followed or replaced"; fail=1; }
mkfifo "$tmp/fifo.csv"
check csv-fifo 2 "fifo.csv: output: is a FIFO, which clunk never replaces" -- "$clunk" simulate --t-end 0.1 --csv "$tmp/fifo.csv" --force
[ -p "$tmp/fifo.csv" ] || { echo "FAIL csv-fifo: FIFO replaced"; fail=1; }
mkdir "$tmp/dir.csv"
check csv-directory 2 "dir.csv: output: is a directory" -- "$clunk" simulate --t-end 0.1 --csv "$tmp/dir.csv" --force
mkdir -p "$tmp/mapd/q1.csv"
check map-directory-target 2 "mapd/q1.csv: output: is a directory" -- "$clunk" map --tm 60 --ratios 1 --out "$tmp/mapd" --no-plots --force
[ "$(ls -A "$tmp/mapd")" = "q1.csv" ] || { echo "FAIL map-directory-target: partial output"; ls -A "$tmp/mapd"; fail=1; }
ls "$tmp" | grep -q '\.tmp\.' && { echo "FAIL: temporary file left behind"; fail=1; }
# A link planted at the temporary's name (exec keeps the pid, so $$ is clunk's) is neither followed nor reused.
check csv-planted-temp 0 "" -- bash -c "ln -s '$tmp/victim2' '$tmp/p.csv.tmp.'\$\$ && exec '$clunk' simulate --t-end 0.1 --csv '$tmp/p.csv'"
[ ! -e "$tmp/victim2" ] && [ -f "$tmp/p.csv" ] && [ ! -L "$tmp/p.csv" ] && [ -L "$(echo "$tmp"/p.csv.tmp.*)" ] ||
  { echo "FAIL csv-planted-temp: link followed or moved"; ls -l "$tmp" | grep p.csv; fail=1; }
rm -f "$tmp"/p.csv.tmp.*

# Scene strings and paths are data, never commands: gnuplot and the shell get nothing to run.
evil_scene() {  # evil_scene FILE NAME_LINE: the paper scene with the clearance element k23 renamed
  LINE="$2" awk '/^name = "k23"/ {print ENVIRON["LINE"]; next} {print}' "$src/doc/scenes/paper.toml" >"$1"
}
evil_scene "$tmp/evil1.toml" "name = \"k23'; system(\\\"touch $tmp/PWNED\\\") ; '\""
evil_scene "$tmp/evil2.toml" "name = \"k23\`touch $tmp/PWNED3\`\\nsystem(\\\"touch $tmp/PWNED4\\\")\\n\""
grep -qF "k23'; system(\\\"touch" "$tmp/evil1.toml" && grep -qF 'PWNED3`\n' "$tmp/evil2.toml" || { echo "FAIL evil scenes not made"; fail=1; }
# Element and inertia names are restricted at the scene boundary (they become columns and parameter paths).
name_rule="must be 1-64 letters, digits, '_' or '-', starting with a letter or '_'"
check injection-quote 2 "evil1.toml: element[2].name: $name_rule" -- "$clunk" phase --scene "$tmp/evil1.toml" --out "$tmp/evil1"
check injection-backquote 2 "evil2.toml: element[2].name: $name_rule" -- "$clunk" phase --scene "$tmp/evil2.toml" --out "$tmp/evil2"
[ ! -e "$tmp/evil1" ] && [ ! -e "$tmp/evil2" ] || { echo "FAIL injection: output left for a refused scene"; fail=1; }
# A path is data too: pasted nowhere, gnuplot runs in it without a shell.
evil_out="$tmp/o'\$(touch $tmp/PWNED2)'\`touch $tmp/PWNED5\`q"
check injection-out 0 "" -- "$clunk" phase --out "$evil_out"
[ -s "$evil_out/phase.png" ] || { echo "FAIL injection: no figures"; fail=1; }
pwned() { find "$tmp" \( -name PWNED -o -name 'PWNED[0-9]' \); }
[ -z "$(pwned)" ] || { echo "FAIL injection: a command ran"; pwned; fail=1; }
check no-gnuplot 2 "--out: gnuplot: gnuplot is not installed" -- env PATH="$tmp/nowhere" "$clunk" phase --out "$tmp/ng"

# SIGTERM (and SIGINT where this shell may send it) while gnuplot runs: the process dies of the signal
# and leaves no staging directory. The stand-in gnuplot signals its parent, clunk itself.
mkdir "$tmp/bin"
for sig in TERM INT; do
  if [ "$sig" = INT ] && (( 0x$(awk '/^SigIgn/ {print $2}' /proc/$$/status) & 2 )); then echo "skip signal-INT: SIGINT is ignored here"; continue; fi
  printf '#!/bin/sh\nkill -%s "$PPID"\nexit 1\n' "$sig" >"$tmp/bin/gnuplot"
  chmod +x "$tmp/bin/gnuplot"
  rc=$(PATH="$tmp/bin:$PATH" sh -c '"$0" phase --out "$1" >/dev/null 2>&1; echo $?' "$clunk" "$tmp/sig$sig" 2>/dev/null)
  want=$((128 + $(kill -l "$sig")))
  if [ "$rc" -ne "$want" ]; then echo "FAIL signal-$sig: exit $rc, expected $want"; fail=1
  elif [ -n "$(ls -A "$tmp/sig$sig")" ]; then echo "FAIL signal-$sig: left $(ls -A "$tmp/sig$sig")"; fail=1
  else echo "ok   signal-$sig"; fi
done
exit $fail
