#!/usr/bin/env bash
# clunk report on any scene, and clunk paper (the same report with the paper's values beside clunk's): a
# self-contained report.html (inline SVG, HTML tables, the provenance) and report.md, rendered by headless
# Chromium (Debian's chromium) to a PNG that must show the page.
# Usage: report_render_test.sh CLUNK_BINARY SOURCE_DIR
set -u
clunk=$1
src=$2
here=$(dirname "$0")
. "$here/cli_lib.sh"
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3

check report-paper 0 "" -- "$clunk" report --out "$tmp/paper"
check report-table-scene 0 "" -- "$clunk" report --scene "$src/fuzz/corpus/scene/two-inertias-table.toml" --out "$tmp/table"
check report-two 0 "" -- "$clunk" report --scene "$src/doc/scenes/two-clearances.toml" --set excitation.0.Tm=100 --out "$tmp/two"
check report-needs-out 2 "--out is required" -- "$clunk" report
shared_paper
ln -s "$paper" "$tmp/clunk-paper"
grep -qx "wrote $paper/report.html and $paper/report.md" "$paper_stdout" || { echo "FAIL paper-report: result line"; fail=1; }
for d in paper table two clunk-paper; do
  h="$tmp/$d/report.html"
  [ -s "$h" ] && [ -s "$tmp/$d/report.md" ] || { echo "FAIL report-$d: report.html or report.md missing"; fail=1; continue; }
  grep -Eq '(src|href)=' "$h" && { echo "FAIL report-$d: report.html refers to other files"; fail=1; }
  [ "$(grep -c '<svg' "$h")" -ge 3 ] || { echo "FAIL report-$d: fewer than 3 inline figures"; fail=1; }
  [ "$(grep -c '<table' "$h")" -ge 3 ] || { echo "FAIL report-$d: fewer than 3 tables"; fail=1; }
  # The provenance: the scene text shown is the one hashed.
  $py - "$h" <<'PY' || fail=1
import hashlib, html, re, sys
t = open(sys.argv[1], encoding="utf-8").read()
toml = html.unescape(re.search(r'<pre class="scene">(.*?)</pre>', t, re.S).group(1))
sha = re.search(r"<td>scene_sha256</td><td>([0-9a-f]{64})</td>", t).group(1)
if hashlib.sha256(toml.encode()).hexdigest() != sha:
    print("FAIL report: the scene text in report.html does not hash to its scene_sha256"); sys.exit(1)
PY
done
grep -q "Excitation map" "$tmp/paper/report.md" && grep -q "| 1 | 1 | 40 |" "$tmp/paper/report.md" || { echo "FAIL report-paper: no map table"; fail=1; }
grep -q "Not applicable" "$tmp/table/report.md" || { echo "FAIL report-table-scene: a map of a table excitation"; fail=1; }
grep -q "k45" "$tmp/two/report.md" || { echo "FAIL report-two: no phase plane of k45"; fail=1; }
# The paper's report: the report's sections with the paper's values beside clunk's, in both renderings.
p="$tmp/clunk-paper"
for f in report.md report.html; do
  grep -q "paper f (Hz)" "$p/$f" || { echo "FAIL paper-report: $f has no paper column in the modes table"; fail=1; }
  grep -q "Phase planes of the clearances" "$p/$f" || { echo "FAIL paper-report: $f lacks the report's phase-plane section"; fail=1; }
done
grep -q '<th>paper</th>' "$p/report.html" || { echo "FAIL paper-report: the paper's Table 4 column is not an HTML table"; fail=1; }
grep -q '<td>D(1)</td>' "$p/report.html" || { echo "FAIL paper-report: the Q1 grid is not an HTML table"; fail=1; }
grep -q '| 55.3 \[55.2\] |' "$p/report.md" && grep -q '<td>55.3 \[55.2\]</td>' "$p/report.html" \
  || { echo "FAIL paper-report: Table 5's gamma* beside the paper's 55.2 missing in one rendering"; fail=1; }
[ -s "$p/report_phase_k23.svg" ] && [ -s "$p/fig13.png" ] || { echo "FAIL paper-report: the SVG or the gnuplot figures missing"; fail=1; }
# Another scene (--set): clunk's values without the paper's modal targets and Table 4 beside them.
check paper-report-set 0 "" -- "$clunk" paper --set element.k23.k=300000 --out "$tmp/paper-set"
grep -q "undamped f (Hz)" "$tmp/paper-set/report.html" || { echo "FAIL paper-report-set: no modes table"; fail=1; }
grep -q "paper f (Hz)\|<th>paper</th>" "$tmp/paper-set/report.html" && { echo "FAIL paper-report-set: the paper's values beside another scene"; fail=1; }

if ! command -v chromium >/dev/null; then
  echo "skip chromium rendering: chromium is not installed (scripts/install-deps.sh installs it)"
  exit $fail
fi
render() {  # render HTML PNG: headless Chromium, 1100 x 4000 pixels; console messages to $tmp/console
  chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --enable-logging=stderr --v=0 \
    --user-data-dir="$tmp/chromium-profile" --window-size=1100,4000 --screenshot="$2" "file://$1" >/dev/null 2>"$tmp/console"
}
for d in paper table clunk-paper; do
  render "$tmp/$d/report.html" "$tmp/$d.png"
  $py "$here/check_png.py" "$tmp/$d.png" 1100 4000 || fail=1
  grep -q "CONSOLE" "$tmp/console" && { echo "FAIL report-$d: console messages:"; grep CONSOLE "$tmp/console"; fail=1; }
done
# The check tells a blank page from a report.
printf '<!DOCTYPE html><html><body></body></html>\n' >"$tmp/blank.html"
render "$tmp/blank.html" "$tmp/blank.png"
$py "$here/check_png.py" "$tmp/blank.png" 1100 4000 >/dev/null && { echo "FAIL check_png: a blank page passed"; fail=1; }
echo "ok   chromium rendering"
exit $fail
