#!/usr/bin/env bash
# Excitation type "file" from the command line (doc/scene-format.md): the worked example
# doc/scenes/tip-in-trace.toml gives the events of the same rows written as an inline table, byte for byte,
# from any working directory (the trace's path is relative to the scene file); its provenance holds the
# trace's SHA-256, so that a changed trace is refused by the recorded scene; a bad trace is exit 2, one line,
# naming the file, line and column, and leaves no output file; --set reaches scale and offset.
# Usage: cli_torque_file_test.sh CLUNK_BINARY SOURCE_DIR
set -u
clunk=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
src=$2
. "$(dirname "$0")/cli_lib.sh"
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
scene=$src/doc/scenes/tip-in-trace.toml
trace=$src/doc/scenes/tip-in-trace.csv

# The same scene with the trace's rows pasted as an inline table, their torques as scale * T + offset ($1,
# $2); with $3 = merged, without the rows that lie exactly (in decimal, by fractions) on the line through the
# row kept before them and the row after them: the rows the trace's collinear merge drops.
table_scene() {
  $py - "$scene" "$trace" "$1" "$2" "${3:-}" <<'PY'
import csv, sys
from fractions import Fraction as F
scene, trace, scale, offset, merged = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
text = open(scene).read()
rows = [(r["t_s"], r["T_N_m"]) for r in csv.DictReader(l for l in open(trace) if not l.startswith("#"))]
if merged:
    kept = [rows[0]]
    for i in range(1, len(rows) - 1):
        (ta, qa), (ti, qi), (te, qe) = [(F(t), F(q)) for t, q in (kept[-1], rows[i], rows[i + 1])]
        if (qi - qa) * (te - ta) != (qe - qa) * (ti - ta):
            kept.append(rows[i])
    rows = kept + [rows[-1]]
    print(len(rows), "rows after the exact merge", file=sys.stderr)
head, tail = text.split("[excitation]")
tail = tail[tail.index("[initial]"):]
table = '[excitation]\ntype = "table"\ninertia = "J1"\nt = [%s]\ntorque = [%s]\n\n' % (
    ", ".join(t for t, q in rows), ", ".join(repr(scale * float(q) + offset) for t, q in rows))
print(head + table + tail, end="")
PY
}
table_scene 1 0 merged >"$tmp/table.toml"
table_scene 1 0 >"$tmp/unmerged.toml"
# The JSON before the provenance (the events) and the summary without the wall time, as bytes; nothing
# (and so no match) for a file that holds no events.
solution_bytes() { $py -c '
import sys, re
t = open(sys.argv[1]).read()
if "\"t_s\"" in t and "\"summary\"" in t:
    print(t.split("\"provenance\"")[0] + re.sub(r"\"wall_time_s\": [^\n]*\n", "", t.split("\"summary\"")[1]))' "$1"; }
same_solution() {  # same_solution NAME A.json B.json
  local a b
  a=$(solution_bytes "$2")
  b=$(solution_bytes "$3")
  if [ -n "$a" ] && [ "$a" = "$b" ]; then echo "ok   $1"; else echo "FAIL $1: the events differ (or there are none)"; fail=1; fi
}

mkdir -p "$tmp/elsewhere"
check_to "$tmp/file.json" file-from-elsewhere 0 "" -- bash -c 'cd "$0/elsewhere" && exec "$1" simulate --scene "$2" --json' "$tmp" "$clunk" "$scene"
check_to "$tmp/table.json" table 0 "" -- "$clunk" simulate --scene "$tmp/table.toml" --json
same_solution file-equals-table "$tmp/file.json" "$tmp/table.json"
check_to "$tmp/unmerged.json" unmerged-table 0 "" -- "$clunk" simulate --scene "$tmp/unmerged.toml" --json
if $py -c '
import json, sys
a, b = (json.load(open(f))["events"] for f in sys.argv[1:])
sys.exit(not (len(a) == len(b) > 0 and all(abs(x["t_s"] - y["t_s"]) <= 1e-12 and x["to"] == y["to"] for x, y in zip(a, b))))' \
  "$tmp/file.json" "$tmp/unmerged.json"; then
  echo "ok   file-equals-unmerged-table-to-1e-12-s"
else
  echo "FAIL file-equals-unmerged-table-to-1e-12-s"; fail=1
fi

# The provenance's scene names the trace by its SHA-256; that scene refuses a changed trace.
sha=$(sha256sum "$trace" | cut -d' ' -f1)
if grep -q "sha256 = \\\\\"$sha\\\\\"" "$tmp/file.json"; then echo "ok   provenance-sha256"; else echo "FAIL provenance-sha256: no sha256 = \"$sha\""; fail=1; fi
mkdir -p "$tmp/copy"
cp "$scene" "$trace" "$tmp/copy/"
$py -c 'import json,sys; open(sys.argv[2], "w").write(json.load(open(sys.argv[1]))["provenance"]["scene_toml"])' "$tmp/file.json" "$tmp/copy/recorded.toml"
check recorded-scene-runs 0 "" -- "$clunk" simulate --scene "$tmp/copy/recorded.toml" --json
sed -i 's/^0.1000,1500,.*/0.1000,1500,80.00/' "$tmp/copy/tip-in-trace.csv"
check recorded-scene-changed-trace 2 "recorded.toml: excitation[1].sha256: is $sha, but '$tmp/copy/tip-in-trace.csv' has SHA-256" -- \
  "$clunk" simulate --scene "$tmp/copy/recorded.toml" --json

# A time that goes back: exit 2, one line, file, line and column; no output file.
sed 's/^0.1000,1500,/0.0990,1500,/' "$trace" >"$tmp/copy/tip-in-trace.csv"
check_to /dev/null bad-trace 2 "tip-in-trace.toml: excitation.file: '$tmp/copy/tip-in-trace.csv' line 203, column 1: time must increase (0.0990 after 0.0995)" -- \
  "$clunk" simulate --scene "$tmp/copy/tip-in-trace.toml" --csv "$tmp/copy/out.csv"
if [ -e "$tmp/copy/out.csv" ]; then echo "FAIL bad-trace-no-output: out.csv written"; fail=1; else echo "ok   bad-trace-no-output"; fi
check short-trace 2 "tip-in-trace.csv' line 503: 't_s' ends at 0.25 s, before the run's end t_end = 0.3 s (the trace must cover the run)" -- \
  "$clunk" simulate --scene "$scene" --set time.t_end=0.3 --json

# scale and offset, in the scene or by --set, are the table of the scaled and offset rows.
check_to "$tmp/scaled.json" set-scale-offset 0 "" -- "$clunk" simulate --scene "$scene" --set excitation.0.scale=0.5 --set excitation.0.offset=-5 --json
table_scene 0.5 -5 merged >"$tmp/scaled.toml"
check_to "$tmp/scaled_table.json" scaled-table 0 "" -- "$clunk" simulate --scene "$tmp/scaled.toml" --json
same_solution scale-offset-equals-table "$tmp/scaled.json" "$tmp/scaled_table.json"
[ -n "${KEEP:-}" ] && cp -r "$tmp" "$KEEP"
exit $fail
