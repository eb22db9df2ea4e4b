find_package(doctest REQUIRED)
include(${doctest_DIR}/doctest.cmake)

add_executable(clunk_tests
  main.cpp
  test_modal.cpp
  test_propagator.cpp
  test_crossings.cpp
  test_free_free.cpp
  test_steady_state.cpp
  test_paper_scene.cpp
  test_scene.cpp
  test_parameters.cpp
  test_scene_text.cpp
  test_sweep.cpp
  test_metrics.cpp
  test_nvh.cpp
  test_observer.cpp
  test_bdf.cpp
  test_stability.cpp
  test_studies.cpp
  test_robustness.cpp
  test_api.cpp
  test_open_questions.cpp
  test_drivelines.cpp
  test_friction.cpp
  test_friction_bdf.cpp
  test_event_rules.cpp
  test_provenance.cpp
  test_output.cpp
  test_sampled_torques.cpp
  test_figure_check.cpp
  test_large_models.cpp
  test_workers.cpp
  test_torque_file.cpp
)
target_link_libraries(clunk_tests PRIVATE clunk::clunk clunk_cli_core clunk_gsl doctest::doctest nlohmann_json::nlohmann_json)  # GSL (clunk_gsl: lib/CMakeLists.txt): the tests of the private event locator; clunk_cli_core: the command line's writers (test_output)
clunk_warnings(clunk_tests)
target_compile_definitions(clunk_tests PRIVATE CLUNK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doctest_discover_tests(clunk_tests PROPERTIES LABELS "fast;unit")

# One `clunk paper` run read by the three suites that check its report (tests/paper_fixture.sh).
add_test(NAME paper_output COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paper_fixture.sh $<TARGET_FILE:clunk_cli> ${CMAKE_CURRENT_BINARY_DIR}/paper_output)
set_tests_properties(paper_output PROPERTIES FIXTURES_SETUP paper_output LABELS "fast;cli")
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:clunk_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli PROPERTIES LABELS "fast;cli")  # the CLI smoke test of scripts/test.sh --fast
add_test(NAME cli_outputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_outputs_test.sh $<TARGET_FILE:clunk_cli> ${PROJECT_SOURCE_DIR})
add_test(NAME report_render COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_render_test.sh $<TARGET_FILE:clunk_cli> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep_test.sh $<TARGET_FILE:clunk_cli>)
add_test(NAME cli_study COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_study_test.sh $<TARGET_FILE:clunk_cli>)
add_test(NAME cli_torque_file COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_torque_file_test.sh $<TARGET_FILE:clunk_cli> ${PROJECT_SOURCE_DIR})
# Would run for hours without the caps it tests: the timeout turns a regression into a failure.
add_test(NAME cli_bounds COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bounds_test.sh $<TARGET_FILE:clunk_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_bounds PROPERTIES TIMEOUT 300)
add_test(NAME cli_driveline COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_driveline_test.sh $<TARGET_FILE:clunk_cli> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_io COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_io_test.sh $<TARGET_FILE:clunk_cli>)
set_tests_properties(cli cli_outputs report_render PROPERTIES FIXTURES_REQUIRED paper_output
                     ENVIRONMENT CLUNK_TEST_PAPER_DIR=${CMAKE_CURRENT_BINARY_DIR}/paper_output)

# The installed package and an outside consumer (examples/) built against it. Release builds only: a
# sanitizer-instrumented static library links only into a consumer built with the same sanitizer flags,
# which an outside project does not have.
if(NOT CLUNK_SANITIZE)
  add_test(NAME install_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)
endif()
