// clunk map: the excitation map M (eq 8), Q1, Q2-Q7 at d, e, g, h, Table 4, and Figs. 9-10.
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "clunk/util/number_text.hpp"
#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "cli_checks.hpp"
#include "commands.hpp"
#include "output.hpp"
#include "output_dir.hpp"

namespace clunk::cli {
namespace {

struct MapArgs {
  std::string scene, out, element, body;
  bool json = false, force = false, no_plots = false;
  int threads = 1;
  std::string Tm, ratios;  ///< comma-separated lists, parsed strictly
  std::optional<double> tw1, tw2, min_depth;
  const CLI::App* app = nullptr;  ///< for which flags were given
};

std::string num(double v) { return std::isnan(v) ? std::string("NaN") : number_text(v); }

nlohmann::json metrics_json(const ImpactMetrics& m) {
  return {{"Q2", m.Q2},         {"Q3", m.Q3},         {"Q4", m.Q4},           {"Q5", m.Q5},
          {"Q6", m.Q6},         {"Q7", m.Q7},         {"Q7star", m.Q7star},   {"t_peak_Q4", m.t_peak_Q4_s},
          {"t_peak_Q5", m.t_peak_Q5_s}, {"interrupted_Q4", m.interrupted_Q4}, {"interrupted_Q5", m.interrupted_Q5},
          {"interrupted_Q6", m.interrupted_Q6}};
}

nlohmann::json map_json(const Scene& sc, const MapResult& r, const MapOptions& o) {
  nlohmann::json j;
  j["scene"] = sc.source;
  j["element"] = sc.model->element(o.impacts.element).name;
  j["body"] = sc.model->inertias()[static_cast<std::size_t>(o.metrics.body)].name;
  j["tw1"] = o.metrics.window.tw1_s;
  j["tw2"] = o.metrics.window.tw2_s;
  j["min_depth"] = o.impacts.min_depth_fraction;
  j["Tm"] = r.grid.Tm_N_m;
  j["ratios"] = r.grid.ratios;
  j["cases"] = nlohmann::json::array();
  for (const MapCase& c : r.cases) {
    nlohmann::json cj{{"j", c.j}, {"k", c.k}, {"Tm", c.Tm_N_m}, {"dTm", c.dTm_N_m}, {"Q1", c.impacts.Q1},
                      {"primaries", c.impacts.primaries}, {"secondaries", c.impacts.secondaries},
                      {"single_sided", c.impacts.single_sided}, {"events", c.events}};
    if (c.impacts.t_c_s) cj["t_c"] = *c.impacts.t_c_s;
    if (c.impacts.t_f_s) cj["t_f"] = *c.impacts.t_f_s;
    cj["impacts"] = nlohmann::json::array();
    for (const Impact& im : c.impacts.impacts) {
      nlohmann::json ij{{"t", im.t_s}, {"t_entry", im.t_entry_s}, {"side", im.side}, {"kind", to_string(im.kind)},
                        {"depth", im.depth_fraction}};
      if (!im.label.empty()) {
        ij["label"] = im.label;
        ij.update(metrics_json(c.metrics.at(im.label)));
      }
      cj["impacts"].push_back(ij);
    }
    j["cases"].push_back(cj);
  }
  nlohmann::json dev;
  for (const auto& [p, t] : r.deviations) {
    nlohmann::json tj{{"cases", t.cases}};
    for (const auto& [k, v] : t.value) tj[k] = std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
    dev[p] = tj;
  }
  j["deviations"] = dev;
  return j;
}

// printf onto `out`, any length (names of elements and inertias are not bounded).
void appendf(std::string& out, const char* fmt, ...) {
  va_list args, again;
  va_start(args, fmt);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, args);
  va_end(args);
  if (n > 0) {
    const std::size_t at = out.size();
    out.resize(at + static_cast<std::size_t>(n) + 1);
    std::vsnprintf(out.data() + at, static_cast<std::size_t>(n) + 1, fmt, again);
    out.resize(at + static_cast<std::size_t>(n));
  }
  va_end(again);
}

std::string text_of(const Scene& sc, const MapResult& r, const MapOptions& o) {
  std::string out;
  appendf(out, "clunk map: scene %s, %zu cases, element %s, body %s, min depth %g of delta\n", sc.name.c_str(),
              r.cases.size(), sc.model->element(o.impacts.element).name.c_str(),
              sc.model->inertias()[static_cast<std::size_t>(o.metrics.body)].name.c_str(), o.impacts.min_depth_fraction);
  appendf(out, "\nQ1 (rows Tm, columns -dTm/Tm)\n%8s", "Tm");
  for (double k : r.grid.ratios) appendf(out, "%8.3f", k);
  appendf(out, "\n");
  const std::size_t nk = r.grid.ratios.size();
  for (std::size_t j = 0; j < r.grid.Tm_N_m.size(); ++j) {
    appendf(out, "%8g", r.grid.Tm_N_m[j]);
    for (std::size_t k = 0; k < nk; ++k) appendf(out, "%8s", r.cases[j * nk + k].impacts.Q1.c_str());
    appendf(out, "\n");
  }
  const char* cols[] = {"Q4", "Q5", "Q6", "Q7"};
  const char* rows[] = {"Q5", "Q6", "Q7", "Q7*"};
  for (const auto& [p, t] : r.deviations) {
    appendf(out, "\nTable 4 mean deviations, point %s (%d cases)\n%6s", p.c_str(), t.cases, "");
    for (const char* c : cols) appendf(out, "%8s", c);
    appendf(out, "\n");
    for (int i = 0; i < 4; ++i) {
      appendf(out, "%6s", rows[i]);
      for (int q = 0; q < 4; ++q) {
        auto it = t.value.find(std::string(rows[i]) + "/" + cols[q]);
        if (it == t.value.end()) appendf(out, "%8s", "");
        else appendf(out, "%8.3f", it->second);
      }
      appendf(out, "\n");
    }
  }
  return out;
}

// Figs. 9-10 data and scripts for one point.
void add_figures(OutputDir& out, const MapResult& r, const std::string& p, bool plots) {
  const std::size_t nk = r.grid.ratios.size();
  std::map<std::string, std::vector<double>> norm;
  for (const char* q : kMetricNames) norm[q] = r.normalised(p, q);
  std::ostringstream dat;
  dat << "# point " << p << ": Tm_N_m dTm_over_Tm normalised Q2 Q3 Q4 Q5 Q6 Q7 Q7*\n";
  for (std::size_t j = 0; j < r.grid.Tm_N_m.size(); ++j) {
    for (std::size_t k = 0; k < nk; ++k) {
      const std::size_t i = j * nk + k;
      dat << num(r.grid.Tm_N_m[j]) << ' ' << num(-r.grid.ratios[k]);
      for (const char* q : kMetricNames) dat << ' ' << num(norm[q][i]);
      dat << '\n';
    }
    dat << '\n';
  }
  const std::string data = "map_" + p + ".dat";
  out.add(data, dat.str());
  if (!plots) return;
  const char* titles[] = {"Q2 relative kinetic energy", "Q3 relative acceleration", "Q4 velocity rise",
                          "Q5 torque rise", "Q6 peak-to-peak acceleration", "Q7 windowed mean square"};
  for (const char* fmt : {"png", "svg"}) {
    const std::string ext = fmt;
    const std::string term = ext == "png" ? "pngcairo size 1400,1500 font 'DejaVu Sans,10'" : "svg size 1400,1500 font 'DejaVu Sans,10'";
    std::ostringstream gp;
    gp << "set terminal " << term << "\nset output 'fig9_" << p << "." << ext << "'\n"
       << "set datafile missing 'NaN'\nset multiplot layout 3,2 title 'Fig. 9: normalised metrics at point " << p
       << " over the excitation map'\nset xlabel 'dTm/Tm'\nset ylabel 'Tm (N m)'\nset zlabel 'Q^' rotate\n"
       << "set view 60,40\nset hidden3d\nset pm3d\nunset colorbox\n";
    for (int q = 0; q < 6; ++q)
      gp << "set title '" << titles[q] << "'\nsplot '" << data << "' using 2:1:" << q + 3 << " with lines notitle\n";
    gp << "unset multiplot\n";
    if (r.grid.Tm_N_m.size() >= 2 && nk >= 2) {  // a surface needs two values of each parameter
      out.add("fig9_" + p + "_" + ext + ".gp", gp.str());
      out.gnuplot("fig9_" + p + "_" + ext + ".gp", {"fig9_" + p + "." + ext});
    }

    std::ostringstream g10;
    g10 << "set terminal " << (ext == "png" ? "pngcairo size 1400,1100 font 'DejaVu Sans,10'" : "svg size 1400,1100 font 'DejaVu Sans,10'")
        << "\nset output 'fig10_" << p << "." << ext << "'\nset datafile missing 'NaN'\n"
        << "set multiplot layout 3,2 title 'Fig. 10: normalised metrics at point " << p << " against dTm/Tm'\n"
        << "set xlabel 'dTm/Tm'\nset ylabel 'Q^'\nset key outside right\n";
    for (std::size_t j = 0; j < r.grid.Tm_N_m.size(); ++j) {
      g10 << "set title 'Tm = " << r.grid.Tm_N_m[j] << " N m'\nplot ";
      const char* names[] = {"Q2", "Q3", "Q4", "Q5", "Q6", "Q7", "Q7*"};
      const char* styles[] = {"points pt 3", "points pt 2", "linespoints", "linespoints", "linespoints", "linespoints", "linespoints dt 2"};
      for (int q = 0; q < 7; ++q)
        g10 << (q ? ", " : "") << "'" << data << "' every :::" << j << "::" << j << " using 2:" << q + 3 << " with "
            << styles[q] << " title '" << names[q] << "'";
      g10 << "\n";
    }
    g10 << "unset multiplot\n";
    out.add("fig10_" + p + "_" + ext + ".gp", g10.str());
    out.gnuplot("fig10_" + p + "_" + ext + ".gp", {"fig10_" + p + "." + ext});
  }
}

}  // namespace

