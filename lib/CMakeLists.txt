# The clunk library: scene -> model and excitation -> solver -> solution (-> metrics, maps, reports).
file(READ ${PROJECT_SOURCE_DIR}/doc/scenes/paper.toml PAPER_TOML)
configure_file(clunk/scene/paper_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/paper_scene.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/doc/scenes/paper.toml)

add_library(clunk
  clunk/model/model.cpp
  clunk/model/excitation.cpp
  clunk/model/state_space.cpp
  clunk/model/modal.cpp
  clunk/model/initial_state.cpp
  clunk/scene/scene.cpp
  clunk/scene/parameters.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/paper_scene.cpp
  clunk/solver/spectral_propagator.cpp
  clunk/solver/event_locator.cpp
  clunk/solver/simulate.cpp
  clunk/solver/bdf.cpp
  clunk/solution/solution.cpp
  clunk/solution/compare.cpp
  clunk/metrics/signals.cpp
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
)
add_library(clunk::clunk ALIAS clunk)
target_include_directories(clunk PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_compile_features(clunk PUBLIC cxx_std_20)
find_package(Threads REQUIRED)
target_link_libraries(clunk PUBLIC Eigen3::Eigen GSL::gsl Threads::Threads PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
clunk_warnings(clunk)
# HDF5 (C API) for sweep tables, when installed (Debian: libhdf5-dev).
enable_language(C)  # FindHDF5 test-compiles a C file
find_package(HDF5 COMPONENTS C)
if(HDF5_FOUND)
  target_compile_definitions(clunk PRIVATE CLUNK_HAVE_HDF5 ${HDF5_DEFINITIONS})
  target_include_directories(clunk SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(clunk PRIVATE ${HDF5_LIBRARIES})
else()
  message(STATUS "HDF5 not found: clunk sweep writes CSV and JSON lines only")
endif()
