// The options that every command shares, registered and read in one place: --scene and --set (the scene a
// command runs on), --json, --out and --force.
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "clunk/scene/scene.hpp"
#include "clunk/solver/simulate.hpp"

namespace clunk::cli {

/// --scene FILE and --set PATH=VALUE (repeatable).
struct SceneArgs {
  std::string file;               ///< empty: the embedded paper scene
  std::vector<std::string> set;   ///< PATH=VALUE assignments, in order
};

/// Registers --scene (an existing file) and --set on `sub`.
void add_scene_options(CLI::App& sub, SceneArgs& args);

/// The scene the options name: the file (or the embedded paper scene) with every --set applied at once
/// (clunk::with_parameters). InputError for a malformed assignment (source --set), an unknown path (the
/// reason lists the valid paths) or a value the scene file would refuse (clunk exits with 2). `check`:
/// whether the initial state is resolved now (clunk::InitialCheck).
Scene open_scene(const SceneArgs& args, InitialCheck check = InitialCheck::resolve);

/// --max-scan-intervals and --max-decomposition-bytes: the exact solver's work cap and decomposition cap
/// (SimulationOptions) for every run a command makes; the analyses of each run (metrics, studies) scan within
/// what it left of the work cap.
struct CapArgs {
  std::optional<std::size_t> max_scan_intervals, max_decomposition_bytes;
};
void add_cap_options(CLI::App& sub, CapArgs& args);
/// `o` with the caps that were given.
SimulationOptions with_caps(SimulationOptions o, const CapArgs& args);

/// --json: print the result as JSON.
void add_json_flag(CLI::App& sub, bool& json, const std::string& help = "Print JSON");
/// --out DIR (or FILE): where the command writes its files.
CLI::Option* add_out_option(CLI::App& sub, std::string& out, const std::string& help);
/// --force: replace existing output.
void add_force_flag(CLI::App& sub, bool& force, const std::string& help = "Replace existing output files");

}  // namespace clunk::cli
