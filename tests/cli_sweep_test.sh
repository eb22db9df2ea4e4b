#!/usr/bin/env bash
# clunk sweep on the command line: same bytes for any thread count, shards merged equal one run, a stopped
# sweep resumed equals one run, HDF5 read back, bad input is a one-line error with exit 2 and no output.
# Usage: cli_sweep_test.sh CLUNK_BINARY
set -u
clunk=$1
. "$(dirname "$0")/cli_lib.sh"
same() {  # same NAME FILE1 FILE2: the same bytes but for the provenance's command line (doc/sweeps.md)
  if cmp -s <(grep -v '^# command_line: ' "$2") <(grep -v '^# command_line: ' "$3"); then echo "ok   $1"; else
    echo "FAIL $1: $2 and $3 differ"; fail=1; fi
}
rows() { grep -v '^#' "$1"; }  # a CSV table without its provenance lines
d=(--grid element.k23.clearance=0.0004:0.0012:3 --grid time.t_end=0.15,0.2)

check one 0 "" -- "$clunk" sweep "${d[@]}" --out "$tmp/one.csv"
[ "$(rows "$tmp/one.csv" | wc -l)" -eq 7 ] || { echo "FAIL one: expected header + 6 rows"; fail=1; }
rows "$tmp/one.csv" | head -1 | grep -q '^case,element.k23.clearance,time.t_end,error,events,Q1,' || { echo "FAIL one: header"; fail=1; }
rows "$tmp/one.csv" | sed -n 4p | grep -q '^2,8e-04,0.15,,' || { echo "FAIL one: case 2 parameters"; fail=1; }
# The provenance ahead of the rows: the scene text hashes to scene_sha256, pandas reads the rows (comment="#").
/usr/bin/python3 "$(dirname "$0")/check_provenance.py" csv "$tmp/one.csv" >"$tmp/prov" || { cat "$tmp/prov"; fail=1; }
grep -q '^# command_line: \["[^"]*","sweep","--grid","element.k23.clearance=0.0004:0.0012:3",' "$tmp/one.csv" \
  || { echo "FAIL one: the command line is not recorded"; fail=1; }
[ ! -e "$tmp/one.csv.journal" ] || { echo "FAIL one: journal left behind"; fail=1; }
check threads 0 "" -- "$clunk" sweep "${d[@]}" --out "$tmp/threads.csv" --threads 3
same threads-same-bytes "$tmp/one.csv" "$tmp/threads.csv"
check no-overwrite 2 "exists already" -- "$clunk" sweep "${d[@]}" --out "$tmp/one.csv"

for i in 0 1 2 3; do check shard-$i 0 "" -- "$clunk" sweep "${d[@]}" --shard $i/4 --out "$tmp/s$i.jsonl"; done
check merge 0 "" -- "$clunk" sweep merge "$tmp/s2.jsonl" "$tmp/s0.jsonl" "$tmp/s3.jsonl" "$tmp/s1.jsonl" --out "$tmp/merged.csv"
same merge-equals-one-run "$tmp/one.csv" "$tmp/merged.csv"
head -1 "$tmp/s0.jsonl" | grep -q '^{"provenance":{"clunk_version":' || { echo "FAIL shard: JSON lines without the provenance line"; fail=1; }
grep -q '^# command_line: \[[^]]*"sweep","merge",' "$tmp/merged.csv" || { echo "FAIL merge: not the merge's command line"; fail=1; }
# A shard of another scene (one inertia changed, the same columns) is not merged.
grep '^# scene_toml| ' "$tmp/one.csv" | sed 's/^# scene_toml| //' | awk '/^J = / && !done {print "J = 0.0123"; done=1; next} {print}' >"$tmp/other.toml"
grep -q '^J = 0.0123$' "$tmp/other.toml" || { echo "FAIL other scene: no inertia line changed"; fail=1; }
check shard-other 0 "" -- "$clunk" sweep "${d[@]}" --scene "$tmp/other.toml" --shard 1/4 --out "$tmp/o1.jsonl"
check merge-other-scene 2 "o1.jsonl: design_sha256: is a shard of another sweep than $tmp/s0.jsonl" -- \
  "$clunk" sweep merge "$tmp/s0.jsonl" "$tmp/o1.jsonl" "$tmp/s2.jsonl" "$tmp/s3.jsonl" --out "$tmp/m4.csv"
[ ! -e "$tmp/m4.csv" ] || { echo "FAIL merge-other-scene: output left behind"; fail=1; }
check merge-missing 2 "merge: shard 1/4: is missing" -- "$clunk" sweep merge "$tmp/s0.jsonl" "$tmp/s2.jsonl" "$tmp/s3.jsonl" --out "$tmp/m2.csv"
[ ! -e "$tmp/m2.csv" ] || { echo "FAIL merge-missing: output left behind"; fail=1; }
check merge-twice 2 "is also in" -- "$clunk" sweep merge "$tmp/s0.jsonl" "$tmp/s0.jsonl" --out "$tmp/m3.csv"

