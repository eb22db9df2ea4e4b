#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds examples/ against it with find_package(clunk) and runs
# the example: the embedded paper scene must give 94 events.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
inc=$tmp/prefix/include
test -f "$inc/clunk/clunk.hpp"
# The installed headers are the public API: no internal header (the *_internal.hpp overloads that take the
# event locator, the locator itself, the TOML-level parser and its guard, the library's own helpers) ...
internal=$(cd "$inc" && find clunk -name '*_internal.hpp' -o -name event_locator.hpp -o -name scene_toml.hpp \
           -o -name toml_guard.hpp -o -name brent.hpp -o -name workers.hpp -o -name json_text.hpp \
           -o -name number_text.hpp -o -name read_file.hpp -o -name lapack.hpp -o -name visit_depth_observer.hpp -o -name torque_file.hpp)
[[ -z $internal ]] || { echo "internal headers installed:"; echo "$internal"; exit 1; }
test -f "$inc/clunk/solver/segment_observer.hpp"  # the observer interface is public
# ... and every installed header is clunk.hpp or one that it includes (directly or not): the preprocessor's
# list of the headers it reads under the prefix (-MG: Eigen's need not be found).
reached=$(cd "$inc" && ${CXX:-c++} -std=c++20 -I. -MM -MG -x c++ clunk/clunk.hpp | tr ' \\' '\n\n' \
          | grep '^clunk/.*\.hpp$' | sort -u)
installed=$(cd "$inc" && find clunk -name '*.hpp' | sort)
unreached=$(comm -13 <(echo "$reached") <(echo "$installed"))
[[ -z $unreached ]] || { echo "installed but not in clunk.hpp:"; echo "$unreached"; exit 1; }
cmake -S "$src/examples" -B "$tmp/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" \
  || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/build" > "$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; exit 1; }
out=$("$tmp/build/paper_events")
echo "$out"
[[ $out == *": 94 events in 0 <= t <= 0.5 s" ]] || { echo "expected 94 events"; exit 1; }
