#!/usr/bin/env bash
# The speed table of doc/speed.md, measured in one run:
#   benchmarks/speed.sh [BUILD_DIR]        (default ./build; Release)
# 1. clunk_bench, 3 repetitions, medians: the paper scene (us per event), the 45-case map bare and with
#    every metric (1 and 2 threads), the map by the BDF at the paper's setting (all in-process, CPU time);
# 2. whole-process CPU (user + sys) of `clunk map --json --threads 1`, median of 5 runs, against the
#    in-process BDF map of step 1 (the BDF has no map command; its process start would only add to it);
# 3. SUNDIALS CVODE on the map (benchmarks/cvode_map.cpp), when built;
# 4. the large-model table, benchmarks/large_models.sh.
# Writes benchmarks/results/speed.json (raw), benchmarks/results/speed.md (the tables, with the load average
# before and after) and replaces the table between the speed-table markers in doc/speed.md.
set -euo pipefail
build=${1:-./build}
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
results="$here/results"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
"$build/benchmarks/clunk_bench" --benchmark_filter='PaperScene|Decomposition|Map_' --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_format=json >"$results/speed.json"
/usr/bin/python3 - "$build/tools/clunk" >"$tmp/process.txt" <<'PY'
import resource, statistics, subprocess, sys
cpu = []
for _ in range(5):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.argv[1], "map", "--json", "--threads", "1"], check=True, stdout=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
print(statistics.median(cpu))
PY
# SUNDIALS CVODE with rootfinding on the same map (benchmarks/cvode_map.cpp, built when libsundials-dev is
# installed by hand; scripts/install-deps.sh leaves it out): rtol 1e-9, the setting of the speed goal, and 1e-8, the cheapest that reproduces every case's
# exact event sequence. CPU time of the integrations only, best of 3.
: >"$results/cvode_map.csv"
if [ -x "$build/benchmarks/clunk_cvode_map" ]; then
  for rtol in 1e-9 1e-8; do "$build/benchmarks/clunk_cvode_map" "$rtol" >>"$results/cvode_map.csv" 2>/dev/null; done
fi
bash "$here/large_models.sh" "$build" >"$results/large_models.csv"
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
/usr/bin/python3 - "$results" "$(cat "$tmp/process.txt")" "$load_before" "$load_after" "$root/doc/speed.md" <<'PY'
import csv, json, re, sys
results, process_s, load0, load1, readme = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
bench = {b["run_name"]: b for b in json.load(open(f"{results}/speed.json"))["benchmarks"] if b["aggregate_name"] == "median"}
def ms(name, clock="cpu_time"):
    b = bench[name]
    scale = {"ms": 1.0, "us": 1e-3, "ns": 1e-6}[b["time_unit"]]
    return b[clock] * scale
events_paper, events_map = 94, 2417  # fixed by the scene and the map (tests/test_solver and test_metrics check them)
paper = ms("BM_PaperScene_Warm")
bare, full1 = ms("BM_Map_ExactBare"), ms("BM_Map_ExactWithMetrics/1/real_time")
full2 = ms("BM_Map_ExactWithMetrics/2/real_time", "real_time")
bdf = ms("BM_Map_BdfPaperSetting")
rows = [
    ("paper scene, 0.5 s, 94 events, workspace reused", f"{paper:.3g} ms ({1e3 * paper / events_paper:.3g} µs per event)"),
    ("paper scene, fresh workspace (3 spectral decompositions)", f"{ms('BM_PaperScene_Cold'):.3g} ms"),
    ("one spectral decomposition (5 inertias)", f"{1e3 * ms('BM_Decomposition'):.3g} µs"),
    ("the 45-case map M̄, bare exact simulations (2417 events)", f"{bare:.3g} ms ({1e3 * bare / events_map:.3g} µs per event)"),
    ("the map with every metric (Q1–Q7, d/e/g/h, Table 4), 1 thread / 2 threads (wall)", f"{full1:.3g} ms / {full2:.3g} ms"),
    ("whole process `clunk map --json --threads 1` (CPU, median of 5)", f"{1e3 * process_s:.3g} ms"),
    ("the map by the BDF at the paper's setting (rtol 1e-3, atol 1e-6, hmax 4e-5 s, step-over), in-process", f"{bdf:.4g} ms"),
]
# rtol,atol,cases,cases_with_exact_sequence,max_event_time_error_s,cvode_cpu_s,cvode_steps,cvode_rhs_evals
cvode = {r[0]: r for r in csv.reader(open(f"{results}/cvode_map.csv"))}
for rtol in ("1e-09", "1e-08"):
    if rtol in cvode:
        r = cvode[rtol]
        rows.append((f"the map by SUNDIALS CVODE with rootfinding, rtol {float(rtol):.0e}".replace("e-0", "e-") + f" ({r[3]} of {r[2]} exact event sequences, "
                     f"event times within {float(r[4]):.1e} s), integration only", f"{1e3 * float(r[5]):.4g} ms"))
lines = ["| case | time |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows]
ratio = (f"the whole `clunk map --json` process, with every metric and its output, {bdf / (1e3 * process_s):.0f}× faster "
         f"than the BDF's bare map")
if "1e-09" in cvode:
    ratio += (f", {1e3 * float(cvode['1e-09'][5]) / (1e3 * process_s):.0f}× less CPU than CVODE's bare map at rtol 1e-9"
              + (f" and {1e3 * float(cvode['1e-08'][5]) / (1e3 * process_s):.0f}× less than at 1e-8" if "1e-08" in cvode else ""))
lines += ["", f"Ratios in this run: the bare exact map is {bdf / bare:.0f}× faster than the BDF at the paper's setting; "
          f"{ratio}. Load average {load0} before, {load1} after.", ""]
table = list(csv.DictReader(open(f"{results}/large_models.csv")))
if table:
    cols = list(table[0].keys())
    lines += ["Growth with the model size n and the number of clearances (chains of benchmarks/make_chain.py, 0.5 s):", "",
              "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(r[c] for c in cols) + " |" for r in table]
text = "\n".join(lines) + "\n"
open(f"{results}/speed.md", "w").write(text)
src = open(readme).read()
begin, end = "<!-- speed-table: generated by benchmarks/speed.sh -->", "<!-- /speed-table -->"
pattern = re.compile(re.escape(begin) + ".*?" + re.escape(end), re.S)
if not pattern.search(src):
    sys.exit("doc/speed.md has no speed-table markers")
open(readme, "w").write(pattern.sub(lambda _: begin + "\n" + text + end, src))
print(text)
PY
