#!/usr/bin/env bash
# Command-line behaviour on the driveline scene (gear ratios, a differential, a hard-stop curve): every
# scene command runs on it, and its bad input (curves, twists, ratios, static starts) is one line, exit 2,
# no output file.
# Usage: cli_driveline_test.sh CLUNK_BINARY SOURCE_DIR
set -u
clunk=$1
src=$2
. "$(dirname "$0")/cli_lib.sh"
scene="$src/doc/scenes/driveline.toml"

check dl-modes 0 "" -- "$clunk" modes --scene "$scene" --at-start
grep -q "configuration damper=+1 gearbox=+1 final_drive=+1 diff=+1" "$tmp/out" || { echo "FAIL dl-modes: static configuration"; fail=1; }
# the damper stuck (as at the start): engine and gearbox input one body, 9 modes; slipping: 10, the damper mode at 44 Hz
grep -q "damper=stick" "$tmp/out" || { echo "FAIL dl-modes: the damper is not stuck"; fail=1; }
[ "$(grep -cE '^ +[0-9]+ +[0-9.]+ +-?[0-9]' "$tmp/out")" -gt 0 ] || { echo "FAIL dl-modes: no mode rows"; fail=1; }
check dl-modes-stuck-json 0 "" -- "$clunk" modes --scene "$scene" --at-start --json
python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if len(j["undamped_f_Hz"]) == 9 else 1)' "$tmp/out" \
  || { echo "FAIL dl-modes-stuck-json: not 9 modes with the damper stuck"; fail=1; }
check dl-modes-slip-json 0 "" -- "$clunk" modes --scene "$scene" --at-start --slip damper --json
python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); f=j["undamped_f_Hz"]; sys.exit(0 if len(f) == 10 and abs(f[4] - 43.97) < 0.01 else 1)' "$tmp/out" \
  || { echo "FAIL dl-modes-slip-json: not the damper mode at 44 Hz"; fail=1; }
check dl-modes-slip-bad 2 "clunk: --slip: gearbox: has no friction to slip" -- "$clunk" modes --scene "$scene" --slip gearbox
check dl-modes-state 0 "" -- "$clunk" modes --scene "$scene" --state damper=2 --state gearbox=0
grep -q "configuration damper=+2 gearbox=0 final_drive=+1 diff=+1" "$tmp/out" || { echo "FAIL dl-modes-state: configuration"; fail=1; }
check dl-modes-bad-state 2 "clunk: --state: damper=3: the state must be a whole number from -2 to 2" -- "$clunk" modes --scene "$scene" --state damper=3
check dl-modes-linear-state 2 "clunk: --state: propshaft=0: 'propshaft' has one piece only" -- "$clunk" modes --scene "$scene" --state propshaft=0
check dl-simulate 0 "" -- "$clunk" simulate --scene "$scene" --json
grep -q '"element": "gearbox"' "$tmp/out" || { echo "FAIL dl-simulate: no gearbox event"; fail=1; }
grep -q '"element": "damper"' "$tmp/out" || { echo "FAIL dl-simulate: no damper stage change"; fail=1; }
grep -q '"friction": true' "$tmp/out" || { echo "FAIL dl-simulate: no damper stick-slip event"; fail=1; }
check dl-tipin 0 "" -- "$clunk" simulate --scene "$scene" --set excitation.0.Tm=-20 --set excitation.0.dTm=170 --json
check dl-map 0 "" -- "$clunk" map --scene "$scene" --element final_drive --json --threads 2
grep -q '"Q1": "D(m)"' "$tmp/out" || { echo "FAIL dl-map: no double-sided impact"; fail=1; }
check dl-phase 0 "" -- "$clunk" phase --scene "$scene" --element gearbox --t0 0.35 --t1 0.6 --out "$tmp/phase"
[ -s "$tmp/phase/phase.csv" ] || { echo "FAIL dl-phase: no phase.csv"; fail=1; }
check dl-compare 0 "" -- "$clunk" simulate --scene "$scene" --compare --events located --rtol 1e-10 --atol 1e-12 --hmax 1e-4 --t-end 0.3
# The clutch damper's friction sticks: --compare runs the located BDF (the stick-slip law) by default, and
# at the default rtol 1e-3 theta stays within 100 rtol of the largest |theta| (17.13 rad, the static wind-up
# at the engine); at rtol 1e-8 it gives every one of the exact solver's events (test_friction_bdf.cpp
# bounds their times). Step-over has no stick state: refused before the run, never a run to the step cap.
check dl-compare-friction 0 "" -- "$clunk" simulate --scene "$scene" --compare --json
python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if j["provenance"]["solver"]["bdf"]["events"] == "located" and j["max_theta_error_rad"] < 100 * 1e-3 * 17.13 else 1)' "$tmp/out" \
  || { echo "FAIL dl-compare-friction: not located, or theta beyond 100 rtol |theta|max"; fail=1; }
