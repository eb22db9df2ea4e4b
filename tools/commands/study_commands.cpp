// clunk controlled (Table 5, Figs. 15-16) and clunk phase (Fig. 13: phase planes).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "clunk/errors.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/signals.hpp"
#include "clunk/simulation.hpp"
#include "clunk/studies/controlled_impact.hpp"
#include "clunk/util/json_text.hpp"
#include "commands/cli_checks.hpp"
#include "commands/commands.hpp"
#include "commands/common_options.hpp"
#include "output/output.hpp"
#include "io/output_dir.hpp"
#include "output/provenance.hpp"
#include "output/studies_output.hpp"

namespace clunk::cli {
namespace {


struct ControlledArgs {
  SceneArgs scene;
  std::string out, element, cases;
  bool json = false, force = false;
  double velocity = -1.0;
  const CLI::App* app = nullptr;  ///< for which flags were given
};

std::vector<ControlledCase> parse_cases(const std::string& text) {
  // "alpha:beta,alpha:beta,..."
  std::vector<ControlledCase> v;
  std::stringstream ss(text);
  std::string item;
  int k = 0;
  while (std::getline(ss, item, ',')) {
    ++k;
    const auto colon = item.find(':');
    if (colon == std::string::npos) throw InputError("--cases", "case " + std::to_string(k), "expected alpha:beta, got '" + item + "'");
    double alpha = 0.0, beta = 0.0;
    std::string why;
    if (!parse_number_text(item.substr(0, colon), alpha, why) || !parse_number_text(item.substr(colon + 1), beta, why))
      throw InputError("--cases", "case " + std::to_string(k), "'" + item + "' is not a pair of finite numbers");
    v.push_back({alpha, beta});
  }
  if (!text.empty() && text.back() == ',') throw InputError("--cases", "case " + std::to_string(k + 1), "is empty");
  if (v.empty()) throw InputError("--cases", "cases", "needs at least one alpha:beta pair");
  return v;
}

int run_controlled(const ControlledArgs& a) {
  needs_flag(*a.app, "--force", !a.out.empty(), "--out", "applies only with --out (it replaces existing output files)");
  const Scene sc = open_scene(a.scene);
  ControlledOptions o;
  o.element = clearance_element(sc, a.element);
  o.impact_velocity_rad_s = a.velocity;
  const auto cases = a.cases.empty() ? table5_cases() : parse_cases(a.cases);
  const auto rows = run_controlled_impacts(sc, cases, o);
  const double half = 0.5 * sc.model->element(o.element).clearance_rad;
  const bool paper = is_paper_table5(sc, cases, o);
  SimulationOptions so;  // what run_controlled_impacts runs each case with
  so.t_end_s = o.t_end_s;
  nlohmann::json solver = solver_settings_json(so);
  solver["element"] = sc.model->element(o.element).name;
  solver["impact_velocity_rad_s"] = o.impact_velocity_rad_s;
  const nlohmann::json prov = provenance_json(sc, solver);
  if (a.json) {
    std::cout << json_text(nlohmann::json{{"provenance", prov}, {"cases", controlled_json(rows, half)}}, 2) << '\n';
  } else {
    std::printf("%s", controlled_table(rows, half, paper).c_str());
  }
  if (!a.out.empty()) {
    OutputDir out(a.out, a.force);
    out.set_provenance(provenance_comment_lines(prov));
    add_controlled_figures(out, sc, rows, o, paper);
    out.commit();
  }
  return 0;
}

struct PhaseArgs {
  SceneArgs scene;
  std::string out, element;
  double t0 = 0.07, t1 = 0.14;
  std::optional<double> Tm, dTm;
  bool force = false;
};

int run_phase(const PhaseArgs& a) {
  Scene sc = with_ramp_flags(open_scene(a.scene), a.Tm, a.dTm);
  const int e = clearance_element(sc, a.element);
  if (!(a.t1 > a.t0) || a.t0 < sc.t_begin_s || a.t1 > sc.t_end_s)
    throw InputError("--t0/--t1", "window", "must satisfy t_begin <= t0 < t1 <= t_end of the scene");
  if (a.out.empty()) throw InputError("--out", "out", "is required (the phase plane is written as CSV and figures)");
  const Solution sol = simulate(sc);
  OutputDir out(a.out, a.force);
  out.set_provenance(provenance_comment_lines(provenance_json(sc, solver_settings_json(simulation_options(sc)))));
  const std::string title = "Relative phase plane of " + sc.model->element(e).name + " for " + shortest_number_text(a.t0) + " < t < " +
                            shortest_number_text(a.t1) + " s, scene " + scene_label(sc);
  const std::string summary = add_phase_plane(out, sol, e, a.t0, a.t1, "phase", title);
  out.commit();
  std::printf("%s", summary.c_str());
  return 0;
}

}  // namespace

Command register_controlled(CLI::App& app) {
  auto a = std::make_shared<ControlledArgs>();
  CLI::App* sub = app.add_subcommand("controlled", "Controlled impacts of sub-systems A and B: Table 5, Figs. 15-16");
  a->app = sub;
  add_scene_options(*sub, a->scene);
  sub->add_option("--element", a->element, "Clearance between the sub-systems (default: the first)");
  sub->add_option("--cases", a->cases, "alpha:beta pairs (rad, rad/s), comma-separated; default: Table 5");
  sub->add_option("--velocity", a->velocity, "Designed impact velocity psi_dot_d (rad/s), default -1")->check(finite_number());
  add_out_option(*sub, a->out, "Write CSV and Figs. 15-16 into this directory");
  add_json_flag(*sub, a->json);
  add_force_flag(*sub, a->force);
  return {sub, [a] { return run_controlled(*a); }};
}

Command register_phase(CLI::App& app) {
  auto a = std::make_shared<PhaseArgs>();
  CLI::App* sub = app.add_subcommand("phase", "Phase plane [psi, psi_dot] of a clearance over a time window (Fig. 13)");
  add_scene_options(*sub, a->scene);
  sub->add_option("--element", a->element, "Clearance element (default: the first)");
  sub->add_option("--t0", a->t0, "Window start (s), default 0.07")->check(finite_number());
  sub->add_option("--t1", a->t1, "Window end (s), default 0.14")->check(finite_number());
  sub->add_option("--tm", a->Tm, "Initial torque Tm of the ramp (N m)")->check(finite_number());
  sub->add_option("--dtm", a->dTm, "Ramp magnitude dTm (N m)")->check(finite_number());
  add_out_option(*sub, a->out, "Directory for phase.csv, phase_points.csv and the figure")->required();
  add_force_flag(*sub, a->force);
  return {sub, [a] { return run_phase(*a); }};
}

}  // namespace clunk::cli
