#include "commands/commands.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "clunk/analysis.hpp"
#include "clunk/errors.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/solution/compare.hpp"
#include "clunk/solver/bdf.hpp"
#include "clunk/simulation.hpp"
#include "clunk/studies/convergence.hpp"
#include "clunk/studies/stability.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/util/json_text.hpp"
#include "commands/cli_checks.hpp"
#include "commands/common_options.hpp"
#include "output/output.hpp"
#include "io/progress.hpp"
#include "output/provenance.hpp"

namespace clunk::cli {

Scene load_scene_or_default(const std::string& path) { return path.empty() ? paper_scene() : load_scene(path); }

Scene with_ramp_flags(const Scene& base, std::optional<double> Tm, std::optional<double> dTm) {
  if (!Tm && !dTm) return base;
  if (!base.ramp) throw InputError(base.source, "excitation.type", "--tm/--dtm need a ramp excitation");
  Scene sc = base.with_ramp(Tm.value_or(base.ramp->Tm_N_m), dTm.value_or(base.ramp->dTm_N_m));
  if (sc.static_initial || sc.steady_initial) {  // as parse_scene checks the scene's own torque
    const double th = sc.initial_state().theta_rad.cwiseAbs().maxCoeff(), max = sc.model->max_resolvable_angle_rad();
    if (!(th <= max))
      throw InputError("--tm/--dtm", "static initial state",
                       "reaches " + shortest_number_text(th) + " rad, beyond " + shortest_number_text(max) +
                           " rad, where double precision can no longer resolve the smallest clearance");
  }
  return sc;
}

int clearance_element(const Scene& sc, const std::string& name) {
  const Model& m = *sc.model;
  if (!name.empty()) {
    auto e = m.find_element(name);
    if (!e) throw InputError("--element", name, "names no element of the scene");
    if (!m.element(*e).has_clearance()) throw InputError("--element", name, "has no clearance");
    return *e;
  }
  return metric_element(sc);
}

namespace {

struct ModesArgs {
  SceneArgs scene;
  bool json = false;
  bool at_start = false;
  std::vector<std::string> open;
  std::vector<std::string> states;
  std::vector<std::string> slipping;
  std::size_t max_decomposition_bytes = SimulationOptions{}.max_decomposition_bytes;
};

int run_modes(const ModesArgs& a) {
  // The modes need no initial state (a free model's static start does not exist) unless --at-start asks for it.
  const Scene sc = open_scene(a.scene, a.at_start ? InitialCheck::resolve : InitialCheck::defer);
  const Model& m = *sc.model;
  Configuration config = m.all_contact();
  if (a.at_start) {
    const InitialState x0 = sc.initial_state();
    config = x0.config ? *x0.config : m.configuration_for(x0.theta_rad);
  }
  for (const std::string& name : a.open) {
    auto e = m.find_element(name);
    if (!e) throw InputError("--open", name, "names no element of the scene");
    if (!m.element(*e).has_clearance()) throw InputError("--open", name, "has no clearance to open");
    config.state[static_cast<std::size_t>(*e)] = 0;
  }
  for (const std::string& text : a.states) {
    const std::size_t eq = text.find('=');
    const std::string name = text.substr(0, eq);
    auto e = eq == std::string::npos ? std::nullopt : m.find_element(name);
    if (!e) throw InputError("--state", text, "expected ELEMENT=STATE with ELEMENT a nonlinear element of the scene");
    const std::string label = text.substr(eq + 1);
    int s = 0;
    const auto [end, ec] = std::from_chars(label.data(), label.data() + label.size(), s);
    const int lo = m.min_state(*e), hi = m.max_state(*e);
    if (ec != std::errc() || end != label.data() + label.size() || s < lo || s > hi || lo == hi)
      throw InputError("--state", text,
                       lo == hi ? "'" + name + "' has one piece only"
                                : "the state must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi));
    config.state[static_cast<std::size_t>(*e)] = static_cast<std::int8_t>(s);
  }
  for (const std::string& name : a.slipping) {
    auto e = m.find_element(name);
    if (!e) throw InputError("--slip", name, "names no element of the scene");
    if (!m.element(*e).has_friction()) throw InputError("--slip", name, "has no friction to slip");
    config.friction[static_cast<std::size_t>(*e)] = kSlipPositive;  // the modes do not depend on the direction
  }
  const ModalAnalysis modes = analyse_modes(m, config, a.max_decomposition_bytes);
  if (a.json) {
    nlohmann::json j = modes_json(m, config, modes);
    j["provenance"] = provenance_json(sc, {{"analysis", "modal"}, {"configuration", m.describe(config)}});
    j["scene"] = sc.source;
    if (!m.notes().empty()) j["notes"] = m.notes();
    std::cout << json_text(j, 2) << '\n';
    return 0;
  }
  std::printf("clunk modes: scene %s (%s), configuration %s\n\n", sc.name.c_str(), sc.source.c_str(),
              m.describe(config).c_str());
  for (const std::string& note : m.notes()) std::printf("note: %s\n", note.c_str());
  if (!m.notes().empty()) std::printf("\n");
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
  SceneArgs scene;
  std::optional<double> Tm, dTm, t_end;
  bool json = false;
  std::string csv;
  std::string format = "csv";
  double rate = 10000.0;
  bool force = false;
  std::string solver = "exact";
  std::string events = "step-over";
  double rtol = 1e-3;
  std::optional<double> atol;
  double hmax = 4e-5;
  bool compare = false;
  bool nvh = false;
  double max_output_bytes = kDefaultMaxOutputBytes;
  double bdf_max_bytes = static_cast<double>(BdfOptions{}.max_stored_bytes);
  std::optional<std::size_t> max_scan_intervals;
  std::optional<std::size_t> max_decomposition_bytes;
  const CLI::App* app = nullptr;  ///< for which flags were given
};

/// Most points of the --compare grid (each costs two state evaluations).
constexpr double kMaxCompareGridPoints = 1e7;

/// Columns of the time-history CSV (see states_csv): t, theta, omega, alpha and Te of every inertia, psi and
/// torque of every element.
double csv_columns(const Model& m) { return static_cast<double>(sample_columns(m).size()); }

/// Samples of a grid at `rate` over [t0, t1], the end included.
double grid_points(double t0, double t1, double rate) { return std::floor((t1 - t0) * rate) + 2.0; }

// Flags that only apply to some modes are errors elsewhere, naming both flags.
void check_simulate_flags(const SimulateArgs& a) {
  const CLI::App& app = *a.app;
  const bool bdf = a.solver == "bdf" || a.compare;
  for (const char* f : {"--events", "--rtol", "--atol", "--hmax", "--bdf-max-bytes"})
    needs_flag(app, f, bdf, "--solver", "applies only with --solver bdf or --compare (the exact solver has no such setting)");
  for (const char* f : {"--max-scan-intervals", "--max-decomposition-bytes"})
    needs_flag(app, f, a.solver == "exact" || a.compare, "--solver",
               "applies only to the exact solver (its work cap), not with --solver bdf");
  if (a.compare) needs_flag(app, "--solver", false, "--compare", "conflicts: --compare always runs both solvers");
  needs_flag(app, "--csv", !a.compare, "--compare", "conflicts: --compare writes no CSV");
  needs_flag(app, "--rate", !a.csv.empty() || a.compare, "--csv", "applies only with --csv or --compare (it is their sample rate)");
  needs_flag(app, "--force", !a.csv.empty(), "--csv", "applies only with --csv (it replaces an existing CSV file)");
  needs_flag(app, "--max-output-bytes", !a.csv.empty(), "--csv", "applies only with --csv");
  needs_flag(app, "--format", !a.csv.empty(), "--csv", "applies only with --csv (it is that file's format)");
  needs_flag(app, "--nvh", a.json, "--json", "applies only with --json (it adds to that summary)");
  needs_flag(app, "--nvh", a.solver == "exact" && !a.compare, a.compare ? "--compare" : "--solver",
             "applies only to the exact solver (its outputs are certified on the exact solution)");
  if (a.format == "hdf5" && !hdf5_available())
    throw InputError("--format", "hdf5", "this clunk was built without HDF5 (install libhdf5-dev and rebuild)");
}

// The BDF stores every step: refuse spans that need more steps than its storage cap before starting.
void check_bdf_span(const Scene& sc, const BdfOptions& b) {
  const double min_steps = (sc.t_end_s - sc.t_begin_s) / b.hmax_s;
  const double cap = static_cast<double>(b.step_cap(sc.model->n_inertias()));
  if (!(sc.t_end_s + b.hmax_s > sc.t_end_s))
    throw InputError("--hmax", shortest_number_text(b.hmax_s), "is below the time resolution at t_end = " + shortest_number_text(sc.t_end_s));
  if (min_steps > cap)
    throw InputError("--hmax", shortest_number_text(b.hmax_s),
                     "the span needs at least " + shortest_number_text(std::ceil(min_steps)) + " BDF steps, above the storage cap of " +
                         shortest_number_text(cap) + " steps (--bdf-max-bytes " + shortest_number_text(static_cast<double>(b.max_stored_bytes)) + ")");
}

// The BDF's event mode: --events, or by default step-over (the paper's usage) on a scene without friction
// and located on one with friction. Step-over has no stick state: at a stuck element its friction torque
// T_f sign(psi_dot) flips from one evaluation to the next and the steps collapse until the step cap, so a
// friction scene is refused with it before the run.
BdfEvents bdf_events(const SimulateArgs& a, const Model& m) {
  const bool given = a.app->count("--events") > 0;
  if (m.friction_elements().empty()) return given && a.events == "located" ? BdfEvents::located : BdfEvents::step_over;
  if (given && a.events == "step-over")
    throw InputError("--events", "step-over",
                     "element '" + m.element(m.friction_elements().front()).name +
                         "' has Coulomb friction, and step-over has no stick state (at a stuck element the torque "
                         "T_f sign(psi_dot) flips at every evaluation and the steps collapse); use --events located");
  return BdfEvents::located;
}

BdfOptions bdf_options(const SimulateArgs& a, const Model& m) {
  BdfOptions b;
  b.rtol = a.rtol;
  b.atol = a.atol.value_or(-1.0);
  b.hmax_s = a.hmax;
  b.events = bdf_events(a, m);
  b.max_stored_bytes = static_cast<std::size_t>(a.bdf_max_bytes);
  std::string err;
  if (!b.IsValid(&err)) throw InputError("--rtol/--atol/--hmax", "bdf", err);
  return b;
}

nlohmann::json bdf_stats_json(const BdfSolution& s) {
  const BdfStatistics& st = s.statistics();
  return {{"solver", s.summary().solver}, {"steps", st.steps}, {"rhs_evaluations", st.rhs_evaluations},
          {"jacobian_evaluations", st.jacobian_evaluations}, {"rejected_steps", st.rejected_steps},
          {"restarts", st.restarts}, {"friction_sign_changes", st.friction_sign_changes},
          {"wall_time_s", s.summary().wall_time_s}};
}

// The BDF controls each theta_i to about rtol |theta_i| + atol, so it resolves a twist only to the sum of
// that over the twist's terms. Where that exceeds an element's clearance, the BDF cannot say on which side
// of the lash the element is, and its events there are not comparable (the states still are, to its
// tolerance). Returns the coarsest such element's line for the report, or "" when every lash is resolved.
std::string unresolved_lash_note(const Solution& ex, const BdfOptions& b) {
  const auto g3 = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return std::string(buf);
  };
  const Model& m = ex.model();
  double theta_max = 0.0;
  for (const Segment& s : ex.segments()) theta_max = std::max(theta_max, ex.state(s.t_begin_s).theta_rad.cwiseAbs().maxCoeff());
  theta_max = std::max(theta_max, ex.state(ex.t_end()).theta_rad.cwiseAbs().maxCoeff());
  std::string note;
  double worst = 1.0;
  for (int e : m.clearance_elements()) {
    double gains = 0.0;
    for (const TwistTerm& g : m.terms(e)) gains += std::abs(g.gain);
    const double resolution = gains * (b.rtol * theta_max + b.atol_value());
    const double ratio = resolution / m.element(e).clearance_rad;
    if (ratio > 0.5 && (note.empty() || ratio > worst)) {
      worst = ratio;
      const double rtol_needed = b.rtol * 0.1 / ratio;
      note = "the BDF at rtol " + g3(b.rtol) + " resolves the twist of '" + m.element(e).name + "' to about " +
             g3(resolution) + " rad, coarser than its clearance " + g3(m.element(e).clearance_rad) +
             " rad: its events there are not comparable (its states are, to its tolerance); --rtol " + g3(rtol_needed) +
             " or less resolves it";
    }
  }
  return note;
}

int run_compare(const Scene& sc, const SimulateArgs& a, const SimulationOverrides& ov) {
  const double points = grid_points(sc.t_begin_s, sc.t_end_s, a.rate);
  if (points > kMaxCompareGridPoints)
    throw InputError("--rate", shortest_number_text(a.rate),
                     "the --compare grid would have " + shortest_number_text(points) + " points, more than " +
                         shortest_number_text(kMaxCompareGridPoints));
  check_bdf_span(sc, bdf_options(a, *sc.model));
  const Solution ex = simulate(sc, ov);
  const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), sc.t_begin_s, sc.t_end_s, bdf_options(a, *sc.model));
  const TrajectoryComparison cmp = compare_trajectories(ex, bd, a.rate);
  const EventComparison& c = cmp.events;
  const double dtheta = cmp.max_theta_error_rad, domega = cmp.max_omega_error_rad_s;
  const std::string lash_note = unresolved_lash_note(ex, bdf_options(a, *sc.model));
  if (a.json) {
    nlohmann::json j{{"provenance", provenance_json(sc, {{"exact", solver_settings_json(simulation_options(sc, ov))},
                                                         {"bdf", bdf_settings_json(bdf_options(a, *sc.model))}})},
                     {"scene", sc.source},
                     {"exact", summary_json(ex.summary())},
                     {"bdf", bdf_stats_json(bd)},
                     {"events", {{"exact_events", c.reference}, {"bdf_events", c.other}, {"matched", c.matched}, {"missing", c.missing},
                                 {"spurious", c.spurious}, {"max_time_error_s", c.max_time_error_s}}},
                     {"max_theta_error_rad", dtheta},
                     {"max_omega_error_rad_s", domega},
                     {"grid_rate_Hz", a.rate}};
    if (!lash_note.empty()) j["notes"] = nlohmann::json::array({lash_note});
    std::cout << json_text(j, 2) << '\n';
    return 0;
  }
  std::printf("clunk simulate --compare: scene %s, %g <= t <= %g s\n", sc.name.c_str(), sc.t_begin_s, sc.t_end_s);
  std::printf("exact: %zu events, %.3f ms\n", ex.events().size(), 1e3 * ex.summary().wall_time_s);
  std::printf("%s (rtol %g, atol %g, hmax %g s): %zu events, %zu steps, %zu rhs, %zu jacobians, %zu rejected, %.3f ms\n",
              bd.summary().solver.c_str(), a.rtol, bdf_options(a, *sc.model).atol_value(), a.hmax, bd.events().size(),
              bd.statistics().steps, bd.statistics().rhs_evaluations, bd.statistics().jacobian_evaluations,
              bd.statistics().rejected_steps, 1e3 * bd.summary().wall_time_s);
  std::printf("events: %zu matched, %zu missing, %zu spurious; worst time error %.3e s\n", c.matched, c.missing,
              c.spurious, c.max_time_error_s);
  std::printf("max state error on a %g Hz grid: theta %.3e rad, theta_dot %.3e rad/s\n", a.rate, dtheta, domega);
  if (!lash_note.empty()) std::printf("note: %s\n", lash_note.c_str());
  return 0;
}

