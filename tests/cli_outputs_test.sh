#!/usr/bin/env bash
# Outputs a user can trust (doc/outputs.md): data first and figures after (a failed figure keeps the data,
# exit 4), and the provenance block of every JSON and CSV output.
# Usage: cli_outputs_test.sh CLUNK_BINARY SOURCE_DIR
set -u
clunk=$1
src=$2
. "$(dirname "$0")/cli_lib.sh"
# Debian's python3 (pandas from python3-pandas), not a pyenv one earlier on PATH.
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
prov="$py $(dirname "$0")/check_provenance.py"

# --- data first, figures after ------------------------------------------------------------------------------
# A gnuplot that fails on one script (the fig10 of point e) and renders every other one with the real gnuplot.
real_gnuplot=$(command -v gnuplot)
mkdir -p "$tmp/bin"
cat >"$tmp/bin/gnuplot" <<FAKE
#!/bin/sh
case "\$1" in *fig10_e_png.gp) echo "line 7: x range is invalid" >&2; exit 1;; esac
exec "$real_gnuplot" "\$@"
FAKE
chmod +x "$tmp/bin/gnuplot"
check figure-fails 4 "map1/fig10_e.png: gnuplot: rendering fig10_e_png.gp failed: line 7: x range is invalid" -- \
  env PATH="$tmp/bin:$PATH" "$clunk" map --tm 60,80 --ratios 1,1.2 --out "$tmp/map1"
for f in map.json q1.csv metrics.csv deviations.csv map_e.dat fig10_e_png.gp fig9_e.png fig10_d.png fig10_e.svg; do
  [ -s "$tmp/map1/$f" ] || { echo "FAIL figure-fails: $f missing (the data and the other figures must stay)"; fail=1; }
done
[ -e "$tmp/map1/fig10_e.png" ] && { echo "FAIL figure-fails: the failed figure exists"; fail=1; }
ls -a "$tmp/map1" | grep -q clunk-staging && { echo "FAIL figure-fails: staging directory left behind"; fail=1; }
# With --force over a complete earlier run, the failed figure of the new run does not leave the old one behind.
check figure-ok 0 "" -- "$clunk" map --tm 60,80 --ratios 1,1.2 --out "$tmp/map2"
[ -s "$tmp/map2/fig10_e.png" ] || { echo "FAIL figure-ok: fig10_e.png missing"; fail=1; }
check figure-fails-force 4 "fig10_e.png: gnuplot" -- env PATH="$tmp/bin:$PATH" "$clunk" map --tm 60,80 --ratios 1,1.2 --out "$tmp/map2" --force
[ -e "$tmp/map2/fig10_e.png" ] && { echo "FAIL figure-fails-force: an earlier run's figure sits beside the new data"; fail=1; }
# A scene whose map has no impact at all: every normalised metric is NaN, which the real gnuplot refuses to plot.
check figure-nan 4 "gnuplot: rendering" -- "$clunk" map --tm 10 --ratios 0.01 --out "$tmp/nan"
for f in map.json q1.csv metrics.csv deviations.csv map_d.dat; do
  [ -e "$tmp/nan/$f" ] || { echo "FAIL figure-nan: $f missing"; fail=1; }
done

# --- provenance ---------------------------------------------------------------------------------------------
j=0
json() { j=$((j + 1)); "$@" >"$tmp/p$j.json" 2>"$tmp/err" || { echo "FAIL provenance: $* exited $?"; cat "$tmp/err"; fail=1; }; }
json "$clunk" simulate --json --set element.k23.clearance=0.002 --csv "$tmp/sim.csv" --rate 2000
json "$clunk" simulate --json --solver bdf --t-end 0.1 --csv "$tmp/bdf.csv" --rate 2000
json "$clunk" simulate --compare --t-end 0.1 --json
json "$clunk" modes --json --scene "$src/doc/scenes/two-clearances.toml"
json "$clunk" map --tm 60,80 --ratios 1 --json
json "$clunk" converge --json
json "$clunk" stability --json
json "$clunk" controlled --json --cases 3e-4:0
json "$clunk" signal "$tmp/sim.csv" --column alpha_J3_rad_s2 --impacts 0.08 --json
check phase 0 "" -- "$clunk" phase --out "$tmp/phase"
check controlled-out 0 "" -- "$clunk" controlled --cases 3e-4:0,0:-1 --out "$tmp/ctl"
$prov json "$tmp"/p*.json "$tmp/map2/map.json" >"$tmp/out" || { cat "$tmp/out"; fail=1; }
$prov csv "$tmp/sim.csv" "$tmp/bdf.csv" "$tmp/map2/"*.csv "$tmp/map2/"*.dat "$tmp/phase/"*.csv "$tmp/ctl/"*.csv "$tmp/ctl/"*.dat \
  >"$tmp/out" || { cat "$tmp/out"; fail=1; }