# a sweep stopped after 2 cases (as if killed), its journal torn mid-line, then resumed
check stopped 0 "run again to continue" -- "$clunk" sweep "${d[@]}" --out "$tmp/r.csv" --limit 2 --threads 2
[ ! -e "$tmp/r.csv" ] || { echo "FAIL stopped: table written before the sweep is complete"; fail=1; }
[ "$(wc -l <"$tmp/r.csv.journal")" -eq 3 ] || { echo "FAIL stopped: journal should hold a header and 2 cases"; fail=1; }
printf '{"case":5,"row":[5,0.0012' >>"$tmp/r.csv.journal"
check resumed 0 "" -- "$clunk" sweep "${d[@]}" --out "$tmp/r.csv" --threads 2
same resumed-equals-one-run "$tmp/one.csv" "$tmp/r.csv"
check stopped-2 0 "" -- "$clunk" sweep "${d[@]}" --out "$tmp/q.csv" --limit 2
check other-sweep 2 "the journal belongs to another sweep" -- "$clunk" sweep --grid element.k23.clearance=1e-3 --out "$tmp/q.csv"

# Shards carry the design's identity (doc/sweeps.md, "Identity"): a missing last shard, a shard of another
# design with the same columns and an edited row are refused; a CRLF copy of a shard is the same shard.
check merge-last-missing 2 "merge: shard 3/4: is missing" -- "$clunk" sweep merge "$tmp/s0.jsonl" "$tmp/s1.jsonl" "$tmp/s2.jsonl" --out "$tmp/m5.csv"
check shard-foreign 0 "" -- "$clunk" sweep --grid element.k23.clearance=0.0004:0.0012:3 --grid time.t_end=0.15,0.25 --shard 1/4 --out "$tmp/f1.jsonl"
check merge-foreign 2 "f1.jsonl: design_sha256: is a shard of another sweep than $tmp/s0.jsonl" -- \
  "$clunk" sweep merge "$tmp/s0.jsonl" "$tmp/f1.jsonl" "$tmp/s2.jsonl" "$tmp/s3.jsonl" --out "$tmp/m6.csv"
for i in 0 1; do check shard-csv-$i 0 "" -- "$clunk" sweep "${d[@]}" --shard $i/2 --out "$tmp/c$i.csv"; done
sed 's/^\(1,4e-04,0.2,,\)\([0-9]*\)/\1\21/' "$tmp/c1.csv" >"$tmp/e1.csv"
cmp -s "$tmp/c1.csv" "$tmp/e1.csv" && { echo "FAIL edited-row: no row edited"; fail=1; }
check merge-edited-row 2 "e1.csv: rows_sha256: the rows differ from those written" -- "$clunk" sweep merge "$tmp/c0.csv" "$tmp/e1.csv" --out "$tmp/m7.csv"
check shard-jsonl-1 0 "" -- "$clunk" sweep "${d[@]}" --shard 1/2 --out "$tmp/c1.jsonl"
check merge-csv-jsonl 0 "" -- "$clunk" sweep merge "$tmp/c0.csv" "$tmp/c1.jsonl" --out "$tmp/m9.jsonl"
check merge-csv-jsonl-2 0 "" -- "$clunk" sweep merge "$tmp/m9.jsonl" --out "$tmp/m9.csv"
same merge-csv-jsonl-equals-one-run "$tmp/one.csv" "$tmp/m9.csv"
sed 's/$/\r/' "$tmp/c1.csv" >"$tmp/crlf1.csv"
check merge-crlf 0 "" -- "$clunk" sweep merge "$tmp/c0.csv" "$tmp/crlf1.csv" --out "$tmp/m8.csv"
same merge-crlf-equals-one-run "$tmp/one.csv" "$tmp/m8.csv"
for f in m5 m6 m7; do [ ! -e "$tmp/$f.csv" ] || { echo "FAIL $f: output left behind"; fail=1; }; done

# A resumed sweep whose scene changed in a part that is no parameter value (the metrics body) is refused.
cp "$tmp/other.toml" "$tmp/body.toml"
check body-stopped 0 "run again to continue" -- "$clunk" sweep "${d[@]}" --scene "$tmp/body.toml" --out "$tmp/b.csv" --limit 3
sed -i 's/^\[metrics\]$/[metrics]\nbody = "J2"/' "$tmp/body.toml"
grep -q '^body = "J2"$' "$tmp/body.toml" || { echo "FAIL body: the scene was not changed"; fail=1; }
check body-changed 2 "the journal belongs to another sweep" -- "$clunk" sweep "${d[@]}" --scene "$tmp/body.toml" --out "$tmp/b.csv"
[ ! -e "$tmp/b.csv" ] || { echo "FAIL body-changed: table written"; fail=1; }
# An edited journal line is refused.
check edit-stopped 0 "run again to continue" -- "$clunk" sweep "${d[@]}" --out "$tmp/e.csv" --limit 2
sed -i '2s/"row":\[0,0.0004,/"row":[0,0.0005,/' "$tmp/e.csv.journal"
grep -q '"row":\[0,0.0005,' "$tmp/e.csv.journal" || { echo "FAIL edit: journal not edited"; fail=1; }
check edit-refused 2 "e.csv.journal: line 2: its checksum does not match" -- "$clunk" sweep "${d[@]}" --out "$tmp/e.csv"