int run_simulate(const SimulateArgs& a) {
  check_simulate_flags(a);
  Scene sc = with_ramp_flags(open_scene(a.scene), a.Tm, a.dTm);
  if (a.t_end) {
    if (!(std::abs(*a.t_end) <= kMaxAbsTime_s))
      throw InputError("--t-end", shortest_number_text(*a.t_end),
                       "must be within +-" + shortest_number_text(kMaxAbsTime_s) + " s (the time range of the solver)");
    if (!(*a.t_end > sc.t_begin_s)) throw InputError("--t-end", "t_end", "must be greater than the scene's t_begin");
    sc.t_end_s = *a.t_end;
  }
  SimulationOverrides ov;
  ov.max_scan_intervals = a.max_scan_intervals;
  ov.max_decomposition_bytes = a.max_decomposition_bytes;
  if (!a.csv.empty())
    check_output_size("--rate", grid_points(sc.t_begin_s, sc.t_end_s, a.rate), csv_columns(*sc.model), a.max_output_bytes);
  if (a.compare) return run_compare(sc, a, ov);
  if (a.solver == "bdf") {
    check_bdf_span(sc, bdf_options(a, *sc.model));
    const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), sc.t_begin_s, sc.t_end_s, bdf_options(a, *sc.model));
    const Model& m = *sc.model;
    const nlohmann::json prov = provenance_json(sc, bdf_settings_json(bdf_options(a, *sc.model)));
    if (!a.csv.empty() && a.format == "hdf5") write_trajectory_hdf5(a.csv, a.force, bd, a.rate, prov);
    else if (!a.csv.empty()) write_solution_csv(a.csv, a.force, bd, a.rate, provenance_comment_lines(prov), progress_on_terminal());
    if (a.json) {
      JsonObjectStream j(std::cout);  // the events one at a time: a long run's list is never one document
      j.array_member("events", bd.events().size(), [&](std::size_t i) { return event_json(m, bd.events()[i]); });
      j.member("provenance", prov);
      j.member("scene", sc.source);
      j.member("summary", bdf_stats_json(bd));
      j.end();
    } else {
      std::printf("%s: %zu events, %zu steps, %zu rhs, %zu jacobians, %zu rejected, %.3f ms\n", bd.summary().solver.c_str(),
                  bd.events().size(), bd.statistics().steps, bd.statistics().rhs_evaluations,
                  bd.statistics().jacobian_evaluations, bd.statistics().rejected_steps, 1e3 * bd.summary().wall_time_s);
      for (const Event& e : bd.events())
        std::printf("%22.15f  %-8s %s -> %s\n", e.t_s, m.element(e.element).name.c_str(), state_name(e.from, e.friction).c_str(),
                    state_name(e.to, e.friction).c_str());
    }
    return 0;
  }
  const Solution sol = simulate(sc, ov);
  const nlohmann::json prov = provenance_json(sc, solver_settings_json(simulation_options(sc, ov)));
  if (!a.csv.empty() && a.format == "hdf5")
    write_trajectory_hdf5(a.csv, a.force, sol, a.rate, prov);
  else if (!a.csv.empty())
    write_solution_csv(a.csv, a.force, sol, a.rate, provenance_comment_lines(prov), progress_on_terminal());
  if (a.json) {
    // Before the first byte: its numerical trouble (the analysis's scan limit) leaves no partial output.
    const nlohmann::json nvh = a.nvh ? nvh_json(sol, sc.vehicle) : nlohmann::json();
    JsonObjectStream j(std::cout);  // the events one at a time: a long run's list is never one document
    j.array_member("events", sol.events().size(), [&](std::size_t i) { return event_json(sol.model(), sol.events()[i]); });
    if (sc.ramp)
      j.member("excitation", {{"Tm_N_m", sc.ramp->Tm_N_m}, {"dTm_N_m", sc.ramp->dTm_N_m}, {"ta_s", sc.ramp->ta_s}, {"tb_s", sc.ramp->tb_s}});
    if (!sc.model->notes().empty()) j.member("notes", sc.model->notes());
    if (a.nvh) j.member("nvh", nvh);
    j.member("provenance", prov);
    j.member("scene", sc.source);
    j.member("summary", summary_json(sol.summary()));
    j.member("t_begin_s", sc.t_begin_s);
    j.member("t_end_s", sc.t_end_s);
    j.end();
    return 0;
  }
  const Model& m = *sc.model;
  std::printf("clunk simulate: scene %s (%s), %g <= t <= %g s\n", sc.name.c_str(), sc.source.c_str(), sc.t_begin_s, sc.t_end_s);
  if (sc.ramp) std::printf("ramp: Tm = %g N m, dTm = %g N m, ta = %g s, tb = %g s\n", sc.ramp->Tm_N_m, sc.ramp->dTm_N_m, sc.ramp->ta_s, sc.ramp->tb_s);
  for (const std::string& note : m.notes()) std::printf("note: %s\n", note.c_str());
  std::printf("%zu events:\n", sol.events().size());
  std::printf("%22s  %-8s %s\n", "t (s)", "element", "state");
  for (const Event& e : sol.events())
    std::printf("%22.15f  %-8s %s -> %s\n", e.t_s, m.element(e.element).name.c_str(), state_name(e.from, e.friction).c_str(),
                state_name(e.to, e.friction).c_str());
  const SolverSummary& s = sol.summary();
  std::printf("\nexact solver: %zu segments, %zu configurations, %zu evaluations, %zu root iterations, %.3f ms\n",
              s.segments, s.configurations, s.evaluations, s.root_iterations, 1e3 * s.wall_time_s);
  std::printf("worst modal-basis condition number %.3g (results are exact to about %.1e relative)\n", s.max_condition,
              s.max_condition * 2.2e-16);
  if (s.unresolved_tangencies > 0)
    std::printf("%zu tangencies could not be certified at the search's depth guard (no crossing taken there)\n",
                s.unresolved_tangencies);
  if (!a.csv.empty()) std::printf("wrote %s\n", a.csv.c_str());
  return 0;
}

