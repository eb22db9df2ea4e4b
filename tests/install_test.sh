#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds examples/ against it with find_package(clunk) and runs
# the example: the embedded paper scene must give 94 events.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
test -f "$tmp/prefix/include/clunk/clunk.hpp"
test ! -e "$tmp/prefix/include/clunk/solver/event_locator.hpp"  # private
test ! -e "$tmp/prefix/include/clunk/solver/visit_depth_observer.hpp"  # private
test -f "$tmp/prefix/include/clunk/solver/segment_observer.hpp"
cmake -S "$src/examples" -B "$tmp/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" \
  || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/build" > "$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; exit 1; }
out=$("$tmp/build/paper_events")
echo "$out"
[[ $out == *": 94 events in 0 <= t <= 0.5 s" ]] || { echo "expected 94 events"; exit 1; }
