find_package(benchmark REQUIRED)
add_executable(clunk_bench bench_simulate.cpp)
target_link_libraries(clunk_bench PRIVATE clunk::clunk benchmark::benchmark)
clunk_warnings(clunk_bench)