struct ConvergeArgs {
  SceneArgs scene;
  bool json = false;
  double Tm = 120.0, ratio = 1.4;
};

int run_converge(const ConvergeArgs& a) {
  const Scene sc = open_scene(a.scene);
  if (!sc.ramp) throw InputError(sc.source, "excitation.type", "the convergence study needs a ramp excitation");
  const ConvergenceResult r = run_convergence(sc, a.Tm, -a.ratio * a.Tm);
  const auto rows_json = [](const ConvergenceStudy& st, const std::vector<double>& paper) {
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t i = 0; i < st.rows.size(); ++i) {
      const ConvergenceRow& w = st.rows[i];
      rows.push_back({{"case", i + 1}, {"rtol", w.rtol}, {"atol", w.atol}, {"hmax_s", w.hmax_s}, {"peak_rad_s2", w.peak_rad_s2},
                      {"gamma_percent", w.gamma_percent}, {"true_error_percent", w.true_error_percent},
                      {"paper_peak_rad_s2", i < paper.size() ? nlohmann::json(paper[i]) : nlohmann::json(nullptr)},
                      {"steps", w.steps}, {"wall_time_s", w.wall_time_s}});
    }
    return nlohmann::json{{"name", st.name}, {"rows", rows}};
  };
  if (a.json) {
    nlohmann::json j{{"provenance", provenance_json(sc, {{"exact", solver_settings_json(simulation_options(sc))},
                                                         {"bdf", "the rows' rtol, atol and hmax (step-over events)"}})},
                     {"Tm_N_m", r.Tm_N_m}, {"dTm_N_m", r.dTm_N_m}, {"exact_peak_rad_s2", r.exact_peak_rad_s2},
                     {"exact_peak_time_s", r.exact_peak_time_s}, {"exact_t_d_s", r.exact_t_d_s},
                     {"study1", rows_json(r.study1, kPaperTable1)}, {"study2", rows_json(r.study2, kPaperTable2)}};
    std::cout << json_text(j, 2) << '\n';
    return 0;
  }
  std::printf("clunk converge: Tm = %g N m, dTm = %g N m; first primary impact (exact) at %.9f s\n", r.Tm_N_m, r.dTm_N_m, r.exact_t_d_s);
  std::printf("exact minimum peak of theta_ddot after it: %.4f rad/s^2 at t = %.9f s\n", r.exact_peak_rad_s2, r.exact_peak_time_s);
  const auto table = [](const ConvergenceStudy& st, const std::vector<double>& paper, bool by_hmax) {
    std::printf("\n%s\n%4s %10s %12s %12s %10s %12s %10s %8s\n", st.name.c_str(), "s", by_hmax ? "hmax (s)" : "rtol",
                "paper", "clunk BDF", "Gamma %", "true err %", "steps", "ms");
    for (std::size_t i = 0; i < st.rows.size(); ++i) {
      const ConvergenceRow& w = st.rows[i];
      std::printf("%4zu %10.3g %12.0f %12.2f %10.3f %12.3f %10zu %8.1f\n", i + 1, by_hmax ? w.hmax_s : w.rtol,
                  i < paper.size() ? paper[i] : 0.0, w.peak_rad_s2, w.gamma_percent, w.true_error_percent, w.steps,
                  1e3 * w.wall_time_s);
    }
  };
  table(r.study1, kPaperTable1, false);
  table(r.study2, kPaperTable2, true);
  std::printf("\nthe paper's values against the exact one: Table 1 %+.2f%% ... %+.2f%%, Table 2 %+.2f%% ... %+.2f%%\n",
              100.0 * (*std::min_element(kPaperTable1.begin(), kPaperTable1.end()) / r.exact_peak_rad_s2 - 1.0),
              100.0 * (*std::max_element(kPaperTable1.begin(), kPaperTable1.end()) / r.exact_peak_rad_s2 - 1.0),
              100.0 * (*std::min_element(kPaperTable2.begin(), kPaperTable2.end()) / r.exact_peak_rad_s2 - 1.0),
              100.0 * (*std::max_element(kPaperTable2.begin(), kPaperTable2.end()) / r.exact_peak_rad_s2 - 1.0));
  return 0;
}

