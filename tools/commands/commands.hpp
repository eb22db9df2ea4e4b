// The clunk subcommands. Each registers its options on the CLI11 app and runs after parsing.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>

#include "clunk/scene/scene.hpp"

namespace clunk::cli {

/// A parsed subcommand and the function that runs it (returns the exit code).
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

Command register_modes(CLI::App& app);
Command register_simulate(CLI::App& app);
Command register_map(CLI::App& app);
Command register_converge(CLI::App& app);
Command register_stability(CLI::App& app);
Command register_controlled(CLI::App& app);
Command register_phase(CLI::App& app);
Command register_signal(CLI::App& app);
Command register_paper(CLI::App& app);
Command register_sweep(CLI::App& app);
Command register_study(CLI::App& app);
Command register_report(CLI::App& app);

/// The scene at `path`, or the embedded paper scene when `path` is empty.
Scene load_scene_or_default(const std::string& path);

/// `scene` with the ramp's Tm and dTm set from --tm/--dtm where given. Throws InputError naming the flags if
/// the excitation is not a ramp or the static initial state of that torque cannot resolve the clearances.
Scene with_ramp_flags(const Scene& scene, std::optional<double> Tm_N_m, std::optional<double> dTm_N_m);

/// The clearance element named on the command line, else the scene's [metrics] element, else the first
/// clearance element. Throws InputError naming the option.
int clearance_element(const Scene& scene, const std::string& name);

}  // namespace clunk::cli
