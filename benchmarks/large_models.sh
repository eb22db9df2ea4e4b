#!/usr/bin/env bash
# Growth of the exact solver's cost with the model size n and the number of clearances C: chains from
# benchmarks/make_chain.py (parameters stated there), 0.5 s each, one run per case on one thread.
#   benchmarks/large_models.sh [BUILD_DIR] > benchmarks/results/large_models.csv
# Columns: n, clearances, the decomposition cache's bound (MiB; 256 is the default), events,
# configurations (decompositions computed: cache misses), cache hits, cache evictions, wall s (the
# summary's), CPU s of the clunk process (user + system: on a shared machine wall time grows with load), ms per
# event (the whole run's time over the events), ms per decomposition (measured alone by
# clunk_decompose_time: best of 6, CPU time, with the CLI's malloc settings given as glibc tunables), the
# same by the dense method with glibc's default malloc settings (what every model paid before the decomposition cache),
# the share of the run spent decomposing (configurations x ms per decomposition / wall), the cache's peak MiB, the MiB of decompositions the Solution holds (its
# distinct configurations), and the run's peak resident MiB (getrusage of the clunk process).
set -euo pipefail
build=${1:-./build}
clunk=$build/tools/clunk
dtime=$build/benchmarks/clunk_decompose_time
here=$(dirname "$0")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "n,clearances,bound_MiB,events,configurations,cache_hits,cache_evictions,wall_s,cpu_s,ms_per_event,ms_per_decomposition,ms_per_decomposition_dense_before,decomposition_share,peak_cache_MiB,solution_decompositions_MiB,max_rss_MiB"
run() {  # run N C BOUND_MIB
  python3 "$here/make_chain.py" "$1" "$2" >"$tmp/s.toml"
  local dec old
  dec=$(GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=16777216 "$dtime" "$tmp/s.toml" 6 | cut -d, -f2)
  old=$("$dtime" "$tmp/s.toml" 6 dense | cut -d, -f2)
  python3 - "$clunk" "$tmp/s.toml" "$1" "$2" "$3" "$dec" "$old" <<'PY'
import json, resource, subprocess, sys
clunk, scene, n, c, bound, dec, old = sys.argv[1:8]
cmd = [clunk, "simulate", "--scene", scene, "--json", "--max-decomposition-bytes", str(int(bound) << 20)]
# Before and after: a python3 started through a shim (pyenv) has already reaped children of its own.
ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
j = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
s = j["summary"]
ev, cf, w, dec = len(j["events"]), s["configurations"], s["wall_time_s"], float(dec)
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
rss, cpu = ru.ru_maxrss / 1024, (ru.ru_utime - ru0.ru_utime) + (ru.ru_stime - ru0.ru_stime)  # kB on Linux
mib = 1 << 20
print(f"{n},{c},{bound},{ev},{cf},{s['cache_hits']},{s['cache_evictions']},{w:.3f},{cpu:.3f},{1e3 * w / max(ev, 1):.3f},{dec:.2f},{float(old):.2f},"
      f"{cf * dec / 1e3 / w:.2f},{s['peak_decomposition_bytes'] / mib:.1f},{s['solution_decomposition_bytes'] / mib:.1f},{rss:.0f}")
PY
}
for n in 10 20 50 100 200; do
  for c in 1 5 10 20; do
    [ "$c" -lt "$n" ] || continue
    [ "$n" -lt 200 ] || [ "$c" -le 5 ] || continue  # 200 x 10 and beyond: minutes
    run "$n" "$c" 256
  done
done
run 100 20 16   # a cache of 10 decompositions: evictions, the same results