# At rtol 1e-3 the BDF controls theta to 1e-3 of 17 rad: the gearbox twist (gains 1 and 3.5) only to about
# 0.08 rad, forty times its 2 mrad lash, so the report says that its events there are not comparable; at
# rtol 1e-8 (7.7e-7 rad) every lash is resolved and no such note is given.
python3 -c 'import json,sys; n=json.load(open(sys.argv[1])).get("notes", []); sys.exit(0 if len(n) == 1 and "twist of '"'"'gearbox'"'"'" in n[0] and "not comparable" in n[0] else 1)' "$tmp/out" \
  || { echo "FAIL dl-compare-friction: no note that the gearbox lash is below the BDF's resolution"; fail=1; }
check dl-compare-tight 0 "" -- "$clunk" simulate --scene "$scene" --compare --rtol 1e-8 --hmax 1e-4 --json
python3 -c 'import json,sys; e=json.load(open(sys.argv[1]))["events"]; sys.exit(0 if e["exact_events"] == e["bdf_events"] == e["matched"] and e["missing"] == e["spurious"] == 0 else 1)' "$tmp/out" \
  || { echo "FAIL dl-compare-tight: the events differ at rtol 1e-8"; fail=1; }
python3 -c 'import json,sys; sys.exit(0 if "notes" not in json.load(open(sys.argv[1])) else 1)' "$tmp/out" \
  || { echo "FAIL dl-compare-tight: a resolution note at rtol 1e-8"; fail=1; }
stepover="--events: step-over: element 'damper' has Coulomb friction, and step-over has no stick state"
check dl-compare-step-over 2 "$stepover" -- "$clunk" simulate --scene "$scene" --compare --events step-over
check dl-bdf-step-over 2 "$stepover" -- "$clunk" simulate --scene "$scene" --solver bdf --events step-over

check dl-decomposition-cap 3 "decomposition memory cap: one decomposition of a 10-inertia model" -- "$clunk" simulate --scene "$scene" --max-decomposition-bytes 10000
check dl-decomposition-evict 0 "" -- "$clunk" simulate --scene "$scene" --max-decomposition-bytes 40000 --json
grep -qE '"cache_evictions": [1-9]' "$tmp/out" || { echo "FAIL dl-decomposition-evict: a bound of two decompositions evicted none"; fail=1; }
check dl-decomposition-cap-bdf 2 "--max-decomposition-bytes" -- "$clunk" simulate --scene "$scene" --solver bdf --max-decomposition-bytes 10000
check dl-decomposition-cap-bad 2 "--max-decomposition-bytes" -- "$clunk" simulate --scene "$scene" --max-decomposition-bytes 0

