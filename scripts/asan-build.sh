# Sourced by scripts/test.sh and scripts/fuzz.sh: the one configuration of build-asan. clang++-14 with
# AddressSanitizer + UndefinedBehaviorSanitizer (-fno-sanitize-recover=all) on every target, the libFuzzer
# targets of fuzz/ included, -O1 without NDEBUG so that assert()s (toml++, Eigen) stay live. The Python module
# (which would need the ASan runtime preloaded into python3) and the benchmarks are left to the Release build.
asan_configure() {
  cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" \
        -DCLUNK_FUZZ=ON -DCLUNK_WERROR=ON -DBUILD_PYTHON=OFF -DBUILD_BENCHMARKS=OFF
}
# Symbolized reports; leaks are findings too.
export ASAN_SYMBOLIZER_PATH=${ASAN_SYMBOLIZER_PATH:-/usr/lib/llvm-14/bin/llvm-symbolizer}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
