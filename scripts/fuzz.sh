#!/usr/bin/env bash
# Builds the libFuzzer targets (build-asan, see scripts/asan-build.sh) and runs each for SECONDS (default 60)
# from the seeds in fuzz/corpus/ and doc/scenes/. Fails on any finding: a crash, a sanitizer report, an
# exception other than InputError/NumericalError, an input slower than 5 s, more than 2 GB. Findings go to
# build-asan/fuzz-runs/TARGET/ (crash-*, timeout-*, oom-*, leak-*); doc/testing.md shows how to replay them.
# Usage: scripts/fuzz.sh [SECONDS]; CLUNK_FUZZ_TARGETS="scene signal" runs a subset.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
. scripts/asan-build.sh
asan_configure
cmake --build build-asan -j2 --target fuzz_scene fuzz_signal fuzz_simulate fuzz_design fuzz_sweep_table
passed=0 failed=0
for target in ${CLUNK_FUZZ_TARGETS:-scene signal simulate design sweep_table}; do
  run=build-asan/fuzz-runs/$target
  mkdir -p "$run/corpus"
  case $target in
    signal) seeds=(fuzz/corpus/signal) dict=() ;;
    design | sweep_table) seeds=(fuzz/corpus/$target) dict=() ;;
    *) seeds=(fuzz/corpus/scene doc/scenes) dict=(-dict=fuzz/scene.dict) ;;
  esac
  # The first directory collects the inputs the run finds interesting; the seeds are only read.
  # -seed=1: the same mutations from the same corpus; the path still differs between machines (coverage
  # depends on addresses and so on ASLR), so a finding's input is printed below.
  if build-asan/fuzz/fuzz_$target -seed=1 -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$run/" "${dict[@]}" "$run/corpus" "${seeds[@]}" >"$run/log" 2>&1; then
    passed=$((passed + 1))
    echo "ok   fuzz_$target: $(grep -o 'executed_units: [0-9]*' "$run/log" | grep -o '[0-9]*') inputs in $seconds s, no finding"
  else
    failed=$((failed + 1))
    tail -n 40 "$run/log"
    for finding in "$run"/crash-* "$run"/timeout-* "$run"/oom-* "$run"/leak-*; do
      if [ -e "$finding" ]; then
        echo "replay: build-asan/fuzz/fuzz_$target $finding"
        # The input itself, so that a finding on a CI machine (whose files are gone) can be replayed:
        # the coverage, and so the mutation path, is not the same on every machine (addresses differ).
        echo "input (base64; decode with base64 -d > finding): $(head -c 65536 "$finding" | base64 -w0)"
      fi
    done
    echo "FAIL fuzz_$target: finding in $run/ (log: $run/log)"
  fi
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
