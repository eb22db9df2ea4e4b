# The command line's code as a library (all but main), so that the tests can call its writers directly
# (tests/test_output.cpp); the clunk executable is main on top of it.
# Rooms, each including only those before it: io/ (files written safely, the output directory, progress on
# the terminal) <- output/ (the writers: solutions, maps, studies, provenance) <- report/ (report.md and
# report.html) <- commands/ (the subcommands and their shared options) <- clunk.cpp (main).
add_library(clunk_cli_core STATIC
  io/safe_file.cpp io/output_dir.cpp io/figure_check.cpp io/progress.cpp
  output/output.cpp output/provenance.cpp output/map_output.cpp output/studies_output.cpp
  output/open_questions_output.cpp output/friction_output.cpp
  report/report.cpp report/svg_plot.cpp report/open_questions_report.cpp
  commands/cli_checks.cpp commands/common_options.cpp commands/commands.cpp commands/map_command.cpp
  commands/paper_command.cpp commands/study_commands.cpp commands/signal_command.cpp commands/report_command.cpp
  commands/sweep_command.cpp commands/study_open_questions.cpp)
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
