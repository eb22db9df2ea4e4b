// What produced an output (doc/outputs.md, "Provenance"): the clunk version and git commit of the build,
// the command line, the full effective scene as TOML (scene_to_toml, after --set and the like) with its
// SHA-256, and the solver settings. One JSON block, written as the `provenance` key of every JSON output,
// as `#` comment lines at the head of every CSV (pandas: comment="#"), and as a section of every report.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clunk/scene/scene.hpp"
#include "clunk/solver/bdf.hpp"
#include "clunk/solver/simulate.hpp"

namespace clunk::cli {

/// Records the process's command line once, before any command runs (main).
void set_command_line(int argc, const char* const* argv);
const std::vector<std::string>& command_line();

/// The exact solver's settings and the BDF's, as JSON objects with units in the keys.
nlohmann::json solver_settings_json(const SimulationOptions& options);
nlohmann::json bdf_settings_json(const BdfOptions& options);

/// The provenance block: clunk_version, git_commit, command_line (argv as an array), scene_source,
/// scene_sha256 (of scene_toml), scene_toml and solver (`solver`, as given).
nlohmann::json provenance_json(const Scene& scene, const nlohmann::json& solver);
/// The same without a scene (commands over built-in cases: `clunk stability` lists its scenes instead).
nlohmann::json provenance_json(const nlohmann::json& solver);

/// The block as CSV comment lines, each starting with "# ": "# clunk_version: 0.1.0", then git_commit,
/// command_line (a JSON array), scene_source (a JSON string), scene_sha256, solver (compact JSON), and the
/// scene text as lines "# scene_toml| LINE" (the text is the lines joined by '\n', each ended by one).
std::string provenance_comment_lines(const nlohmann::json& provenance);
/// The block as HDF5 root attributes (name, text): clunk_version, git_commit, scene_source, scene_sha256,
/// scene_toml as they are; command_line and solver as JSON text.
std::vector<std::pair<std::string, std::string>> provenance_attributes(const nlohmann::json& provenance);
/// The block as a Markdown section "## Provenance" (a table and the scene in a ```toml block).
std::string provenance_markdown(const nlohmann::json& provenance);

}  // namespace clunk::cli