# Bad input: one line naming the file and the field, exit 2, no output file.
bad() {  # bad NAME SED_EXPRESSION EXPECTED_MESSAGE
  sed "$2" "$scene" >"$tmp/$1.toml"
  check "$1" 2 "$1.toml: $3" -- "$clunk" simulate --scene "$tmp/$1.toml" --csv "$tmp/$1.csv"
  [ ! -e "$tmp/$1.csv" ] || { echo "FAIL $1: output file left behind"; fail=1; }
}
bad curve-order 's/twist = \[-0.30, -0.25,/twist = [-0.30, -0.35,/' "element.damper.curve.twist[2]: points must be strictly increasing, got -0.35 after -0.3"
bad curve-one 's/^curve = .*/curve = { twist = [0.0], torque = [0.0] }/' "element.damper.curve.twist: needs at least two points (one piece)"
bad curve-torque 's/torque = \[-2715.0, -215.0,/torque = [-2715.0, -3000.0,/' "element.damper.curve.torque[2]: must be non-decreasing (a spring has no negative stiffness), got -3000 after -2715"
bad twist-unknown 's/inertia = "side_L", gain = -0.5/inertia = "side_X", gain = -0.5/' "element[5].twist[2].inertia: names no inertia: 'side_X'"
bad twist-zero 's/gain = 1.0 }, { inertia = "side_L", gain = -0.5 }, { inertia = "side_R", gain = -0.5/gain = 0.0 }, { inertia = "side_L", gain = 0.0 }, { inertia = "side_R", gain = 0.0/' "element.diff.twist: every gain is zero: the element twists with nothing"
bad ratio-zero 's/^ratio = 3.5/ratio = 0.0/' "element.gearbox.ratio: must be finite and non-zero, got 0"
bad static-unique 's/^Tm = 150.0/Tm = 0.0/' "initial.type: the static state is not unique: inertias {engine, gb_in} float in the free piece of gearbox (state 0) with no load to place them; give initial.type = \"given\""
sed 's/^to = "ground"/to = "vehicle"/; s/^from = "vehicle"/from = "wheel_L"/' "$scene" >"$tmp/floating.toml"
check static-none 2 "floating.toml: initial.type: static twist needs a grounded model: inertia 'engine' has no path of springs (k > 0) to ground, so the linearised stiffness is singular" -- "$clunk" simulate --scene "$tmp/floating.toml"
# The free car (the scene without its road spring): modes need no initial state; a static start has none;
# the steady start runs, and its bad fields are one line, exit 2, no output file.
python3 -c 'import sys; t=open(sys.argv[1]).read(); a=t.index("[[element]]\nname = \"road\""); b=t.index("[excitation]"); open(sys.argv[2], "w").write(t[:a] + t[b:])' "$scene" "$tmp/free.toml"
check free-modes 0 "" -- "$clunk" modes --scene "$tmp/free.toml"
grep -qE '^ +1 +0\.0000 +1\.0000 +1\.0000 +0\.2857 +0\.2857 +0\.0733 +0\.0733' "$tmp/out" || { echo "FAIL free-modes: no 0 Hz rigid mode 1 : 1/3.5 : 1/13.65"; cat "$tmp/out"; fail=1; }
check free-static 2 "free.toml: initial.type: static twist needs a grounded model" -- "$clunk" simulate --scene "$tmp/free.toml"
check free-modes-at-start 2 "free.toml: initial.type: static twist needs a grounded model" -- "$clunk" modes --scene "$tmp/free.toml" --at-start
steady() { sed "s/^type = \"static\"/type = \"steady\"$1/" "$tmp/free.toml" >"$tmp/$2.toml"; }
steady '\nspeed = 10.0\nspeed_inertia = "vehicle"' free-steady
check free-steady 0 "" -- "$clunk" simulate --scene "$tmp/free-steady.toml" --t-end 0.02 --csv "$tmp/free-steady.csv"
# The first row: the vehicle at 10 rad/s, the engine at 13.65 times that.
python3 -c 'import csv,sys; r=list(csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#"))); v=float(r[0]["omega_vehicle_rad_s"]); e=float(r[0]["omega_engine_rad_s"]); sys.exit(0 if abs(v - 10) < 1e-12 and abs(e - 136.5) < 1e-9 else 1)' "$tmp/free-steady.csv" \
  || { echo "FAIL free-steady: the start is not 10 rad/s at the vehicle, 136.5 at the engine"; fail=1; }
check free-steady-modes 0 "" -- "$clunk" modes --scene "$tmp/free-steady.toml" --at-start
check free-steady-set 0 "" -- "$clunk" simulate --scene "$tmp/free-steady.toml" --set initial.speed=0 --t-end 0.01 --json
steady '\nspeed = 10.0\nspeed_inertia = "nobody"' free-bad-inertia
check free-bad-inertia 2 "free-bad-inertia.toml: initial.speed_inertia: names no inertia: 'nobody'" -- "$clunk" simulate --scene "$tmp/free-bad-inertia.toml" --csv "$tmp/bad.csv"
[ ! -e "$tmp/bad.csv" ] || { echo "FAIL free-bad-inertia: an output file"; fail=1; }
steady '\nspeed = 10.0' free-no-inertia
check free-no-inertia 2 "free-no-inertia.toml: initial.speed_inertia: is required with initial.speed" -- "$clunk" simulate --scene "$tmp/free-no-inertia.toml"
sed 's/^type = "static"/type = "steady"\nspeed = 1.0\nspeed_inertia = "engine"/' "$scene" >"$tmp/grounded-speed.toml"
check grounded-speed 2 "grounded-speed.toml: initial.speed_inertia: 'engine' has no rigid-body motion" -- "$clunk" simulate --scene "$tmp/grounded-speed.toml"
# The propshaft as a friction clutch (k = 0) of 50 N m: the steady drive needs about 380 N m through it.
sed '/^name = "propshaft"/,/^c = 2.0/ s/^k = 60000.0/k = 0.0\nfriction = 50.0/' "$tmp/free-steady.toml" >"$tmp/free-slip.toml"
check free-slip 2 "free-slip.toml: initial.type: no steady state: friction element 'propshaft' must slip" -- "$clunk" simulate --scene "$tmp/free-slip.toml"
sed -i 's/^friction = 50.0/friction = 500.0/' "$tmp/free-slip.toml"
check free-clutch-held 0 "" -- "$clunk" simulate --scene "$tmp/free-slip.toml" --t-end 0.02 --json
exit $fail