# The embedded scene text is the scene that ran: simulating it gives the same events.
python3 -c 'import json,sys; sys.stdout.write(json.load(open(sys.argv[1]))["provenance"]["scene_toml"])' "$tmp/p1.json" >"$tmp/embedded.toml"
check provenance-rerun 0 "" -- "$clunk" simulate --json --scene "$tmp/embedded.toml"
python3 - "$tmp/p1.json" "$tmp/out" <<'PY' || fail=1
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
if a["events"] != b["events"]:
    print("FAIL provenance-rerun: the embedded scene gives other events"); sys.exit(1)
if a["provenance"]["scene_sha256"] != b["provenance"]["scene_sha256"]:
    print("FAIL provenance-rerun: the re-read scene has another hash"); sys.exit(1)
if "clearance = 0.002" not in a["provenance"]["scene_toml"]:
    print("FAIL provenance-rerun: --set is not in the embedded scene"); sys.exit(1)
print("ok   provenance-rerun-events")
PY
# The command line is recorded as given.
python3 -c 'import json,sys; c=json.load(open(sys.argv[1]))["provenance"]["command_line"]; sys.exit(0 if c[1:4]==["simulate","--json","--set"] else 1)' "$tmp/p1.json" \
  || { echo "FAIL provenance: command_line"; fail=1; }

# --- one naming scheme: the header of every CSV of every command -----------------------------------------------
shared_paper
ln -s "$paper" "$tmp/paper"
check sweep-out 0 "" -- "$clunk" sweep --grid element.k23.clearance=0.001,0.002 --out "$tmp/sweep.csv"
check sweep-out-jsonl 0 "" -- "$clunk" sweep --grid element.k23.clearance=0.001,0.002 --out "$tmp/sweep.jsonl"
$py "$(dirname "$0")/check_columns.py" "$tmp/sim.csv" "$tmp/bdf.csv" "$tmp/map2" "$tmp/phase" "$tmp/ctl" "$tmp/paper" "$tmp/sweep.csv" \
  >"$tmp/out" || { cat "$tmp/out"; fail=1; }
n=$(grep -o 'checked [0-9]*' "$tmp/out" | cut -d' ' -f2)
[ "${n:-0}" -ge 19 ] || { echo "FAIL columns: only ${n:-0} CSV files walked"; fail=1; }
# ...and the checker refuses what the scheme does not allow (a unit-less quantity, as fig3.csv once had).
printf 't_s,theta1\n0,1\n' >"$tmp/old.csv"
$py "$(dirname "$0")/check_columns.py" "$tmp/old.csv" >/dev/null && { echo "FAIL columns: 'theta1' accepted"; fail=1; }
grep -q ", 0 bad column(s)" "$tmp/out" && echo "ok   columns ($n files)"

# --- the same scheme for JSON keys: every number of every JSON output of the commands ----------------------------
json "$clunk" modes --json --open k23
json "$clunk" simulate --json --solver bdf --t-end 0.05
json "$clunk" study zero-crossing --reference --json
json "$clunk" study zero-crossing --tm 60 --ratios 1 --ramp-times 0.02 --json
json "$clunk" study clearance-location --tm 60 --ratios 1 --singles --json
json "$clunk" study friction --element k12 --friction 0,30 --json
json "$clunk" simulate --json --set element.k12.friction=5 --t-end 0.1
# the NVH outputs, with a friction element (no extremes, a note) and a vehicle
{ cat "$src/doc/scenes/driveline.toml"; printf '\n[vehicle]\nbody = "vehicle"\nwheel_radius = 0.3\n'; } >"$tmp/car.toml"
json "$clunk" simulate --json --nvh --scene "$tmp/car.toml"
grep -q '"accel_max_m_s2"' "$tmp/p$j.json" || { echo "FAIL nvh: no vehicle acceleration"; fail=1; }
grep -q '"torque_extremes": "not computed: a friction element that sticks' "$tmp/p$j.json" \
  || { echo "FAIL nvh: the friction element's extremes not refused"; fail=1; }
