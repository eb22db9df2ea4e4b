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
#include "clunk/solver/simulate.hpp"
#include "clunk/studies/controlled_impact.hpp"
#include "cli_checks.hpp"
#include "commands.hpp"
#include "output.hpp"
#include "output_dir.hpp"
#include "studies_output.hpp"

namespace clunk::cli {
namespace {


struct ControlledArgs {
  std::string scene, out, element, cases;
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
  const Scene sc = load_scene_or_default(a.scene);
  ControlledOptions o;
  o.element = clearance_element(sc, a.element);
  o.impact_velocity_rad_s = a.velocity;
  const auto cases = a.cases.empty() ? table5_cases() : parse_cases(a.cases);
  const auto rows = run_controlled_impacts(sc, cases, o);
  const double half = 0.5 * sc.model->element(o.element).clearance_rad;
  if (a.json) {
    std::cout << controlled_json(rows, half).dump(2) << '\n';
  } else {
    std::printf("%s", controlled_table(rows, half).c_str());
  }
  if (!a.out.empty()) {
    OutputDir out(a.out, a.force);
    add_controlled_figures(out, sc, rows, o);
    out.commit();
  }
  return 0;
}

struct PhaseArgs {
  std::string scene, out, element;
  double t0 = 0.07, t1 = 0.14;
  std::optional<double> Tm, dTm;
  bool force = false;
};

int run_phase(const PhaseArgs& a) {
  Scene sc = with_ramp_flags(load_scene_or_default(a.scene), a.Tm, a.dTm);
  const int e = clearance_element(sc, a.element);
  if (!(a.t1 > a.t0) || a.t0 < sc.t_begin_s || a.t1 > sc.t_end_s)
    throw InputError("--t0/--t1", "window", "must satisfy t_begin <= t0 < t1 <= t_end of the scene");
  if (a.out.empty()) throw InputError("--out", "out", "is required (the phase plane is written as CSV and figures)");
  SimulationOptions o;
  o.t_begin_s = sc.t_begin_s;
  o.t_end_s = sc.t_end_s;
  const Solution sol = simulate(sc.model, sc.excitation, sc.initial_state(), o);
  OutputDir out(a.out, a.force);
  const std::string summary = add_phase_plane(out, sol, e, a.t0, a.t1, "phase");
  out.commit();
  std::printf("%s", summary.c_str());
  return 0;
}

}  // namespace

Command register_controlled(CLI::App& app) {
  auto a = std::make_shared<ControlledArgs>();
  CLI::App* sub = app.add_subcommand("controlled", "Controlled impacts of sub-systems A and B: Table 5, Figs. 15-16");
  a->app = sub;
  sub->add_option("--scene", a->scene, "Scene file (TOML); default: the embedded paper scene")->check(CLI::ExistingFile);
  sub->add_option("--element", a->element, "Clearance between the sub-systems (default: the first)");
  sub->add_option("--cases", a->cases, "alpha:beta pairs (rad, rad/s), comma-separated; default: Table 5");
  sub->add_option("--velocity", a->velocity, "Designed impact velocity psi_dot_d (rad/s), default -1")->check(finite_number());
  sub->add_option("--out", a->out, "Write CSV and Figs. 15-16 into this directory");
  sub->add_flag("--json", a->json, "Print JSON");
  sub->add_flag("--force", a->force, "Replace existing output files");
  return {sub, [a] { return run_controlled(*a); }};
}

Command register_phase(CLI::App& app) {
  auto a = std::make_shared<PhaseArgs>();
  CLI::App* sub = app.add_subcommand("phase", "Phase plane [psi, psi_dot] of a clearance over a time window (Fig. 13)");
  sub->add_option("--scene", a->scene, "Scene file (TOML); default: the embedded paper scene")->check(CLI::ExistingFile);
  sub->add_option("--element", a->element, "Clearance element (default: the first)");
  sub->add_option("--t0", a->t0, "Window start (s), default 0.07")->check(finite_number());
  sub->add_option("--t1", a->t1, "Window end (s), default 0.14")->check(finite_number());
  sub->add_option("--tm", a->Tm, "Initial torque Tm of the ramp (N m)")->check(finite_number());
  sub->add_option("--dtm", a->dTm, "Ramp magnitude dTm (N m)")->check(finite_number());
  sub->add_option("--out", a->out, "Directory for phase.csv, phase_points.csv and the figure")->required();
  sub->add_flag("--force", a->force, "Replace existing output files");
  return {sub, [a] { return run_phase(*a); }};
}

}  // namespace clunk::cli