void add_map_outputs(OutputDir& out, const Scene& sc, const MapResult& r, const MapOptions& o, bool plots) {
  out.add("map.json", map_json(sc, r, o).dump(1) + "\n");
  std::ostringstream q1, cases, dev;
  q1 << "j,k,Tm_N_m,dTm_N_m,Q1,primaries,secondaries,single_sided\n";
  cases << "j,k,Tm_N_m,dTm_N_m,point,t_s,side,kind,depth,Q2,Q3,Q4,Q5,Q6,Q7,Q7star\n";
  for (const MapCase& c : r.cases) {
    q1 << c.j << ',' << c.k << ',' << num(c.Tm_N_m) << ',' << num(c.dTm_N_m) << ',' << c.impacts.Q1 << ','
       << c.impacts.primaries << ',' << c.impacts.secondaries << ',' << c.impacts.single_sided << '\n';
    for (const Impact& im : c.impacts.impacts) {
      if (im.label.empty()) continue;
      const ImpactMetrics& m = c.metrics.at(im.label);
      cases << c.j << ',' << c.k << ',' << num(c.Tm_N_m) << ',' << num(c.dTm_N_m) << ',' << im.label << ',' << num(im.t_s)
            << ',' << int(im.side) << ',' << to_string(im.kind) << ',' << num(im.depth_fraction) << ',' << num(m.Q2) << ','
            << num(m.Q3) << ',' << num(m.Q4) << ',' << num(m.Q5) << ',' << num(m.Q6) << ',' << num(m.Q7) << ','
            << num(m.Q7star) << '\n';
    }
  }
  dev << "point,ratio,mean_deviation,cases\n";
  for (const auto& [p, t] : r.deviations)
    for (const auto& [k, v] : t.value) dev << p << ',' << k << ',' << num(v) << ',' << t.cases << '\n';
  out.add("q1.csv", q1.str());
  out.add("metrics.csv", cases.str());
  out.add("deviations.csv", dev.str());
  for (const char* p : kMapPoints) add_figures(out, r, p, plots);
}

