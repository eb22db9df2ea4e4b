#!/usr/bin/env bash
# Every command's work is bounded: the analyses of a run (metrics, maps, sweeps, reports) scan within what the
# run left of the solver's work cap and stop with exit 3 naming the fastest mode; the modal analysis refuses a
# model above the decomposition cap (exit 3) instead of running for minutes. The inputs reach their cap at once:
# the test's time is bounded by its ctest TIMEOUT, not measured.
# Usage: cli_bounds_test.sh CLUNK_BINARY SOURCE_DIR
set -u
clunk=$1
src=$2
. "$(dirname "$0")/cli_lib.sh"
# The paper scene with J3 = 1e-12 kg m^2: a 1.04e8 Hz mode. The solver's doubling interval passes it in 3363
# scan intervals; the metrics' quarter-period scans would need about 10^6 per search.
light=(--set inertia.J3.J=1e-12)

check map-scan-cap 3 "Hz) sets its interval" -- "$clunk" map "${light[@]}" --tm 80 --ratios 1 --max-scan-intervals 20000
grep -q "max_scan_intervals = 20000 (the run took 3363)" "$tmp/err" || { echo "FAIL map-scan-cap: the cap and the run's share"; cat "$tmp/err"; fail=1; }
# The default cap too (2e7 intervals, what the solver itself allows): it ends, exit 3.
check map-default-cap 3 "scan limit: the analysis of the solution" -- "$clunk" map "${light[@]}" --tm 80 --ratios 1
check report-scan-cap 3 "Hz) sets its interval" -- "$clunk" report "${light[@]}" --out "$tmp/rep" --max-scan-intervals 20000
[ ! -e "$tmp/rep/report.md" ] && [ ! -e "$tmp/rep/report.html" ] || { echo "FAIL report-scan-cap: a report written"; fail=1; }
# A sweep records the limit in the case's error column and goes on (doc/sweeps.md).
check sweep-scan-cap 0 "" -- "$clunk" sweep --grid inertia.J3.J=1e-12 --out "$tmp/sw.csv"
grep -v '^#' "$tmp/sw.csv" | sed -n 2p | grep -q '^0,1e-12,"numerical error: scan limit: the analysis of the solution .* Hz) sets its interval' \
  || { echo "FAIL sweep-scan-cap: case 0's error"; cat "$tmp/sw.csv" | grep -v '^#'; fail=1; }
# The normal scene within a small cap is unchanged: the map's JSON is the same but for the provenance (the
# command line and the cap it records).
results() { python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); del j["provenance"]; print(json.dumps(j))' "$1"; }
check map-small-cap-normal 0 "" -- "$clunk" map --tm 80,120 --ratios 1,1.4 --json --max-scan-intervals 20000
cp "$tmp/out" "$tmp/capped.json"
check map-normal 0 "" -- "$clunk" map --tm 80,120 --ratios 1,1.4 --json
cmp -s <(results "$tmp/out") <(results "$tmp/capped.json") || { echo "FAIL map-small-cap-normal: the results differ"; fail=1; }

# The modal analysis of a 2000-inertia chain needs 640 MB (above the 256 MiB cap): refused before the work.
python3 "$src/benchmarks/make_chain.py" 2000 10 >"$tmp/chain2000.toml"
check modes-decomposition-cap 3 "decomposition memory cap: the modal analysis of a 2000-inertia model" -- \
  "$clunk" modes --scene "$tmp/chain2000.toml"
check modes-cap-flag 3 "more than max_decomposition_bytes = 1000" -- "$clunk" modes --max-decomposition-bytes 1000
check modes-cap-flag-json 3 "more than max_decomposition_bytes = 1000" -- "$clunk" modes --json --max-decomposition-bytes 1000
check report-decomposition-cap 3 "more than max_decomposition_bytes = 1000" -- \
  "$clunk" report --out "$tmp/rep2" --max-decomposition-bytes 1000
[ ! -e "$tmp/rep2/report.md" ] || { echo "FAIL report-decomposition-cap: a report written"; fail=1; }
# The report's map holds one run's decompositions per thread: the paper scene's run visits 3 configurations
# of 5728 bytes each (SpectralPropagator::memory_bytes of 5 inertias and one clearance), 17184 bytes. Under a
# cap of 20000 one run fits but two threads' (34368) do not, so the map is left out with the reason; on one
# thread it runs.
check report-map-left-out 0 "" -- "$clunk" report --out "$tmp/rep3" --max-decomposition-bytes 20000
grep -q "Left out: one run of this scene holds 17184 bytes of decompositions, and the map's 2 thread(s)" "$tmp/rep3/report.md" \
  || { echo "FAIL report-map-left-out: no reason, or the map ran"; fail=1; }
check report-map-one-thread 0 "" -- "$clunk" report --out "$tmp/rep4" --max-decomposition-bytes 20000 --threads 1
grep -q "Q1 per case" "$tmp/rep4/report.md" && ! grep -q "Left out" "$tmp/rep4/report.md" \
  || { echo "FAIL report-map-one-thread: the map did not run"; fail=1; }
exit $fail