# --set changes the scene before the design: the same rows as a scene file with that value.
grep '^# scene_toml| ' "$tmp/one.csv" | sed 's/^# scene_toml| //' | sed '0,/^c = 0.1$/s//c = 0.3/' >"$tmp/c03.toml"
grep -q '^c = 0.3$' "$tmp/c03.toml" || { echo "FAIL set: no damping line changed"; fail=1; }
check set 0 "" -- "$clunk" sweep "${d[@]}" --set element.k23.c=0.3 --out "$tmp/set.csv"
check set-file 0 "" -- "$clunk" sweep "${d[@]}" --scene "$tmp/c03.toml" --out "$tmp/setfile.csv"
cmp -s <(rows "$tmp/set.csv") <(rows "$tmp/setfile.csv") && echo "ok   set-equals-file" || { echo "FAIL set-equals-file"; fail=1; }
cmp -s <(rows "$tmp/set.csv") <(rows "$tmp/one.csv") && { echo "FAIL set: --set changed nothing"; fail=1; }
grep -q '^# scene_toml| c = 0.3$' "$tmp/set.csv" || { echo "FAIL set: provenance lacks the set value"; fail=1; }
check set-bad 2 "--set" -- "$clunk" sweep "${d[@]}" --set element.k23.c=-1 --out "$tmp/bad.csv"

# A design too large to hold is refused before it is built (exit 2, not an allocation failure).
check huge-lhs 2 "--samples: 1000000000: more than the 1000000 cases" -- "$clunk" sweep --lhs element.k23.clearance=4e-4:1.2e-3 --samples 1000000000 --limit 1 --out "$tmp/bad.csv"
check huge-grid 2 "more than the 1000000 cases" -- "$clunk" sweep --grid element.k23.clearance=4e-4:1.2e-3:1000 --grid excitation.0.Tm=40:80:1000 --grid time.t_end=0.1:0.2:1000 --limit 1 --out "$tmp/bad.csv"

if "$clunk" sweep "${d[@]}" --out "$tmp/one.h5" --quiet 2>"$tmp/err"; then
  check h5-threads 0 "" -- "$clunk" sweep "${d[@]}" --out "$tmp/two.h5" --threads 2
  # The same bytes but for the command_line attribute: both read back to the same table and provenance.
  check h5-merge 0 "" -- "$clunk" sweep merge "$tmp/one.h5" --out "$tmp/h5.csv"
  check h5-merge-2 0 "" -- "$clunk" sweep merge "$tmp/two.h5" --out "$tmp/h5-2.csv"
  same h5-read-back "$tmp/one.csv" "$tmp/h5.csv"
  same h5-threads-same "$tmp/h5.csv" "$tmp/h5-2.csv"
  # shards in three formats merge into the one run's table
  check h5-shard 0 "" -- "$clunk" sweep "${d[@]}" --shard 2/4 --out "$tmp/s2.h5"
  check csv-shard 0 "" -- "$clunk" sweep "${d[@]}" --shard 3/4 --out "$tmp/s3.csv"
  check merge-mixed 0 "" -- "$clunk" sweep merge "$tmp/s0.jsonl" "$tmp/s1.jsonl" "$tmp/s2.h5" "$tmp/s3.csv" --out "$tmp/mixed.csv"
  same merge-mixed-equals-one-run "$tmp/one.csv" "$tmp/mixed.csv"
  [ "$(stat -c %s "$tmp/one.h5")" -eq "$(stat -c %s "$tmp/two.h5")" ] || { echo "FAIL h5-threads: sizes differ"; fail=1; }
  # h5py (python3-h5py, installed by scripts/install-deps.sh) reads the file as a user would.
  /usr/bin/python3 - "$tmp/one.h5" <<'PY' && echo "ok   h5py" || { echo "FAIL h5py"; fail=1; }
