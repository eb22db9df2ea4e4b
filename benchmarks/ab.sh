#!/usr/bin/env bash
# Same-run A/B ratio of two builds of clunk_bench (e.g. the code before and after a change), interleaved
# so that the machine's load drifts over both alike.
#
#   benchmarks/ab.sh OLD/clunk_bench NEW/clunk_bench [FILTER] [ROUNDS]
#
# FILTER is a Google Benchmark regex (default: the paper scene, cold and warm); ROUNDS (default 5) runs of
# each, alternating. Prints, per benchmark, the median real time of each build and new/old.
# To build the old code: git worktree add /tmp/clunk-old <rev> && cmake -S /tmp/clunk-old -B /tmp/clunk-old/build
# -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/clunk-old/build --target clunk_bench
set -euo pipefail
old=$1
new=$2
filter=${3:-PaperScene}
rounds=${4:-5}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  "$old" --benchmark_filter="$filter" --benchmark_format=json --benchmark_min_time=0.5 > "$tmp/old$r.json"
  "$new" --benchmark_filter="$filter" --benchmark_format=json --benchmark_min_time=0.5 > "$tmp/new$r.json"
done
python3 - "$tmp" "$rounds" <<'EOF'
import json, statistics, sys
d, rounds = sys.argv[1], int(sys.argv[2])
def times(kind):
    out = {}
    for r in range(1, rounds + 1):
        for b in json.load(open(f"{d}/{kind}{r}.json"))["benchmarks"]:
            out.setdefault(b["name"], []).append(b["real_time"])
    return out
old, new = times("old"), times("new")
print(f"{'benchmark':32s} {'old':>10s} {'new':>10s} {'new/old':>8s}   (median of {rounds}, real time, unit as reported)")
for name in old:
    o, n = statistics.median(old[name]), statistics.median(new[name])
    print(f"{name:32s} {o:10.4g} {n:10.4g} {n / o:8.3f}")
EOF
