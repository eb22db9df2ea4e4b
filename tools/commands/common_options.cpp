#include "commands/common_options.hpp"

#include <utility>

#include "clunk/scene/parameters.hpp"
#include "commands/cli_checks.hpp"
#include "commands/commands.hpp"

namespace clunk::cli {

void add_scene_options(CLI::App& sub, SceneArgs& a) {
  sub.add_option("--scene", a.file, "Scene file (TOML); default: the embedded paper scene")->check(CLI::ExistingFile);
  sub.add_option("--set", a.set,
                 "Set a scene parameter, PATH=VALUE (repeatable), e.g. element.k23.clearance=0.002 (paths: "
                 "doc/scene-format.md)")
      ->allow_extra_args(false);
}

Scene open_scene(const SceneArgs& a, InitialCheck check) {
  Scene sc = a.file.empty() ? paper_scene() : load_scene(a.file, check);
  if (a.set.empty()) return sc;
  std::vector<ParameterAssignment> assignments;
  for (const std::string& text : a.set) assignments.push_back(parse_assignment(text, "--set"));
  return with_parameters(sc, assignments, check);
}

void add_cap_options(CLI::App& sub, CapArgs& a) {
  sub.add_option("--max-scan-intervals", a.max_scan_intervals,
                 "Work cap of each exact run: scan intervals (integer > 0, default 20000000); the run's analyses scan within "
                 "what it leaves (exit 3 when reached)")
      ->check(positive_integer());
  sub.add_option("--max-decomposition-bytes", a.max_decomposition_bytes,
                 "Bound of the exact solver's cache of decompositions, and of one modal analysis (bytes, integer > 0, "
                 "default 268435456 = 256 MiB; exit 3 if one alone exceeds it)")
      ->check(positive_integer());
}

SimulationOptions with_caps(SimulationOptions o, const CapArgs& a) {
  if (a.max_scan_intervals) o.max_scan_intervals = *a.max_scan_intervals;
  if (a.max_decomposition_bytes) o.max_decomposition_bytes = *a.max_decomposition_bytes;
  return o;
}

void add_json_flag(CLI::App& sub, bool& json, const std::string& help) { sub.add_flag("--json", json, help); }

CLI::Option* add_out_option(CLI::App& sub, std::string& out, const std::string& help) {
  return sub.add_option("--out", out, help)->check(output_path());
}

void add_force_flag(CLI::App& sub, bool& force, const std::string& help) { sub.add_flag("--force", force, help); }

}  // namespace clunk::cli
