#!/usr/bin/env bash
# Every test, as CI runs it: the Release build and suite (g++), the ASan/UBSan build and suite (clang++-14;
# the same build holds the fuzzers), then each fuzzer for a short budget (scripts/fuzz.sh, default 60 s each,
# CLUNK_FUZZ_SECONDS to change). Stops at the first failure; prints the time of each stage. doc/testing.md.
# scripts/test.sh --fast: the edit-test loop only (a Release build without benchmarks or Python in
# build-fast/, the doctest suite and the CLI smoke test: ctest label "fast"). CI runs the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--fast" ]; then
  cmake -S . -B build-fast -DCMAKE_BUILD_TYPE=Release -DCLUNK_WERROR=ON -DBUILD_BENCHMARKS=OFF -DBUILD_PYTHON=OFF
  cmake --build build-fast -j2 --target clunk_cli clunk_tests
  exec ctest --test-dir build-fast -L fast -j2 --output-on-failure
elif [ $# -gt 0 ]; then
  echo "usage: scripts/test.sh [--fast]" >&2
  exit 2
fi
. scripts/asan-build.sh
timed() {  # timed LABEL command...
  local start=$SECONDS
  "${@:2}"
  echo "-- $1: $((SECONDS - start)) s"
}
release_build() { cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCLUNK_WERROR=ON && cmake --build build -j2; }
asan_build() { asan_configure && cmake --build build-asan -j2; }
timed "release build" release_build
timed "release tests" ctest --test-dir build --output-on-failure
timed "asan build" asan_build
timed "asan tests" ctest --test-dir build-asan --output-on-failure
bash scripts/fuzz.sh "${CLUNK_FUZZ_SECONDS:-60}"  # last: its closing line is the "N passed, N failed" summary