import sys, h5py
f = h5py.File(sys.argv[1], "r")
cols = [c.decode() if isinstance(c, bytes) else c for c in f.attrs["columns"]]
assert cols[:4] == ["case", "element.k23.clearance", "time.t_end", "error"], cols
assert list(f["case"][:]) == [0, 1, 2, 3, 4, 5]
assert abs(f["element.k23.clearance"][2] - 0.0008) < 1e-18
assert all(q.decode().startswith(("D", "S", "0")) for q in f["Q1"][:])
import hashlib
a = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
assert hashlib.sha256(a["scene_toml"].encode()).hexdigest() == a["scene_sha256"], "scene_sha256"
assert a["clunk_version"] and a["git_commit"] and '"sweep"' in a["command_line"], a["command_line"]
PY
else
  grep -q "built without HDF5" "$tmp/err" && echo "skip hdf5 (built without HDF5)" || { echo "FAIL hdf5"; cat "$tmp/err"; fail=1; }
fi

# a case with parameters refused only together: its error in its row, the sweep goes on
printf 'excitation.0.ta,excitation.0.tb\n0.025,0.075\n0.06,0.05\n' >"$tmp/cases.csv"
check case-error 0 "" -- "$clunk" sweep --cases "$tmp/cases.csv" --out "$tmp/ce.csv"
grep -q "2 cases, 1 with an error" "$tmp/out" || { echo "FAIL case-error: summary line"; fail=1; }
rows "$tmp/ce.csv" | sed -n 3p | grep -q '^1,0.06,0.05,[^,]*excitation.0.tb: must be >= ta,,' || { echo "FAIL case-error: row"; fail=1; }

# A CSV of cases with a byte order mark, CRLF and '#' comment lines is read as without them.
printf '\357\273\277# ramp times\r\nexcitation.0.ta,excitation.0.tb\r\n# the first case\r\n0.025,0.075\r\n0.06,0.05\r\n' >"$tmp/bom.csv"
check cases-bom 0 "" -- "$clunk" sweep --cases "$tmp/bom.csv" --out "$tmp/bom-out.csv"
cmp -s <(rows "$tmp/bom-out.csv") <(rows "$tmp/ce.csv") && echo "ok   cases-bom-same" || { echo "FAIL cases-bom-same"; fail=1; }
printf 'excitation.0.ta,\357\273\277excitation.0.tb\n0.025,0.075\n' >"$tmp/bom2.csv"
check cases-bom-inside 2 "bom2.csv: line 1: a header name holds a UTF-8 byte order mark" -- "$clunk" sweep --cases "$tmp/bom2.csv" --out "$tmp/bad.csv"

check unknown-path 2 "--grid: element.k99.clearance: is not a parameter path" -- "$clunk" sweep --grid element.k99.clearance=1e-3 --out "$tmp/bad.csv"
check negative-clearance 2 "--grid: element.k23.clearance: -0.001: must be finite and >= 0" -- "$clunk" sweep --grid element.k23.clearance=-1e-3,1e-3 --out "$tmp/bad.csv"
check malformed-grid 2 "--grid: element.k23.clearance=1e-3:2: expected PATH=a:b:n" -- "$clunk" sweep --grid element.k23.clearance=1e-3:2 --out "$tmp/bad.csv"
check malformed-lhs 2 "--lhs: element.k23.clearance: needs a < b" -- "$clunk" sweep --lhs element.k23.clearance=2e-3:1e-3 --samples 4 --out "$tmp/bad.csv"
check lhs-no-samples 2 "--samples" -- "$clunk" sweep --lhs element.k23.clearance=1e-3:2e-3 --out "$tmp/bad.csv"
printf 'element.k23.clearance\n1e-3,2\n' >"$tmp/badcases.csv"
check malformed-cases 2 "badcases.csv: line 2: 2 values for 1 columns" -- "$clunk" sweep --cases "$tmp/badcases.csv" --out "$tmp/bad.csv"
check bad-shard 2 "--shard: 3/2: needs 0 <= i < N" -- "$clunk" sweep --grid element.k23.clearance=1e-3 --shard 3/2 --out "$tmp/bad.csv"
check two-designs 2 "exactly one kind of design" -- "$clunk" sweep --grid element.k23.clearance=1e-3 --cases "$tmp/cases.csv" --out "$tmp/bad.csv"
check no-format 2 "--out: $tmp/bad.txt: cannot tell the format" -- "$clunk" sweep --grid element.k23.clearance=1e-3 --out "$tmp/bad.txt"
ls "$tmp" | grep -q '^bad\.' && { echo "FAIL: output or journal left behind by bad input"; fail=1; }
ls "$tmp" | grep -q '\.tmp\.' && { echo "FAIL: temporary file left behind"; fail=1; }

check lhs 0 "" -- "$clunk" sweep --lhs element.k23.clearance=4e-4:1.2e-3 --samples 3 --seed 5 --out "$tmp/lhs.jsonl" --threads 2
[ "$(wc -l <"$tmp/lhs.jsonl")" -eq 4 ] || { echo "FAIL lhs: the provenance line and 3 rows"; fail=1; }
exit $fail
