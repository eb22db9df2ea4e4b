# The clunk library. Layers (doc/design.md, "Layering"), each including only those before it:
# util <- model <- scene; model <- solution <- solver <- metrics; scene, solver <- simulation.hpp <- maps, studies.
file(READ ${PROJECT_SOURCE_DIR}/doc/scenes/paper.toml PAPER_TOML)
file(READ ${PROJECT_SOURCE_DIR}/doc/scenes/two-clearances.toml TWO_CLEARANCES_TOML)
configure_file(clunk/scene/paper_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/paper_scene.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/doc/scenes/paper.toml
             ${PROJECT_SOURCE_DIR}/doc/scenes/two-clearances.toml)

# The git commit of the source tree, for the provenance of every output (clunk/version.hpp). Configure-time,
# and the build re-configures when HEAD moves (its reflog changes on every commit and checkout).
set(CLUNK_GIT_COMMIT "unknown (not a git checkout)")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=40
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _describe RESULT_VARIABLE _describe_rc
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --absolute-git-dir
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _git_dir RESULT_VARIABLE _git_dir_rc
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_describe_rc EQUAL 0 AND NOT _describe STREQUAL "")
    set(CLUNK_GIT_COMMIT "${_describe}")
  endif()
  if(_git_dir_rc EQUAL 0 AND EXISTS "${_git_dir}/logs/HEAD")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_git_dir}/HEAD" "${_git_dir}/logs/HEAD")
  endif()
