// clunk study zero-crossing | clearance-location: the paper's open questions; clunk study friction:
// the first impact against a friction element's T_f. The studies are in lib/clunk/studies
// (zero_crossing.hpp, clearance_location.hpp, friction.hpp); this file is their command line.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "clunk/analysis.hpp"
#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/simulation.hpp"
#include "clunk/studies/clearance_location.hpp"
#include "clunk/studies/friction.hpp"
#include "clunk/studies/zero_crossing.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/util/json_text.hpp"
#include "commands/cli_checks.hpp"
#include "commands/commands.hpp"
#include "commands/common_options.hpp"
#include "output/friction_output.hpp"
#include "output/open_questions_output.hpp"
#include "io/output_dir.hpp"
#include "io/progress.hpp"
#include "output/provenance.hpp"

namespace clunk::cli {
namespace {

struct StudyArgs {
  SceneArgs scene;
  std::string out, element, body, direction = "both";
  std::string Tm, ratios, ramp_times, friction = "0:100:21";
  std::optional<double> delta, second_delta;
  int mode = 1, threads = 1;
  bool json = false, force = false, no_plots = false, quiet = false, singles = false, reference = false;
  CLI::App* zc = nullptr;
  CLI::App* cl = nullptr;
  CLI::App* fr = nullptr;
};

// "a:b:n" (n >= 1 values from a to b, both included) or "v1,v2,...", each value strict.
std::vector<double> values_of(const std::string& flag, const std::string& text) {
  const std::size_t c1 = text.find(':');
  if (c1 == std::string::npos) return strict_number_list(flag, text);
  const std::size_t c2 = text.find(':', c1 + 1);
  if (c2 == std::string::npos || text.find(':', c2 + 1) != std::string::npos)
    throw InputError(flag, "'" + text + "'", "expected a:b:n or a comma-separated list");
  const double a = strict_number(flag, text.substr(0, c1)), b = strict_number(flag, text.substr(c1 + 1, c2 - c1 - 1));
  const double n = strict_number(flag, text.substr(c2 + 1));
  if (!(n >= 1 && n <= 100000 && n == std::floor(n))) throw InputError(flag, "'" + text + "'", "n must be a whole number within [1, 100000]");
  std::vector<double> v;
  const int count = static_cast<int>(n);
  for (int i = 0; i < count; ++i) v.push_back(count == 1 ? a : a + (b - a) * i / (count - 1));
  return v;
}

void require_all(const std::string& flag, const std::vector<double>& v, bool (*ok)(double), const std::string& what) {
  for (double x : v)
    if (!ok(x)) throw InputError(flag, "'" + shortest_number_text(x) + "'", "every value must be " + what);
}

int body_of(const Scene& sc, int element, const std::string& name) {
  const Model& m = *sc.model;
  if (!name.empty()) {
    auto b = m.find_inertia(name);
    if (!b) throw InputError("--body", name, "names no inertia of the scene");
    return *b;
  }
  return metric_body(sc, element);
}

// The solver settings of the scene's own case (each study case changes the excitation or the clearances).
// The thread count is only in the command line: the outputs are the same for any.
nlohmann::json study_provenance(const Scene& sc) { return provenance_json(sc, solver_settings_json(simulation_options(sc))); }

void check_plots(const StudyArgs& a) {
  if (!a.out.empty() && !a.no_plots && !have_gnuplot())
    throw InputError("--out", "gnuplot", "gnuplot is not installed (install gnuplot-nox, or use --no-plots)");
}

// --reference: the linear reference of the scene's own case, every zero crossing with its phase, beside the
// clearance scene's first gap entry c and first primary impact d.
int run_reference(const StudyArgs& a, const Scene& sc, int element) {
  const Model& m = *sc.model;
  const Solution lin = simulate(linear_reference_scene(sc));
  (void)mode_transient(lin, element, a.mode, sc.t_begin_s);  // InputError for a mode the reference lacks
  const std::vector<ZeroCrossing> zc = zero_crossings(lin, element, a.mode, sc.t_begin_s);
  const Solution sol = simulate(sc);
  ImpactOptions io;
  io.element = element;
  AnalysisOverrides ao;
  ao.element = element;
  io.min_depth_fraction = analysis_options(sc, ao).impacts.min_depth_fraction;
  const ImpactAnalysis ia = analyse_impacts(sol, io);
  const std::optional<double> t_d = ia.d ? std::optional<double>(ia.impacts[*ia.d].t_s) : std::nullopt;
  if (a.json) {
    nlohmann::json j{{"provenance", provenance_json(sc, solver_settings_json(simulation_options(sc)))},
                     {"scene", sc.source}, {"element", m.element(element).name}, {"mode", a.mode}, {"crossings", nlohmann::json::array()}};
    for (const ZeroCrossing& z : zc)
      j["crossings"].push_back({{"t_s", z.t_s}, {"direction", z.direction}, {"phase_deg", z.phase_deg}, {"amplitude_rad", z.amplitude_rad},
                                {"psi_dot_rad_s", z.psi_dot_rad_s}, {"mode_psi_dot_rad_s", z.mode_psi_dot_rad_s},
                                {"during_ramp", z.during_ramp}});
    j["t_c_s"] = nullptr;
    j["t_d_s"] = nullptr;
    if (ia.t_c_s) j["t_c_s"] = *ia.t_c_s;
    if (ia.d) j["t_d_s"] = ia.impacts[*ia.d].t_s;
    std::cout << json_text(j, 2) << '\n';
    return 0;
  }
  std::printf("linear reference of %s (every clearance closed), element %s, mode %d: %zu zero crossings\n", sc.source.c_str(),
              m.element(element).name.c_str(), a.mode, zc.size());
  std::printf("  t (s)               dir  phase (deg)  |z| (rad)     psi_dot (rad/s)  mode's share (rad/s)  piece\n");
  for (const ZeroCrossing& z : zc)
    std::printf("  %-18.15g  %+d   %10.3f  %11.4e  %15.6g  %20.6g  %s\n", z.t_s, z.direction, z.phase_deg, z.amplitude_rad,
                z.psi_dot_rad_s, z.mode_psi_dot_rad_s, z.during_ramp ? "ramp" : "constant torque");
  if (ia.t_c_s) std::printf("clearance scene: first gap entry c at %.15g s\n", *ia.t_c_s);
  if (t_d) std::printf("clearance scene: first primary impact d at %.15g s\n", *t_d);
  return 0;
}

int run_zero_crossing_command(const StudyArgs& a) {
  const Scene sc = open_scene(a.scene);
  const Model& m = *sc.model;
  if (!sc.ramp || sc.excitation.channels().size() != 1)
    throw InputError(sc.source, "excitation", "the zero-crossing study needs a single ramp excitation");
  ZeroCrossingOptions o;
  o.element = clearance_element(sc, a.element);
  o.mode = a.mode;
  if (a.reference) {
    for (const char* f : {"--tm", "--ratios", "--ramp-times", "--direction", "--out", "--threads", "--body"})
      needs_flag(*a.zc, f, false, "--reference", "does not apply to the linear reference of the scene's own case");
    return run_reference(a, sc, o.element);
  }
  const AnalysisOptions an = analysis_options(sc);
  o.metrics.body = body_of(sc, o.element, a.body);
  o.metrics.window = an.metrics.window;
  o.impacts.min_depth_fraction = an.impacts.min_depth_fraction;
  o.threads = a.threads;
  ZeroCrossingGrid g = default_zero_crossing_grid();
  if (!a.Tm.empty()) g.Tm_N_m = values_of("--tm", a.Tm);
  if (!a.ratios.empty()) g.ratios = values_of("--ratios", a.ratios);
  if (!a.ramp_times.empty()) g.ramp_times_s = values_of("--ramp-times", a.ramp_times);
  require_all("--tm", g.Tm_N_m, [](double x) { return x > 0.0; }, "> 0 (|Tm| in N m; --direction gives the sign)");
  require_all("--ratios", g.ratios, [](double x) { return x > 0.0; }, "> 0 (r: dTm = -r Tm)");
  require_all("--ramp-times", g.ramp_times_s, [](double x) { return x > 0.0; }, "> 0 (tb - ta in s)");
  g.tip_out = a.direction != "tip-in";
  g.tip_in = a.direction != "tip-out";
  g.validate("--tm/--ratios/--ramp-times");
  for (double T : g.ramp_times_s)
    if (!(sc.ramp->ta_s + T < sc.t_end_s))
      throw InputError("--ramp-times", "'" + shortest_number_text(T) + "'", "the ramp would end at or after the scene's time.t_end (" +
                                                                    shortest_number_text(sc.t_end_s) + " s)");
  check_plots(a);
  ProgressBar bar(!a.quiet && progress_on_terminal(), "cases");
  o.progress = [&](std::size_t done, std::size_t total) { bar(done, total); };
  const auto t0 = std::chrono::steady_clock::now();
  const ZeroCrossingMap map = run_zero_crossing_map(sc, g, o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ZeroCrossingRun run{sc.source, m.element(o.element).name, m.inertias()[static_cast<std::size_t>(o.metrics.body)].name, o.mode,
                      sc.ramp->ta_s, study_provenance(sc)};
  if (!a.out.empty()) {
    OutputDir out(a.out, a.force);
    add_zero_crossing_outputs(out, run, map, !a.no_plots);
    out.commit();
  }
  if (a.json) std::cout << json_text(zero_crossing_json(run, map, false), 2) << '\n';
  else if (!a.quiet) std::printf("%s\n%zu cases in %.1f s on %d thread(s)\n", zero_crossing_text(run, map).c_str(), map.cases.size(), wall, a.threads);
  if (!a.out.empty() && !a.json && !a.quiet)
    std::printf("wrote %s/{zero_crossing.json,cases.csv,phase_bins.csv,zc_*.dat,zc_severity_*,zc_map_*}\n", a.out.c_str());
  return 0;
}

int run_clearance_location_command(const StudyArgs& a) {
  const Scene sc = open_scene(a.scene);
  const Model& m = *sc.model;
  if (!sc.ramp) throw InputError(sc.source, "excitation.type", "the clearance-location study needs a ramp excitation");
  ClearanceLocationOptions o;
  const int own = m.clearance_elements().empty() ? -1 : metric_element(sc);
  if (!a.delta && own < 0) throw InputError("--delta", "delta", "is required: the scene has no clearance to take it from");
  o.delta_rad = a.delta.value_or(own >= 0 ? m.element(own).clearance_rad : 0.0);
  o.second_delta_rad = a.second_delta.value_or(o.delta_rad);
  o.pairs = !a.singles;
  o.body = body_of(sc, own >= 0 ? own : 0, a.body);
  AnalysisOverrides ao;
  ao.element = own >= 0 ? own : 0;  // the window and the depth threshold do not depend on it
  const AnalysisOptions an = analysis_options(sc, ao);
  o.window = an.metrics.window;
  o.min_depth_fraction = an.impacts.min_depth_fraction;
  o.threads = a.threads;
  o.grid = paper_map_grid();
  if (!sc.map_Tm_N_m.empty()) o.grid = {sc.map_Tm_N_m, sc.map_ratios};
  if (!a.Tm.empty()) o.grid.Tm_N_m = values_of("--tm", a.Tm);
  if (!a.ratios.empty()) o.grid.ratios = values_of("--ratios", a.ratios);
  o.grid.validate(a.Tm.empty() && a.ratios.empty() ? sc.source : "--tm/--ratios");
  if (a.singles && a.second_delta) throw InputError("command line", "--second-delta", "applies only to pairs (drop --singles)");
  check_plots(a);
  ProgressBar bar(!a.quiet && progress_on_terminal(), "cases");
  o.progress = [&](std::size_t done, std::size_t total) { bar(done, total); };
  const auto t0 = std::chrono::steady_clock::now();
  const ClearanceLocationResult r = run_clearance_location(sc, o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ClearanceLocationRun run{sc.source, m.inertias()[static_cast<std::size_t>(o.body)].name, study_provenance(sc)};
  if (!a.out.empty()) {
    OutputDir out(a.out, a.force);
    add_clearance_location_outputs(out, run, m, r, !a.no_plots);
    out.commit();
  }
  if (a.json) std::cout << json_text(clearance_location_json(run, m, r, false), 2) << '\n';
  else if (!a.quiet) {
    std::size_t n = 0;
    for (const PlacementResult& p : r.placements) n += p.cases.size();
    std::printf("%s\n%zu placements, %zu simulations in %.1f s on %d thread(s)\n", clearance_location_text(run, r).c_str(),
                r.placements.size(), n, wall, a.threads);
  }
  if (!a.out.empty() && !a.json && !a.quiet)
    std::printf("wrote %s/{clearance_location.json,ranking.csv,cases.csv,location_ranking.*}\n", a.out.c_str());
  return 0;
}

int run_friction_command(const StudyArgs& a) {
  const Scene sc = open_scene(a.scene);
  const Model& m = *sc.model;
  FrictionStudyOptions o;
  if (a.element.empty()) {
    if (m.friction_elements().empty())
      throw InputError("--element", "element", "is required: the scene has no friction element to take it from");
    o.element = m.friction_elements().front();
  } else {
    const std::optional<int> e = m.find_element(a.element);
    if (!e) throw InputError("--element", "element", "'" + a.element + "' is no element of the scene");
    o.element = *e;
  }
  if (!a.body.empty()) throw InputError("--body", "body", "the friction study uses the scene's metrics body (metrics.body)");
  o.friction_N_m = values_of("--friction", a.friction);
  require_all("--friction", o.friction_N_m, [](double x) { return x >= 0.0; }, ">= 0 (T_f in N m)");
  o.threads = a.threads;
  check_plots(a);
  ProgressBar bar(!a.quiet && progress_on_terminal(), "cases");
  o.progress = [&](std::size_t done, std::size_t total) { bar(done, total); };
  const auto t0 = std::chrono::steady_clock::now();
  const FrictionStudy r = run_friction_study(sc, o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json prov = provenance_json(sc, {{"exact", solver_settings_json(simulation_options(sc))}});
  if (!a.out.empty()) {
    OutputDir out(a.out, a.force);
    add_friction_study_outputs(out, r, prov, !a.no_plots);
    out.commit();
  }
  if (a.json) std::cout << json_text(friction_study_json(r, prov), 2) << '\n';
  else if (!a.quiet) std::printf("%s%zu cases in %.1f s on %d thread(s)\n", friction_study_text(r).c_str(), r.cases.size(), wall, a.threads);
  if (!a.out.empty() && !a.json && !a.quiet) std::printf("wrote %s/{friction.json,friction.csv,friction.dat,friction.png,friction.svg}\n", a.out.c_str());
  return 0;
}

void add_common(CLI::App* sub, StudyArgs& a) {
  add_scene_options(*sub, a.scene);
  add_json_flag(*sub, a.json, "Print the settings and the summary as JSON");
  add_out_option(*sub, a.out, "Write JSON, CSV files and figures (PNG, SVG) into this directory");
  add_force_flag(*sub, a.force);
  sub->add_flag("--no-plots", a.no_plots, "Write data and scripts but do not run gnuplot");
  sub->add_option("--threads", a.threads, "Threads (the output is the same for any count)")->check(CLI::Range(1, 256));
  sub->add_option("--body", a.body, "Body of interest for Q4, Q6, Q7 (default: the scene's, else the clearance's 'to' inertia)");
  sub->add_flag("--quiet", a.quiet, "No progress bar and no summary");
}

}  // namespace

Command register_study(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* study = app.add_subcommand("study", "The paper's open questions (zero-crossing phase, clearance location) and friction");
  study->require_subcommand(1);
  CLI::App* zc = study->add_subcommand("zero-crossing",
                                       "Severity of the first impact against the phase of the lowest mode at the linear zero crossing");
  a->zc = zc;
  add_common(zc, *a);
  zc->add_option("--element", a->element, "Clearance element (default: the scene's, else the first)");
  zc->add_option("--mode", a->mode, "Oscillatory mode of the linear reference whose phase is taken (1 = slowest)")
      ->check(CLI::Range(1, 1000));
  zc->add_option("--tm", a->Tm, "|Tm| values (N m): a:b:n or a list (default 40:120:16)");
  zc->add_option("--ratios", a->ratios, "Ramp ratios r, dTm = -r Tm: a:b:n or a list (default 1/1.4 to 1.4, 25 values)");
  zc->add_option("--ramp-times", a->ramp_times, "Ramp times tb - ta (s), ta as in the scene: a:b:n or a list (default 0.005:0.1:25)");
  zc->add_flag("--reference", a->reference,
               "Only the linear reference of the scene's own case: every zero crossing with its phase (no map)");
  zc->add_option("--direction", a->direction, "tip-out (ramp-down), tip-in (ramp-up) or both (default)")
      ->check(CLI::IsMember({"tip-out", "tip-in", "both"}));
  CLI::App* cl = study->add_subcommand("clearance-location",
                                       "The same clearance at each element and at every pair: the map's Q1 and first-impact metrics, ranked");
  a->cl = cl;
  add_common(cl, *a);
  cl->add_option("--delta", a->delta, "Clearance (rad) of each placement (default: the scene's clearance)")->check(positive_number());
  cl->add_option("--second-delta", a->second_delta, "Clearance (rad) of the second element of a pair (default: --delta)")
      ->check(positive_number());
  cl->add_flag("--singles", a->singles, "Single placements only (no pairs)");
  cl->add_option("--tm", a->Tm, "Tm values of the map (N m): a:b:n or a list (default: the scene's [map], else eq 8)");
  cl->add_option("--ratios", a->ratios, "Ratios r of the map, dTm = -r Tm: a:b:n or a list");
  CLI::App* fr = study->add_subcommand("friction", "The first impact (Q4, Q6, Q7 at d) against the friction T_f of one element");
  a->fr = fr;
  add_common(fr, *a);
  fr->add_option("--element", a->element, "Friction element (default: the scene's first)");
  fr->add_option("--friction", a->friction, "T_f values (N m): a:b:n or a list (default 0:100:21)");
  return {study, [a] {
            const StudyArgs& s = *a;
            const CLI::App* sub = s.zc->parsed() ? s.zc : s.cl->parsed() ? s.cl : s.fr;
            for (const char* f : {"--force", "--no-plots"})
              needs_flag(*sub, f, !s.out.empty(), "--out", "applies only with --out (it concerns the output directory)");
            if (s.json && s.quiet) throw InputError("command line", "--json", "conflicts: --quiet prints nothing");
            if (s.fr->parsed()) return run_friction_command(s);
            return s.zc->parsed() ? run_zero_crossing_command(s) : run_clearance_location_command(s);
          }};
}

}  // namespace clunk::cli
