add_executable(clunk_cli clunk.cpp cli_checks.cpp common_options.cpp commands.cpp map_command.cpp map_output.cpp paper_command.cpp study_commands.cpp signal_command.cpp studies_output.cpp output.cpp output_dir.cpp progress.cpp provenance.cpp report.cpp report_command.cpp safe_file.cpp svg_plot.cpp sweep_command.cpp open_questions_output.cpp open_questions_report.cpp study_open_questions.cpp friction_output.cpp)
set_target_properties(clunk_cli PROPERTIES OUTPUT_NAME clunk)
target_link_libraries(clunk_cli PRIVATE clunk::clunk CLI11::CLI11 nlohmann_json::nlohmann_json)
clunk_warnings(clunk_cli)