int run_stability(bool json) {
  const std::vector<StabilityOutcome> rows = run_stability_matrix();
  if (json) {
    BdfOptions paper_setting;  // as run_stability_matrix runs it, in both event modes
    paper_setting.max_steps = 2'000'000;
    nlohmann::json bdf = bdf_settings_json(paper_setting);
    bdf["events"] = "step-over and located";
    nlohmann::json prov = provenance_json({{"exact", "each scene's own span, default options"}, {"bdf", bdf}});
    prov["scenes"] = nlohmann::json::array();
    for (const StabilityScene& s : stability_scenes()) {
      const nlohmann::json one = provenance_json(s.scene, nullptr);
      prov["scenes"].push_back({{"name", s.name}, {"scene_sha256", one["scene_sha256"]}, {"scene_toml", one["scene_toml"]}});
    }
    nlohmann::json j = nlohmann::json::array();
    for (const StabilityOutcome& r : rows)
      j.push_back({{"scene", r.scene}, {"method", r.method}, {"failed", r.failed}, {"events", r.events},
                   {"missing", r.missing}, {"spurious", r.spurious}, {"worst_event_error_s", r.worst_event_error_s},
                   {"max_theta_error_rad", r.max_theta_error_rad}, {"energy_residual_rel", r.energy_residual_rel},
                   {"wall_time_s", r.wall_time_s}, {"bdf_steps", r.steps},
                   {"friction_sign_changes", r.friction_sign_changes}, {"verdict", r.verdict}});
    std::cout << json_text(nlohmann::json{{"provenance", prov}, {"rows", j}}, 2) << '\n';
    return 0;
  }
  std::printf("| scene | method | events | missed | spurious | worst event error (s) | max theta error (rad) | time (ms) | outcome |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const StabilityOutcome& r : rows) {
    if (r.method == "exact")
      std::printf("| %s | exact | %zu | | | | | %.2f | reference; energy residual %.1e |\n", r.scene.c_str(), r.events,
                  1e3 * r.wall_time_s, r.energy_residual_rel);
    else if (r.failed)
      std::printf("| %s | %s | | | | | | | %s |\n", r.scene.c_str(), r.method.c_str(), r.verdict.c_str());
    else
      std::printf("| %s | %s | %zu | %zu | %zu | %.1e | %.1e | %.2f | %s |\n", r.scene.c_str(), r.method.c_str(), r.events,
                  r.missing, r.spurious, r.worst_event_error_s, r.max_theta_error_rad, 1e3 * r.wall_time_s, r.verdict.c_str());
  }
  return 0;
}

}  // namespace

