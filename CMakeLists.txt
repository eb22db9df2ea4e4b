cmake_minimum_required(VERSION 3.25)
project(clunk VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Exact event-driven simulation of torsional systems with clearances")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_TESTING "Build the doctest suite" ON)
option(BUILD_BENCHMARKS "Build the benchmarks" ON)
option(CLUNK_WERROR "Treat warnings as errors" OFF)
option(CLUNK_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CLUNK_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; implies CLUNK_SANITIZE)" OFF)
option(BUILD_PYTHON "Build the Python module clunk (pybind11; python/)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

set(CLUNK_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(CLUNK_WERROR)
  list(APPEND CLUNK_WARNINGS -Werror)
endif()

# One-line helper: a target with the project's warnings.
function(clunk_warnings target)
  target_compile_options(${target} PRIVATE ${CLUNK_WARNINGS})
endfunction()

# Sanitizers for every target (doc/testing.md). -fno-sanitize-recover makes the first report fatal, so a
# test with undefined behaviour fails instead of printing and passing.
if(CLUNK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CLUNK_FUZZ=ON needs clang's libFuzzer, e.g. CXX=clang++-14 (package libclang-rt-14-dev)")
  endif()
  set(CLUNK_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage feedback in the library too
endif()
if(CLUNK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(lib)
add_subdirectory(tools)

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(CLUNK_FUZZ)
  add_subdirectory(fuzz)
endif()
