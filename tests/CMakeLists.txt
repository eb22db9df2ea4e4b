find_package(doctest REQUIRED)
include(${doctest_DIR}/doctest.cmake)

add_executable(clunk_tests
  main.cpp
)
target_link_libraries(clunk_tests PRIVATE clunk::clunk doctest::doctest)
clunk_warnings(clunk_tests)
doctest_discover_tests(clunk_tests)
