#!/usr/bin/env bash
# Growth of the exact solver's cost with the model size n and the number of clearances C: chains from
# benchmarks/make_chain.py (parameters stated there), 0.5 s each, one run per case on one thread.
#   benchmarks/large_models.sh [CLUNK_BINARY] > benchmarks/results/large_models.csv
# Columns: n, clearances, events, configurations (decompositions), wall s, ms per event, ms per
# decomposition (the whole run's time over the decompositions: an upper bound), peak resident MB of the run.
set -euo pipefail
clunk=${1:-./build/tools/clunk}
here=$(dirname "$0")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "n,clearances,events,configurations,wall_s,ms_per_event,ms_per_configuration,max_rss_MB"
for n in 10 20 50 100; do
  for c in 1 5 20; do
    [ "$c" -lt "$n" ] || continue
    python3 "$here/make_chain.py" "$n" "$c" >"$tmp/s.toml"
    python3 - "$clunk" "$tmp/s.toml" "$n" "$c" <<'PY'
import json, resource, subprocess, sys
out = subprocess.run([sys.argv[1], "simulate", "--scene", sys.argv[2], "--json"], check=True, capture_output=True, text=True).stdout
j = json.loads(out)
s = j["summary"]
ev, cf, w = len(j["events"]), s["configurations"], s["wall_time_s"]
rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024  # kB on Linux
print(f"{sys.argv[3]},{sys.argv[4]},{ev},{cf},{w:.3f},{1e3 * w / max(ev, 1):.3f},{1e3 * w / max(cf, 1):.2f},{rss:.0f}")
PY
  done
done