std::string map_text(const Scene& sc, const MapResult& r, const MapOptions& o) { return text_of(sc, r, o); }

namespace {

void write_outputs(const std::string& dir, bool force, bool plots, const Scene& sc, const MapResult& r, const MapOptions& o) {
  OutputDir out(dir, force);
  add_map_outputs(out, sc, r, o, plots);
  out.commit();
}

int run_map_command(const MapArgs& a) {
  for (const char* f : {"--force", "--no-plots"})
    needs_flag(*a.app, f, !a.out.empty(), "--out", "applies only with --out (it concerns the output directory)");
  const Scene sc = load_scene_or_default(a.scene);
  const Model& m = *sc.model;
  MapOptions o;
  o.impacts.element = clearance_element(sc, a.element);
  const Element& el = m.element(o.impacts.element);
  o.metrics.element = o.impacts.element;
  o.metrics.body = sc.metrics.body.value_or(el.b == kGround ? el.a : el.b);
  if (!a.body.empty()) {
    auto b = m.find_inertia(a.body);
    if (!b) throw InputError("--body", a.body, "names no inertia of the scene");
    o.metrics.body = *b;
  }
  o.metrics.window = {a.tw1.value_or(sc.metrics.tw1_s), a.tw2.value_or(sc.metrics.tw2_s)};
  std::string err;
  if (!o.metrics.window.IsValid(&err)) throw InputError("--tw1/--tw2", "window", err);
  o.impacts.min_depth_fraction = a.min_depth.value_or(sc.metrics.min_depth_fraction);
  if (!(o.impacts.min_depth_fraction >= 0.0 && o.impacts.min_depth_fraction <= 1.0))
    throw InputError("--min-depth", "min_depth", "must be within [0, 1]");
  o.simulation.t_begin_s = sc.t_begin_s;
  o.simulation.t_end_s = sc.t_end_s;
  o.threads = a.threads;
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
  if (!a.out.empty()) write_outputs(a.out, a.force, !a.no_plots, sc, r, o);
  if (a.json) std::cout << map_json(sc, r, o).dump(2) << '\n';
  else std::printf("%s\n%zu simulations and metrics in %.1f ms\n", text_of(sc, r, o).c_str(), r.cases.size(), 1e3 * wall);
  if (!a.out.empty() && !a.json) std::printf("wrote %s/{map.json,q1.csv,metrics.csv,deviations.csv,fig9_*,fig10_*}\n", a.out.c_str());
  return 0;
}

}  // namespace