#include "clunk/metrics/sampled_signal.hpp"

namespace clunk::cli {
namespace {
struct SignalArgs {
  std::string file, time = "t_s", column, impacts = "auto";
  double tw1 = 0.002, tw2 = 0.002, threshold = 0.3;
  bool json = false;
  const CLI::App* app = nullptr;  ///< for which flags were given
};

int run_signal(const SignalArgs& a) {
  needs_flag(*a.app, "--threshold", a.impacts == "auto", "--impacts", "applies only with --impacts auto (the detection threshold)");
  const std::vector<double> given = a.impacts == "auto" ? std::vector<double>{} : strict_number_list("--impacts", a.impacts);
  const SampledSignal s = read_signal_csv(a.file, a.time, a.column);
  const Window w{a.tw1, a.tw2};
  std::string err;
  if (!w.IsValid(&err)) throw InputError("--tw1/--tw2", "window", err);
  std::vector<double> tps;
  if (a.impacts == "auto") {
    if (!(a.threshold > 0.0 && a.threshold <= 1.0)) throw InputError("--threshold", "threshold", "must be within (0, 1]");
    tps = detect_impacts(s, w, a.threshold);
  } else {
    tps = given;
  }
  std::vector<SampledMetrics> rows;
  for (double tp : tps) {
    if (tp + w.tw1_s + w.tw2_s > s.t_s.back() && a.impacts == "auto") continue;  // a window cut by the record's end
    rows.push_back(sampled_metrics(s, tp, w, a.file));
  }
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const SampledMetrics& m : rows)
      j.push_back({{"t", m.t_p_s}, {"Q7", m.Q7}, {"Q7star", m.Q7star}, {"peak_to_peak", m.peak_to_peak}, {"rise", m.rise}, {"samples", m.samples}});
    std::cout << nlohmann::json{{"file", a.file}, {"column", a.column}, {"tw1", a.tw1}, {"tw2", a.tw2}, {"impacts", j}}.dump(2) << '\n';
    return 0;
  }
  std::printf("clunk signal: %s, column %s, %zu samples, window tw1 = %g s, tw2 = %g s\n", a.file.c_str(), a.column.c_str(),
              s.t_s.size(), a.tw1, a.tw2);
  std::printf("%14s %14s %12s %14s %14s %8s\n", "t_p (s)", "Q7", "Q7*", "peak-to-peak", "rise", "samples");
  for (const SampledMetrics& m : rows)
    std::printf("%14.6f %14.6g %12.6g %14.6g %14.6g %8zu\n", m.t_p_s, m.Q7, m.Q7star, m.peak_to_peak, m.rise, m.samples);
  return 0;
}
}  // namespace

Command register_signal(CLI::App& app) {
  auto a = std::make_shared<SignalArgs>();
  CLI::App* sub = app.add_subcommand("signal", "Windowed mean-square (Q7) and peak metrics of a sampled signal (Section 5.2)");
  a->app = sub;
  sub->add_option("file", a->file, "CSV file with a header line (e.g. from clunk simulate --csv)")->required()->check(CLI::ExistingFile);
  sub->add_option("--time", a->time, "Time column (default t_s)");
  sub->add_option("--column", a->column, "Signal column")->required();
  sub->add_option("--impacts", a->impacts, "auto, or impact times t1,t2,... (s)");
  sub->add_option("--tw1", a->tw1, "Window step length (s), default 0.002")->check(positive_number());
  sub->add_option("--tw2", a->tw2, "Window decay length (s), default 0.002")->check(positive_number());
  sub->add_option("--threshold", a->threshold, "Auto detection: fraction of max |v| (default 0.3)")
      ->check(number_check("within (0, 1]", [](double v) { return v > 0.0 && v <= 1.0; }));
  sub->add_flag("--json", a->json, "Print JSON");
  return {sub, [a] { return run_signal(*a); }};
}

}  // namespace clunk::cli
