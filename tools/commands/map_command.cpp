// clunk map: the excitation map M (eq 8), Q1, Q2-Q7 at d, e, g, h, Table 4, and Figs. 9-10.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "clunk/util/number_text.hpp"
#include "clunk/analysis.hpp"
#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/simulation.hpp"
#include "clunk/util/json_text.hpp"
#include "commands/cli_checks.hpp"
#include "commands/commands.hpp"
#include "commands/common_options.hpp"
#include "output/map_output.hpp"
#include "io/output_dir.hpp"
#include "io/progress.hpp"

namespace clunk::cli {
namespace {

struct MapArgs {
  SceneArgs scene;
  std::string out, element, body;
  bool json = false, force = false, no_plots = false;
  std::string format = "csv";
  int threads = 1;
  std::string Tm, ratios;  ///< comma-separated lists, parsed strictly
  std::optional<double> tw1, tw2, min_depth;
  CapArgs caps;
  const CLI::App* app = nullptr;  ///< for which flags were given
};

void write_outputs(const std::string& dir, bool force, bool plots, bool hdf5, const Scene& sc, const MapResult& r, const MapOptions& o) {
  OutputDir out(dir, force);
  add_map_outputs(out, sc, r, o, plots, hdf5);
  out.commit();
}

int run_map_command(const MapArgs& a) {
  for (const char* f : {"--force", "--no-plots", "--format"})
    needs_flag(*a.app, f, !a.out.empty(), "--out", "applies only with --out (it concerns the output directory)");
  if (a.format == "hdf5" && !hdf5_available())
    throw InputError("--format", "hdf5", "this clunk was built without HDF5 (install libhdf5-dev and rebuild)");
  const Scene sc = open_scene(a.scene);
  const Model& m = *sc.model;
  MapOptions o;
  AnalysisOverrides ao;
  ao.element = clearance_element(sc, a.element);
  ao.tw1_s = a.tw1;
  ao.tw2_s = a.tw2;
  ao.min_depth_fraction = a.min_depth;
  if (!a.body.empty()) {
    auto b = m.find_inertia(a.body);
    if (!b) throw InputError("--body", a.body, "names no inertia of the scene");
    ao.body = *b;
  }
  const AnalysisOptions an = analysis_options(sc, ao);
  o.impacts = an.impacts;
  o.metrics = an.metrics;
  std::string err;
  if (!o.metrics.window.IsValid(&err)) throw InputError("--tw1/--tw2", "window", err);
  if (!(o.impacts.min_depth_fraction >= 0.0 && o.impacts.min_depth_fraction <= 1.0))
    throw InputError("--min-depth", "min_depth", "must be within [0, 1]");
  o.simulation = with_caps(simulation_options(sc), a.caps);
  o.threads = a.threads;
  ProgressBar bar(progress_on_terminal(), "cases");
  o.progress = [&](std::size_t done, std::size_t total) { bar(done, total); };
  MapGrid grid = paper_map_grid();
  if (!sc.map_Tm_N_m.empty()) grid = {sc.map_Tm_N_m, sc.map_ratios};
  const bool tm = a.app->count("--tm") > 0, ratios = a.app->count("--ratios") > 0;
  if (tm) grid.Tm_N_m = strict_number_list("--tm", a.Tm);
  if (ratios) grid.ratios = strict_number_list("--ratios", a.ratios);
  grid.validate(tm || ratios ? "--tm/--ratios" : sc.source);
  if (!a.out.empty() && !a.no_plots && !have_gnuplot())
    throw InputError("--out", "gnuplot", "gnuplot is not installed (install gnuplot-nox, or use --no-plots)");

  const auto t0 = std::chrono::steady_clock::now();
  const MapResult r = run_map(sc, grid, o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.out.empty()) write_outputs(a.out, a.force, !a.no_plots, a.format == "hdf5", sc, r, o);
  if (a.json) write_map_json(std::cout, sc, r, o);
  else std::printf("%s\n%zu simulations and metrics in %.1f ms\n", map_text(sc, r, o).c_str(), r.cases.size(), 1e3 * wall);
  if (!a.out.empty() && !a.json) std::printf("wrote %s/{map.json,q1.csv,metrics.csv,deviations.csv,fig9_*,fig10_*}\n", a.out.c_str());
  return 0;
}

}  // namespace

Command register_map(CLI::App& app) {
  auto a = std::make_shared<MapArgs>();
  CLI::App* sub = app.add_subcommand("map", "The excitation map: Q1, Q2-Q7 at d, e, g, h, Table 4, Figs. 9-10");
  a->app = sub;
  add_scene_options(*sub, a->scene);
  add_json_flag(*sub, a->json, "Print the full result as JSON");
  add_out_option(*sub, a->out, "Write JSON, CSV files and figures (PNG, SVG) into this directory");
  sub->add_option("--threads", a->threads, "Threads (the output is the same for any count)")->check(CLI::Range(1, 256));
  sub->add_option("--tm", a->Tm, "Initial torques Tm (N m), comma-separated");
  sub->add_option("--ratios", a->ratios, "Ramp ratios r, dTm = -r Tm, comma-separated");
  sub->add_option("--element", a->element, "Clearance element (default: the scene's, else the first)");
  sub->add_option("--body", a->body, "Body of interest for Q4, Q6, Q7 (default: the element's 'to' inertia)");
  sub->add_option("--tw1", a->tw1, "Q7 window step length (s)")->check(positive_number());
  sub->add_option("--tw2", a->tw2, "Q7 window decay length (s)")->check(positive_number());
  sub->add_option("--min-depth", a->min_depth, "Significance: minimum gap depth (fraction of delta) to label e and h")
      ->check(number_check("within [0, 1]", [](double v) { return v >= 0.0 && v <= 1.0; }));
  add_force_flag(*sub, a->force);
  sub->add_flag("--no-plots", a->no_plots, "Write data and scripts but do not run gnuplot");
  sub->add_option("--format", a->format, "Tables of --out: csv (q1.csv, metrics.csv, deviations.csv; default) or hdf5 (map.h5)")
      ->check(CLI::IsMember({"csv", "hdf5"}));
  add_cap_options(*sub, a->caps);
  return {sub, [a] { return run_map_command(*a); }};
}

}  // namespace clunk::cli