endif()
configure_file(clunk/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

add_library(clunk
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  clunk/util/sha256.cpp
  clunk/util/brent.cpp
  clunk/util/json_text.cpp
  clunk/model/model.cpp
  clunk/model/excitation.cpp
  clunk/model/state_space.cpp
  clunk/model/modal.cpp
  clunk/model/initial_state.cpp
  clunk/scene/scene.cpp
  clunk/scene/toml_guard.cpp
  clunk/scene/parameters.cpp
  clunk/scene/scene_writer.cpp
  clunk/scene/torque_file.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/paper_scene.cpp
  clunk/model/lapack.cpp
  clunk/model/spectral_propagator.cpp
  clunk/solver/event_locator.cpp
  clunk/solver/simulate.cpp
  clunk/solver/visit_depth_observer.cpp
  clunk/solver/bdf.cpp
  clunk/solution/solution.cpp
  clunk/solution/compare.cpp
  clunk/metrics/signals.cpp
  clunk/metrics/nvh.cpp
  clunk/metrics/impacts.cpp
  clunk/metrics/impulse_metrics.cpp
  clunk/metrics/sampled_signal.cpp
  clunk/maps/excitation_map.cpp
  clunk/sweeps/design.cpp
  clunk/sweeps/sweep.cpp
  clunk/sweeps/table.cpp
  clunk/sweeps/hdf5_table.cpp
  clunk/studies/convergence.cpp
  clunk/studies/stability.cpp
  clunk/studies/controlled_impact.cpp
  clunk/studies/zero_crossing.cpp
  clunk/studies/clearance_location.cpp
  clunk/studies/friction.cpp
  clunk/simulation.cpp
  clunk/analysis.cpp
)
add_library(clunk::clunk ALIAS clunk)
include(GNUInstallDirs)
target_include_directories(clunk PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(clunk PUBLIC cxx_std_20)
find_package(Threads REQUIRED)
# GSL and toml++ are private: no installed header includes them (the event locator, which holds a GSL solver,
# and the TOML-level parser are internal and not installed).
target_link_libraries(clunk PUBLIC Eigen3::Eigen Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
# toml++ header-only: its parser is compiled into scene.cpp, the one file that includes it, so no process
# loads libtomlplusplus.so at start-up.
get_target_property(_toml_include tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(clunk SYSTEM PRIVATE ${_toml_include})
set_target_properties(clunk PROPERTIES EXPORT_NAME clunk)

# install(EXPORT): find_package(clunk) gives clunk::clunk (examples/ is a consumer, built by the test suite).
include(CMakePackageConfigHelpers)
install(TARGETS clunk EXPORT clunkTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The installed headers are the public API: clunk.hpp and what it includes (tests/install_test.sh checks
# both ways). Not installed: the *_internal.hpp headers (the metrics' overloads that take the event
# locator), the event locator (GSL), the TOML-level parser and its pre-parse guard (toml++), and the
# helpers that only the library and its own front ends use (util/: Brent, the worker pool, number and JSON
# text, whole-file reading; model/lapack.hpp: the OpenBLAS loader behind SpectralPropagator; scene/torque_file.hpp:
# the reader of a measured trace behind the scene parser).
install(DIRECTORY clunk DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp"
        PATTERN "*_internal.hpp" EXCLUDE
        PATTERN "event_locator.hpp" EXCLUDE PATTERN "scene_toml.hpp" EXCLUDE PATTERN "toml_guard.hpp" EXCLUDE
        PATTERN "brent.hpp" EXCLUDE PATTERN "workers.hpp" EXCLUDE PATTERN "json_text.hpp" EXCLUDE
        PATTERN "number_text.hpp" EXCLUDE PATTERN "read_file.hpp" EXCLUDE PATTERN "lapack.hpp" EXCLUDE
        PATTERN "visit_depth_observer.hpp" EXCLUDE PATTERN "torque_file.hpp" EXCLUDE)
install(EXPORT clunkTargets NAMESPACE clunk:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clunk)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/clunkConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/clunkConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clunk)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/clunkConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/clunkConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/clunkConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clunk)
clunk_warnings(clunk)
# Complex products and quotients by Fortran rules (GCC): no rescue of a NaN + i NaN result after each one
# (C99 Annex G's recovery of infinities), quotients still range-reduced. Finite values give the same
# results (the map and the example scenes bit for bit); the solver refuses non-finite values anyway.
# 4.7 % of the map's instructions. Clang 14 has no such option and keeps the default.
target_compile_options(clunk PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fcx-fortran-rules>)
# Executables link a dependency's static archives where Debian ships them, shared objects (the Python
# module) its shared libraries. Every process pays for each shared library it loads (the loader's symbol
# lookups and relocations, and page faults at some 8 us each on this project's virtual machine; see
# doc/design.md, "The command line's start-up").
# clunk_by_consumer(NAME SHARED_LIBS STATIC_LIBS): the INTERFACE target NAME gives executables STATIC_LIBS
# and every other consumer SHARED_LIBS, chosen by the consumer's type; both are in the export set.
function(clunk_by_consumer name shared_libs static_libs)
  add_library(${name}_shared INTERFACE)
  target_link_libraries(${name}_shared INTERFACE ${shared_libs})
  add_library(${name}_static INTERFACE)
  target_link_libraries(${name}_static INTERFACE ${static_libs})
  add_library(${name} INTERFACE)
  target_link_libraries(${name} INTERFACE
                        $<IF:$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>,$<TARGET_NAME:${name}_static>,$<TARGET_NAME:${name}_shared>>)
  install(TARGETS ${name} ${name}_shared ${name}_static EXPORT clunkTargets)
endfunction()

# GSL: libgsl.a and libgslcblas.a (libgsl-dev) for executables.
string(REGEX REPLACE "\\.so$" ".a" _gsl_archive "${GSL_LIBRARY}")
string(REGEX REPLACE "\\.so$" ".a" _gslcblas_archive "${GSL_CBLAS_LIBRARY}")
if(GSL_LIBRARY MATCHES "\\.so$" AND EXISTS "${_gsl_archive}" AND EXISTS "${_gslcblas_archive}")
  clunk_by_consumer(clunk_gsl GSL::gsl "${_gsl_archive};${_gslcblas_archive};m")
  message(STATUS "GSL: executables link ${_gsl_archive}")
else()
  clunk_by_consumer(clunk_gsl GSL::gsl GSL::gsl)
endif()
target_link_libraries(clunk PRIVATE clunk_gsl)

# HDF5 (C API) for sweep tables, when installed (Debian: libhdf5-dev).
enable_language(C)  # FindHDF5 test-compiles a C file
find_package(HDF5 COMPONENTS C)
if(HDF5_FOUND)
  target_compile_definitions(clunk PRIVATE CLUNK_HAVE_HDF5 ${HDF5_DEFINITIONS})
  target_include_directories(clunk SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  # Debian's shared libhdf5 pulls in some 30 other libraries (curl, krb5, gnutls: its S3 driver), about
  # 13 ms of every process's start-up, while the archive's objects that clunk uses need only libsz and libz.
  # The archive is not position-independent, so shared objects (the Python module) link the shared library.
  string(REGEX REPLACE "\\.so$" ".a" _hdf5_archive "${HDF5_C_LIBRARY_hdf5}")
  if(HDF5_C_LIBRARY_hdf5 MATCHES "\\.so$" AND EXISTS "${_hdf5_archive}")
    # Its codecs' archives too when all three exist (libsz's needs libaec's, which libsz.so loads itself).
    get_filename_component(_libdir "${HDF5_C_LIBRARY_sz}" DIRECTORY)
    set(_codecs)
    foreach(_lib ${HDF5_C_LIBRARY_sz} ${_libdir}/libaec.so ${HDF5_C_LIBRARY_z})
      string(REGEX REPLACE "\\.so$" ".a" _archive "${_lib}")
      if(_lib MATCHES "\\.so$" AND EXISTS "${_archive}")
        list(APPEND _codecs "${_archive}")
      endif()
    endforeach()
    list(LENGTH _codecs _n)
    if(NOT _n EQUAL 3)
      set(_codecs "${HDF5_C_LIBRARY_sz};${HDF5_C_LIBRARY_z}")
    endif()
    set(_hdf5_archives "${_hdf5_archive};${_codecs}")
    clunk_by_consumer(clunk_hdf5 "${HDF5_LIBRARIES}" "${_hdf5_archives};${CMAKE_DL_LIBS};m")
    message(STATUS "HDF5: executables link ${_hdf5_archives}")
  else()
    clunk_by_consumer(clunk_hdf5 "${HDF5_LIBRARIES}" "${HDF5_LIBRARIES}")
  endif()
  target_link_libraries(clunk PRIVATE clunk_hdf5)
else()
  message(STATUS "HDF5 not found: clunk sweep writes CSV and JSON lines only")
endif()
# OpenBLAS's LAPACK (Debian: libopenblas0-pthread) for the eigensolutions of large models, loaded with dlopen
# at first use (clunk/model/lapack.hpp): only its path is needed here. Without it, Eigen's EigenSolver.
find_library(CLUNK_OPENBLAS NAMES libopenblas.so.0
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-pthread NO_DEFAULT_PATH)
if(CLUNK_OPENBLAS)
  set_source_files_properties(clunk/model/lapack.cpp PROPERTIES COMPILE_DEFINITIONS "CLUNK_OPENBLAS_PATH=\"${CLUNK_OPENBLAS}\"")
  message(STATUS "OpenBLAS for large models: ${CLUNK_OPENBLAS}")
else()
  message(STATUS "OpenBLAS (pthread) not found: large models use Eigen's EigenSolver")
endif()
target_link_libraries(clunk PRIVATE ${CMAKE_DL_LIBS})
