#include "commands.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

#include "clunk/errors.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/solver/simulate.hpp"
#include "output.hpp"

namespace clunk::cli {

Scene load_scene_or_default(const std::string& path) { return path.empty() ? paper_scene() : load_scene(path); }

namespace {

struct ModesArgs {
  std::string scene;
  bool json = false;
  std::vector<std::string> open;
};

int run_modes(const ModesArgs& a) {
  const Scene sc = load_scene_or_default(a.scene);
  const Model& m = *sc.model;
  Configuration config = m.all_contact();
  for (const std::string& name : a.open) {
    auto e = m.find_element(name);
    if (!e) throw InputError("--open", name, "names no element of the scene");
    if (!m.element(*e).has_clearance()) throw InputError("--open", name, "has no clearance to open");
    config.state[static_cast<std::size_t>(*e)] = 0;
  }
  const ModalAnalysis modes = analyse_modes(m, config);
  if (a.json) {
    nlohmann::json j = modes_json(m, config, modes);
    j["scene"] = sc.source;
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  std::printf("clunk modes: scene %s (%s), configuration %s\n\n", sc.name.c_str(), sc.source.c_str(),
              m.describe(config).c_str());
  std::printf("Undamped modes (eq 2, K phi = w^2 J phi); shapes scaled to largest component +1\n");
  std::printf("%4s %12s  ", "mode", "f (Hz)");
  for (const Inertia& in : m.inertias()) std::printf("%9s", in.name.c_str());
  std::printf("\n");
  for (std::size_t r = 0; r < modes.undamped.size(); ++r) {
    std::printf("%4zu %12.4f  ", r + 1, modes.undamped[r].f_Hz);
    for (Eigen::Index i = 0; i < modes.undamped[r].shape.size(); ++i) std::printf("%9.4f", modes.undamped[r].shape(i));
    std::printf("\n");
  }
  std::printf("\nDamped modes (eq 3, eigenvalues of -B^-1 D)\n");
  std::printf("%4s %12s %12s %10s  %s\n", "mode", "f_n (Hz)", "f_d (Hz)", "zeta (%)", "kind");
  for (std::size_t r = 0; r < modes.damped.size(); ++r) {
    const DampedMode& d = modes.damped[r];
    std::printf("%4zu %12.4f %12.4f %10.4f  %s\n", r + 1, d.f_n_Hz, d.f_d_Hz, 100.0 * d.zeta,
                d.oscillatory ? "oscillatory pair" : d.f_n_Hz == 0.0 ? "rigid (lambda = 0)" : "real (overdamped)");
  }
  return 0;
}

struct SimulateArgs {
  std::string scene;
  std::optional<double> Tm, dTm, t_end;
  bool json = false;
  std::string csv;
  double rate = 10000.0;
  bool force = false;
};

int run_simulate(const SimulateArgs& a) {
  Scene sc = load_scene_or_default(a.scene);
  if (a.Tm || a.dTm) {
    if (!sc.ramp) throw InputError(sc.source, "excitation.type", "--tm/--dtm need a ramp excitation");
    sc = sc.with_ramp(a.Tm.value_or(sc.ramp->Tm_N_m), a.dTm.value_or(sc.ramp->dTm_N_m));
  }
  if (a.t_end) {
    if (!(*a.t_end > sc.t_begin_s)) throw InputError("--t-end", "t_end", "must be greater than the scene's t_begin");
    sc.t_end_s = *a.t_end;
  }
  SimulationOptions opt;
  opt.t_begin_s = sc.t_begin_s;
  opt.t_end_s = sc.t_end_s;
  const Solution sol = simulate(sc.model, sc.excitation, sc.initial_state(), opt);
  if (!a.csv.empty()) write_file_atomic(a.csv, solution_csv(sol, a.rate), a.force);
  if (a.json) {
    nlohmann::json j;
    j["scene"] = sc.source;
    j["t_begin"] = sc.t_begin_s;
    j["t_end"] = sc.t_end_s;
    if (sc.ramp) j["excitation"] = {{"Tm", sc.ramp->Tm_N_m}, {"dTm", sc.ramp->dTm_N_m}, {"ta", sc.ramp->ta_s}, {"tb", sc.ramp->tb_s}};
    j["events"] = events_json(sol);
    j["summary"] = summary_json(sol.summary());
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  const Model& m = *sc.model;
  std::printf("clunk simulate: scene %s (%s), %g <= t <= %g s\n", sc.name.c_str(), sc.source.c_str(), sc.t_begin_s, sc.t_end_s);
  if (sc.ramp) std::printf("ramp: Tm = %g N m, dTm = %g N m, ta = %g s, tb = %g s\n", sc.ramp->Tm_N_m, sc.ramp->dTm_N_m, sc.ramp->ta_s, sc.ramp->tb_s);
  std::printf("%zu events:\n", sol.events().size());
  std::printf("%22s  %-8s %s\n", "t (s)", "element", "state");
  for (const Event& e : sol.events())
    std::printf("%22.15f  %-8s %s -> %s\n", e.t_s, m.element(e.element).name.c_str(), state_name(e.from).c_str(),
                state_name(e.to).c_str());
  const SolverSummary& s = sol.summary();
  std::printf("\nexact solver: %zu segments, %zu configurations, %zu evaluations, %zu root iterations, %.3f ms\n",
              s.segments, s.configurations, s.evaluations, s.root_iterations, 1e3 * s.wall_time_s);
  if (!a.csv.empty()) std::printf("wrote %s\n", a.csv.c_str());
  return 0;
}

}  // namespace

Command register_modes(CLI::App& app) {
  auto args = std::make_shared<ModesArgs>();
  CLI::App* sub = app.add_subcommand("modes", "Modal analysis (undamped and damped) of a contact configuration");
  sub->add_option("--scene", args->scene, "Scene file (TOML); default: the embedded paper scene")->check(CLI::ExistingFile);
  sub->add_flag("--json", args->json, "Print JSON");
  sub->add_option("--open", args->open, "Clearance element(s) in the gap (default: all in contact)");
  return {sub, [args] { return run_modes(*args); }};
}

Command register_simulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand("simulate", "Exact transient simulation of a scene");
  sub->add_option("--scene", args->scene, "Scene file (TOML); default: the embedded paper scene")->check(CLI::ExistingFile);
  sub->add_option("--tm", args->Tm, "Initial torque Tm of the ramp (N m)");
  sub->add_option("--dtm", args->dTm, "Ramp magnitude dTm (N m)");
  sub->add_option("--t-end", args->t_end, "End time (s)");
  sub->add_flag("--json", args->json, "Print the events and solver summary as JSON");
  sub->add_option("--csv", args->csv, "Write sampled time histories to this CSV file");
  sub->add_option("--rate", args->rate, "CSV sample rate (Hz)")->check(CLI::PositiveNumber);
  sub->add_flag("--force", args->force, "Replace an existing output file");
  return {sub, [args] { return run_simulate(*args); }};
}

}  // namespace clunk::cli
