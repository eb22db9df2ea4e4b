find_package(benchmark REQUIRED)
add_executable(clunk_bench bench_simulate.cpp)
target_link_libraries(clunk_bench PRIVATE clunk::clunk benchmark::benchmark)
clunk_warnings(clunk_bench)

add_executable(clunk_work_precision work_precision.cpp)
target_link_libraries(clunk_work_precision PRIVATE clunk::clunk)
clunk_warnings(clunk_work_precision)

add_executable(clunk_decompose_time decompose_time.cpp)
target_link_libraries(clunk_decompose_time PRIVATE clunk::clunk)
clunk_warnings(clunk_decompose_time)