check study-fr-out 0 "" -- "$clunk" study friction --element k12 --friction 0,30 --out "$tmp/fr" --no-plots --quiet
check study-zc-out 0 "" -- "$clunk" study zero-crossing --tm 60 --ratios 1,1.2 --ramp-times 0.02 --out "$tmp/zc" --no-plots --quiet
check study-cl-out 0 "" -- "$clunk" study clearance-location --tm 60 --ratios 1 --singles --out "$tmp/cl" --no-plots --quiet
$py "$(dirname "$0")/check_json_keys.py" "$tmp"/p*.json "$tmp/map2" "$tmp/paper" "$tmp/zc" "$tmp/cl" "$tmp/fr" "$tmp/sweep.jsonl" >"$tmp/out" \
  || { cat "$tmp/out"; fail=1; }
n=$(grep -o 'checked [0-9]*' "$tmp/out" | cut -d' ' -f2)
[ "${n:-0}" -ge 22 ] || { echo "FAIL json keys: only ${n:-0} JSON files walked"; fail=1; }
# ...every JSON output carries the provenance, the studies' too, and so do their CSVs
$prov json "$tmp"/p*.json "$tmp/zc/zero_crossing.json" "$tmp/cl/clearance_location.json" "$tmp/fr/friction.json" >"$tmp/prov" || { cat "$tmp/prov"; fail=1; }
$prov csv "$tmp/zc/"*.csv "$tmp/cl/"*.csv "$tmp/fr/"*.csv >"$tmp/prov" || { cat "$tmp/prov"; fail=1; }
$py "$(dirname "$0")/check_columns.py" "$tmp/zc" "$tmp/cl" "$tmp/fr" >"$tmp/prov" || { cat "$tmp/prov"; fail=1; }
# ...and the checker refuses a number without a unit (the map's "t" and "Tm" before the scheme).
printf '{"cases": [{"Tm": 80, "events": 3}], "impacts": [{"t": 0.1}]}\n' >"$tmp/old.json"
$py "$(dirname "$0")/check_json_keys.py" "$tmp/old.json" >"$tmp/old" && { echo "FAIL json keys: 'Tm' and 't' accepted"; fail=1; }
[ "$(grep -c "^FAIL json keys" "$tmp/old")" -eq 2 ] || { echo "FAIL json keys: expected exactly 'Tm' and 't' refused"; cat "$tmp/old"; fail=1; }
grep -q ", 0 bad key(s)" "$tmp/out" && echo "ok   json keys ($n files)"

# --- figures and tables: the paper's values only for the paper's scene, to the paper's digits -----------------
check controlled-paper 0 "" -- "$clunk" controlled
grep -q '| 55.3 \[55.2\] |' "$tmp/out" || { echo "FAIL controlled-paper: no gamma* beside the paper's 55.2"; fail=1; }
grep -q '00000000' "$tmp/out" && { echo "FAIL controlled-paper: a number with every binary digit"; fail=1; }
check controlled-own 0 "" -- "$clunk" controlled --set element.k23.k=300000
grep -q 'paper' "$tmp/out" && { echo "FAIL controlled-own: paper columns for another scene"; fail=1; }
check controlled-own-out 0 "" -- "$clunk" controlled --set element.k23.k=300000 --out "$tmp/ctl-own"
[ -e "$tmp/ctl-own/fig16_paper.csv" ] && { echo "FAIL controlled-own: the paper's values overlaid on another scene"; fail=1; }
grep -q "Fig. 16" "$tmp/ctl-own/fig16_png.gp" && { echo "FAIL controlled-own: a paper figure number on another scene"; fail=1; }
[ -s "$tmp/paper/fig16_paper.csv" ] && grep -q "fig16_paper.csv" "$tmp/paper/fig16_png.gp" || { echo "FAIL paper: Table 5 not overlaid on Fig. 16"; fail=1; }
# Titles name the scene.
for f in "$tmp/paper/fig3_png.gp" "$tmp/paper/fig9_d_png.gp" "$tmp/paper/fig13_png.gp" "$tmp/phase/phase_png.gp" "$tmp/ctl/fig15_png.gp"; do
  grep -q "scene paper" "$f" || { echo "FAIL titles: $f does not name the scene"; fail=1; }
done
grep -q "scene two-clearances" "$tmp/paper/fig12_png.gp" || { echo "FAIL titles: fig12 does not name its scene"; fail=1; }

