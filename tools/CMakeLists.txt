# The command line's code as a library (all but main), so that the tests can call its writers directly
# (tests/test_output.cpp); the clunk executable is main on top of it.
add_library(clunk_cli_core STATIC cli_checks.cpp common_options.cpp commands.cpp map_command.cpp map_output.cpp paper_command.cpp study_commands.cpp signal_command.cpp studies_output.cpp output.cpp output_dir.cpp figure_check.cpp progress.cpp provenance.cpp report.cpp report_command.cpp safe_file.cpp svg_plot.cpp sweep_command.cpp open_questions_output.cpp open_questions_report.cpp study_open_questions.cpp friction_output.cpp)
target_include_directories(clunk_cli_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(clunk_cli_core PUBLIC clunk::clunk CLI11::CLI11 nlohmann_json::nlohmann_json)
clunk_warnings(clunk_cli_core)

add_executable(clunk_cli clunk.cpp)
set_target_properties(clunk_cli PROPERTIES OUTPUT_NAME clunk)
target_link_libraries(clunk_cli PRIVATE clunk_cli_core)
clunk_warnings(clunk_cli)
# The CLI's start-up (a short command's cost is mostly loading): libstdc++ and libgcc linked in (each shared library costs the loader
# symbol lookups and page faults), and relative relocations packed (DT_RELR: fewer pages written at load).
# Not under the sanitizers, whose runtimes interpose the C++ allocation functions.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT CLUNK_SANITIZE)
  target_link_options(clunk_cli PRIVATE -static-libstdc++ -static-libgcc)
endif()
include(CheckLinkerFlag)
check_linker_flag(CXX "-Wl,-z,pack-relative-relocs" CLUNK_LINKER_HAS_RELR)
if(CLUNK_LINKER_HAS_RELR)
  target_link_options(clunk_cli PRIVATE "-Wl,-z,pack-relative-relocs")
endif()
