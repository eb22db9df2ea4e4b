#include "output/provenance.hpp"

#include <sstream>

#include "clunk/scene/scene_writer.hpp"
#include "output/markdown_text.hpp"
#include "clunk/sweeps/sweep.hpp"
#include "clunk/util/sha256.hpp"
#include "clunk/version.hpp"

namespace clunk::cli {
namespace {

// Written once by main before any command runs, read-only afterwards.
std::vector<std::string>& stored_command_line() {
  static std::vector<std::string> argv;
  return argv;
}

nlohmann::json base(const nlohmann::json& solver) {
  return {{"clunk_version", std::string(version())}, {"git_commit", std::string(git_commit())},
          {"command_line", command_line()}, {"solver", solver}};
}

}  // namespace

void set_command_line(int argc, const char* const* argv) {
  stored_command_line().assign(argv, argv + argc);
}
const std::vector<std::string>& command_line() { return stored_command_line(); }

nlohmann::json solver_settings_json(const SimulationOptions& o) {
  return {{"solver", "exact"},
          {"t_begin_s", o.t_begin_s},
          {"t_end_s", o.t_end_s},
          {"event_time_tol_s", o.event_time_tol_s},
          {"scan_step_s", o.scan_step_s},
          {"max_events", o.max_events},
          {"max_events_per_instant", o.max_events_per_instant},
          {"max_scan_intervals", o.max_scan_intervals}};
}

nlohmann::json bdf_settings_json(const BdfOptions& o) {
  return {{"solver", "bdf"},
          {"events", o.events == BdfEvents::located ? "located" : "step-over"},
          {"rtol", o.rtol},
          {"atol", o.atol_value()},
          {"hmax_s", o.hmax_s},
          {"max_steps", o.max_steps},
          {"max_stored_bytes", o.max_stored_bytes}};
}

nlohmann::json provenance_json(const Scene& scene, const nlohmann::json& solver) {
  nlohmann::json j = base(solver);
  const std::string text = scene_to_toml(scene);
  j["scene_source"] = scene.source;
  j["scene_sha256"] = sha256_hex(text);
  j["scene_toml"] = text;
  return j;
}

nlohmann::json provenance_json(const nlohmann::json& solver) { return base(solver); }

std::string provenance_comment_lines(const nlohmann::json& p) { return provenance_comment_text(p.dump()); }

std::vector<std::pair<std::string, std::string>> provenance_attributes(const nlohmann::json& p) {
  return provenance_attribute_pairs(p.dump());
}

std::string provenance_markdown(const nlohmann::json& p) {
  std::ostringstream o;
  o << "## Provenance\n\n| | |\n|---|---|\n| clunk version | " << p.at("clunk_version").get<std::string>() << " |\n"
    << "| git commit | `" << p.at("git_commit").get<std::string>() << "` |\n";
  std::string cmd;
  for (const auto& a : p.at("command_line")) {
    if (!cmd.empty()) cmd += ' ';
    cmd += a.get<std::string>();
  }
  o << "| command line | `" << md_code(cmd) << "` |\n";
  if (p.contains("scene_source")) o << "| scene source | `" << md_code(p.at("scene_source").get<std::string>()) << "` |\n";
  if (p.contains("scene_sha256")) o << "| scene SHA-256 | `" << p.at("scene_sha256").get<std::string>() << "` |\n";
  o << "| solver | `" << p.at("solver").dump() << "` |\n\n";
  if (p.contains("scene_toml"))
    o << "The effective scene (its SHA-256 is of exactly this text):\n\n```toml\n" << p.at("scene_toml").get<std::string>() << "```\n";
  return o.str();
}

}  // namespace clunk::cli