# --- HDF5: read back with h5py, equal to the CSV and JSON of the same run ------------------------------------------
check hdf5-simulate 0 "" -- "$clunk" simulate --csv "$tmp/s.h5" --format hdf5 --rate 2000 --json
cp "$tmp/out" "$tmp/s.json"
check hdf5-simulate-csv 0 "" -- "$clunk" simulate --csv "$tmp/s.csv" --rate 2000
$py "$(dirname "$0")/check_hdf5.py" simulate "$tmp/s.h5" "$tmp/s.csv" "$tmp/s.json" || fail=1
check hdf5-bdf 0 "" -- "$clunk" simulate --solver bdf --t-end 0.2 --csv "$tmp/b.h5" --format hdf5 --rate 2000 --json
cp "$tmp/out" "$tmp/b.json"
check hdf5-bdf-csv 0 "" -- "$clunk" simulate --solver bdf --t-end 0.2 --csv "$tmp/b.csv" --rate 2000
$py "$(dirname "$0")/check_hdf5.py" simulate "$tmp/b.h5" "$tmp/b.csv" "$tmp/b.json" || fail=1
# The driveline's clutch damper has friction: the friction events and the integer state columns too.
driveline="$src/doc/scenes/driveline.toml"
check hdf5-friction 0 "" -- "$clunk" simulate --scene "$driveline" --csv "$tmp/f.h5" --format hdf5 --rate 2000 --json
cp "$tmp/out" "$tmp/f.json"
check hdf5-friction-csv 0 "" -- "$clunk" simulate --scene "$driveline" --csv "$tmp/f.csv" --rate 2000
$py "$(dirname "$0")/check_hdf5.py" simulate "$tmp/f.h5" "$tmp/f.csv" "$tmp/f.json" || fail=1
$py "$(dirname "$0")/check_columns.py" "$tmp/f.csv" >/dev/null || { echo "FAIL columns: the friction CSV"; fail=1; }
check hdf5-map 0 "" -- "$clunk" map --tm 60,80 --ratios 1,1.2 --out "$tmp/mh" --format hdf5
[ -e "$tmp/mh/q1.csv" ] && { echo "FAIL hdf5-map: CSV tables written beside map.h5"; fail=1; }
$py "$(dirname "$0")/check_hdf5.py" map "$tmp/mh/map.h5" "$tmp/map2" || fail=1
check hdf5-needs-csv 2 "command line: --format: applies only with --csv" -- "$clunk" simulate --format hdf5
check hdf5-needs-out 2 "command line: --format: applies only with --out" -- "$clunk" map --format hdf5
echo "ok   hdf5 read back"

# --version names the build's commit, as the provenance does.
check version 0 "" -- "$clunk" --version
grep -Eq '^clunk 0\.1\.0 \(git [^)]+\)$' "$tmp/out" || { echo "FAIL version: $(cat "$tmp/out")"; fail=1; }

# --- progress on a terminal only ------------------------------------------------------------------------------
# In a pipe nothing but the result: stderr stays empty.
"$clunk" map --tm 60,80 --ratios 1 >/dev/null 2>"$tmp/err" && [ ! -s "$tmp/err" ] || { echo "FAIL progress: map wrote to stderr in a pipe"; cat "$tmp/err"; fail=1; }
[ ! -s "$paper_stderr" ] || { echo "FAIL progress: paper wrote to stderr in a pipe"; cat "$paper_stderr"; fail=1; }
grep -qx "wrote $paper/report.html and $paper/report.md" "$paper_stdout" || { echo "FAIL progress: paper's result line"; fail=1; }
# On a terminal (script(1) gives the command a pseudo-terminal): the bar, and the steps of clunk paper.
if command -v script >/dev/null; then
  script -qec "'$clunk' map --tm 60,80 --ratios 1,1.2 >/dev/null" /dev/null >"$tmp/tty" 2>&1
  grep -q "4/4 cases" "$tmp/tty" || { echo "FAIL progress: no map progress bar on a terminal"; cat "$tmp/tty"; fail=1; }
  script -qec "'$clunk' simulate --scene '$src/fuzz/corpus/scene/two-inertias-table.toml' --t-end 0.5 --rate 200000 --csv '$tmp/long.csv'" \
    /dev/null >"$tmp/tty" 2>&1
  grep -q "100001/100001 rows" "$tmp/tty" || { echo "FAIL progress: no CSV progress bar on a terminal"; cat "$tmp/tty"; fail=1; }
  echo "ok   progress"
else
  echo "skip progress on a terminal: script(1) is not installed"
fi

exit $fail
