# libFuzzer targets (CLUNK_FUZZ=ON, clang only): the scene parser and validator, the sampled-signal CSV
# reader, a short capped simulation, the sweep designs (CSV of cases, grid and sample specs) and the sweep
# tables' and resume journal's readers (merge, resume). The library is built with -fsanitize=fuzzer-no-link and the sanitizers
# (see the top-level CMakeLists.txt); scripts/fuzz.sh builds and runs them, doc/testing.md explains them.
foreach(target scene signal simulate design sweep_table)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE clunk::clunk)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  clunk_warnings(fuzz_${target})
endforeach()