Command register_map(CLI::App& app) {
  auto a = std::make_shared<MapArgs>();
  CLI::App* sub = app.add_subcommand("map", "The excitation map: Q1, Q2-Q7 at d, e, g, h, Table 4, Figs. 9-10");
  a->app = sub;
  sub->add_option("--scene", a->scene, "Scene file (TOML); default: the embedded paper scene")->check(CLI::ExistingFile);
  sub->add_flag("--json", a->json, "Print the full result as JSON");
  sub->add_option("--out", a->out, "Write JSON, CSV files and figures (PNG, SVG) into this directory");
  sub->add_option("--threads", a->threads, "Threads (the output is the same for any count)")->check(CLI::Range(1, 256));
  sub->add_option("--tm", a->Tm, "Initial torques Tm (N m), comma-separated");
  sub->add_option("--ratios", a->ratios, "Ramp ratios r, dTm = -r Tm, comma-separated");
  sub->add_option("--element", a->element, "Clearance element (default: the scene's, else the first)");
  sub->add_option("--body", a->body, "Body of interest for Q4, Q6, Q7 (default: the element's 'to' inertia)");
  sub->add_option("--tw1", a->tw1, "Q7 window step length (s)")->check(positive_number());
  sub->add_option("--tw2", a->tw2, "Q7 window decay length (s)")->check(positive_number());
  sub->add_option("--min-depth", a->min_depth, "Significance: minimum gap depth (fraction of delta) to label e and h")
      ->check(number_check("within [0, 1]", [](double v) { return v >= 0.0 && v <= 1.0; }));
  sub->add_flag("--force", a->force, "Replace existing output files");
  sub->add_flag("--no-plots", a->no_plots, "Write data and scripts but do not run gnuplot");
  return {sub, [a] { return run_map_command(*a); }};
}

}  // namespace clunk::cli