Command register_stability(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand("stability", "The stability matrix: hard scenes run by every method");
  add_json_flag(*sub, *json);
  return {sub, [json] { return run_stability(*json); }};
}

Command register_converge(CLI::App& app) {
  auto a = std::make_shared<ConvergeArgs>();
  CLI::App* sub = app.add_subcommand("converge", "The convergence studies of Tables 1-2, with the exact value as the truth");
  add_scene_options(*sub, a->scene);
  sub->add_option("--tm", a->Tm, "Tm (N m), default 120 (M5,9)")->check(finite_number());
  sub->add_option("--ratio", a->ratio, "dTm = -ratio Tm, default 1.4 (the text's value)")->check(finite_number());
  add_json_flag(*sub, a->json);
  return {sub, [a] { return run_converge(*a); }};
}

Command register_modes(CLI::App& app) {
  auto args = std::make_shared<ModesArgs>();
  CLI::App* sub = app.add_subcommand("modes", "Modal analysis (undamped and damped) of a contact configuration");
  add_scene_options(*sub, args->scene);
  add_json_flag(*sub, args->json);
  sub->add_option("--open", args->open, "Clearance element(s) in the gap (default: all in contact)");
  sub->add_option("--state", args->states,
                  "ELEMENT=STATE: the piece of a nonlinear element (clearance: -1, 0, +1; curve: its piece labels), repeatable");
  sub->add_option("--slip", args->slipping,
                  "Friction element(s) slipping (default: stuck, each stuck group moving as one body)");
  sub->add_flag("--at-start", args->at_start, "Start from the configuration of the scene's initial state (e.g. the static one)");
  sub->add_option("--max-decomposition-bytes", args->max_decomposition_bytes,
                  "Refuse a model whose modal analysis needs more (bytes, integer > 0, default 268435456 = 256 MiB, as the "
                  "exact solver's decomposition cap; exit 3)")
      ->check(positive_integer());
  return {sub, [args] { return run_modes(*args); }};
}

