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

# Optional: SUNDIALS CVODE as an independent speed reference on the map (cvode_map.cpp). Built only when
# SUNDIALS' CMake package (Debian: libsundials-dev) provides CVODE and the serial/dense pieces it needs.
find_package(SUNDIALS CONFIG QUIET COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense)
if(SUNDIALS_FOUND AND TARGET SUNDIALS::cvode)
  add_executable(clunk_cvode_map cvode_map.cpp)
  target_link_libraries(clunk_cvode_map PRIVATE clunk::clunk SUNDIALS::cvode SUNDIALS::nvecserial
                        SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
  clunk_warnings(clunk_cvode_map)
  message(STATUS "SUNDIALS ${SUNDIALS_VERSION}: building clunk_cvode_map")
else()
  message(STATUS "SUNDIALS CVODE not found: clunk_cvode_map is not built")
endif()