Command register_simulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand("simulate", "Exact transient simulation of a scene");
  args->app = sub;
  add_scene_options(*sub, args->scene);
  sub->add_option("--tm", args->Tm, "Initial torque Tm of the ramp (N m)")->check(finite_number());
  sub->add_option("--dtm", args->dTm, "Ramp magnitude dTm (N m)")->check(finite_number());
  sub->add_option("--t-end", args->t_end, "End time (s)")->check(finite_number());
  add_json_flag(*sub, args->json, "Print the events and solver summary as JSON");
  sub->add_option("--csv", args->csv, "Write sampled time histories to this CSV file")->check(output_path());
  sub->add_option("--format", args->format, "Format of the --csv file: csv (default) or hdf5 (groups samples and events)")
      ->check(CLI::IsMember({"csv", "hdf5"}));
  sub->add_option("--rate", args->rate, "CSV (or --compare grid) sample rate (Hz), default 10000")->check(positive_number());
  sub->add_option("--max-output-bytes", args->max_output_bytes,
                  "Refuse a CSV estimated above this size (bytes, default 1073741824 = 1 GiB)")
      ->check(positive_number());
  add_force_flag(*sub, args->force, "Replace an existing output file");
  sub->add_option("--solver", args->solver, "exact (default) or bdf (GSL msbdf cross-check)")
      ->check(CLI::IsMember({"exact", "bdf"}));
  sub->add_option("--events", args->events, "BDF event mode: step-over (the paper's ODE15S usage; the default without friction) or located "
                  "(the default with friction, which step-over cannot run)")
      ->check(CLI::IsMember({"step-over", "located"}));
  sub->add_option("--rtol", args->rtol, "BDF relative tolerance (default 1e-3)")->check(positive_number());
  sub->add_option("--atol", args->atol, "BDF absolute tolerance (default rtol/1000)")->check(positive_number());
  sub->add_option("--hmax", args->hmax, "BDF maximum step (s, default 4e-5)")->check(positive_number());
  sub->add_option("--bdf-max-bytes", args->bdf_max_bytes,
                  "Cap on the memory of the BDF's stored steps (bytes, default 1073741824 = 1 GiB)")
      ->check(number_check("within [1e3, 1e18]", [](double v) { return v >= 1e3 && v <= 1e18; }));
  sub->add_option("--max-scan-intervals", args->max_scan_intervals,
                  "Work cap of the exact solver: scan intervals in the whole run (integer > 0, default 20000000)")
      ->check(positive_integer());
  sub->add_option("--max-decomposition-bytes", args->max_decomposition_bytes,
                  "Bound of the exact solver's cache of decompositions (bytes, integer > 0, default 268435456 = 256 "
                  "MiB; least recently used evicted when full; exit 3 if one decomposition alone exceeds it)")
      ->check(positive_integer());
  sub->add_flag("--compare", args->compare, "Run the exact solver and the BDF and report their differences");
  sub->add_flag("--nvh", args->nvh,
                "With --json: add the NVH outputs (every element's torque extremes and overshoot, every body's jerk, "
                "each clearance's first impact, the [vehicle]'s acceleration and jerk; doc/outputs.md)");
  return {sub, [args] { return run_simulate(*args); }};
}

}  // namespace clunk::cli
