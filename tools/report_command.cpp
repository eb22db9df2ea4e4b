// clunk report: a self-contained report of any scene, as report.html (inline SVG, HTML tables, the
// provenance) and report.md (the same tables, the figures as SVG files beside it). One function per
// section, each returning its Markdown and HTML, so that sections can be added independently.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/simulation.hpp"
#include "column_names.hpp"
#include "commands.hpp"
#include "common_options.hpp"
#include "map_output.hpp"
#include "output.hpp"
#include "output_dir.hpp"
#include "provenance.hpp"
#include "svg_plot.hpp"

namespace clunk::cli {
namespace {

struct ReportArgs {
  SceneArgs scene;
  std::string out;
  bool force = false;
  int threads = 2;
};

/// A table rendered both ways.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::string md_table(const Table& t) {
  std::string s = "|";
  for (const std::string& h : t.header) s += " " + h + " |";
  s += "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& r : t.rows) {
    s += "|";
    for (const std::string& c : r) s += " " + c + " |";
    s += "\n";
  }
  return s;
}

std::string html_table(const Table& t) {
  std::string s = "<table>\n<tr>";
  for (const std::string& h : t.header) s += "<th>" + xml_escape(h) + "</th>";
  s += "</tr>\n";
  for (const auto& r : t.rows) {
    s += "<tr>";
    for (const std::string& c : r) s += "<td>" + xml_escape(c) + "</td>";
    s += "</tr>\n";
  }
  return s + "</table>\n";
}

/// One section of the report.
struct Section {
  std::string md, html;
  void heading(const std::string& h) { md += "## " + h + "\n\n", html += "<h2>" + xml_escape(h) + "</h2>\n"; }
  void text(const std::string& t) { md += t + "\n\n", html += "<p>" + xml_escape(t) + "</p>\n"; }
  void table(const Table& t) { md += md_table(t) + "\n", html += html_table(t); }
  /// An SVG figure: inline in the HTML, a file beside report.md.
  void figure(OutputDir& out, const std::string& file, const std::string& svg) {
    out.add(file, svg);
    md += "![" + file + "](" + file + ")\n\n", html += "<figure>" + svg + "</figure>\n";
  }
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string label(const Scene& sc) { return sc.name.empty() ? sc.source : sc.name; }

Section modes_section(const Scene& sc) {
  Section s;
  s.heading("Modes (every clearance in contact)");
  try {
    const ModalAnalysis m = analyse_modes(*sc.model, sc.model->all_contact());
    Table t{{"mode", "undamped f (Hz)", "damped f_n (Hz)", "damped f_d (Hz)", "zeta (%)"}, {}};
    for (std::size_t i = 0; i < m.undamped.size(); ++i)
      t.rows.push_back({std::to_string(i + 1), fmt("%.4f", m.undamped[i].f_Hz), i < m.damped.size() ? fmt("%.4f", m.damped[i].f_n_Hz) : "-",
                        i < m.damped.size() ? fmt("%.4f", m.damped[i].f_d_Hz) : "-",
                        i < m.damped.size() ? fmt("%.3f", 100.0 * m.damped[i].zeta) : "-"});
    s.table(t);
  } catch (const NumericalError& e) {
    s.text(std::string("The modal analysis failed: ") + e.what());
  }
  return s;
}

Section simulation_section(OutputDir& out, const Scene& sc, const Solution& sol) {
  Section s;
  const Model& m = *sc.model;
  s.heading("Simulation of the scene's excitation");
  s.text(std::to_string(sol.events().size()) + " contact events over " + fmt("%g", sc.t_begin_s) + " <= t <= " + fmt("%g", sc.t_end_s) +
         " s (exact solver, " + fmt("%.3f", 1e3 * sol.summary().wall_time_s) + " ms).");
  Table ev{{"t (s)", "element", "from", "to"}, {}};
  const std::size_t shown = std::min<std::size_t>(sol.events().size(), 30);
  for (std::size_t i = 0; i < shown; ++i) {
    const Event& e = sol.events()[i];
    ev.rows.push_back({fmt("%.9f", e.t_s), m.element(e.element).name, state_name(e.from, e.friction), state_name(e.to, e.friction)});
  }
  if (!ev.rows.empty()) s.table(ev);
  if (shown < sol.events().size()) s.text("(the first " + std::to_string(shown) + " of " + std::to_string(sol.events().size()) + " events)");
  const int n = 4000;
  std::vector<double> t(n + 1);
  std::vector<State> st;
  for (int i = 0; i <= n; ++i) {
    t[static_cast<std::size_t>(i)] = sc.t_begin_s + (sc.t_end_s - sc.t_begin_s) * i / n;
    st.push_back(sol.state(t[static_cast<std::size_t>(i)]));
  }
  for (int e : m.clearance_elements()) {
    const Element& el = m.element(e);
    SvgSeries psi{"psi " + el.name, t, {}};
    for (const State& x : st) psi.y.push_back(m.twist(e, x.theta_rad));
    const double h = 0.5 * el.clearance_rad;
    s.figure(out, "report_psi_" + el.name + ".svg",
             svg_line_plot("twist of " + el.name + ", scene " + label(sc), "t (s)", column::psi(el.name), {psi}, std::make_pair(-h, h)));
  }
  std::vector<SvgSeries> acc;
  for (int i = 0; i < m.n_inertias(); ++i) {
    SvgSeries a{"alpha " + m.inertias()[static_cast<std::size_t>(i)].name, t, {}};
    for (const State& x : st) a.y.push_back(x.alpha_rad_s2(i));
    acc.push_back(std::move(a));
  }
  s.figure(out, "report_alpha.svg", svg_line_plot("accelerations, scene " + label(sc), "t (s)", "theta_ddot (rad/s^2)", acc));
  return s;
}

Section phase_section(OutputDir& out, const Scene& sc, const Solution& sol) {
  Section s;
  const Model& m = *sc.model;
  s.heading("Phase planes of the clearances");
  if (m.clearance_elements().empty()) s.text("The scene has no clearance element.");
  for (int e : m.clearance_elements()) {
    const Element& el = m.element(e);
    SvgSeries ph{"[psi, psi_dot] " + el.name, {}, {}};
    const int n = 6000;
    for (int i = 0; i <= n; ++i) {
      const State x = sol.state(sc.t_begin_s + (sc.t_end_s - sc.t_begin_s) * i / n);
      ph.x.push_back(m.twist(e, x.theta_rad));
      ph.y.push_back(m.twist(e, x.omega_rad_s));
    }
    ImpactOptions io;
    io.element = e;
    const ImpactAnalysis a = analyse_impacts(sol, io);
    s.figure(out, "report_phase_" + el.name + ".svg",
             svg_line_plot("phase plane of " + el.name + ", scene " + label(sc),
                           column::psi(el.name), column::psi_dot(el.name), {ph}));
    s.text(el.name + ": " + std::to_string(a.primaries) + " primary, " + std::to_string(a.secondaries) + " secondary and " +
           std::to_string(a.single_sided) + " single-sided impacts; Q1 = " + a.Q1 + ".");
  }
  return s;
}

Table table_of(const SweepTable& t) {
  Table out;
  for (const Column& c : t.columns) out.header.push_back(c.name);
  for (const Row& r : t.rows) {
    std::vector<std::string> row;
    for (const Cell& c : r) {
      if (const auto* x = std::get_if<double>(&c)) row.push_back(std::isfinite(*x) ? fmt("%.4g", *x) : "-");
      else if (const auto* i = std::get_if<std::int64_t>(&c)) row.push_back(std::to_string(*i));
      else if (const auto* v = std::get_if<std::string>(&c)) row.push_back(*v);
      else row.push_back("-");
    }
    out.rows.push_back(std::move(row));
  }
  return out;
}

Section map_section(const Scene& sc, int threads) {
  Section s;
  s.heading("Excitation map");
  if (!sc.ramp || sc.model->clearance_elements().empty()) {
    s.text("Not applicable: the map varies a single ramp excitation of a scene with a clearance.");
    return s;
  }
  MapOptions o;
  o.impacts.element = sc.metrics.element.value_or(sc.model->clearance_elements().front());
  const Element& el = sc.model->element(o.impacts.element);
  o.metrics.element = o.impacts.element;
  o.metrics.body = sc.metrics.body.value_or(el.b == kGround ? el.a : el.b);
  o.metrics.window = {sc.metrics.tw1_s, sc.metrics.tw2_s};
  o.impacts.min_depth_fraction = sc.metrics.min_depth_fraction;
  o.simulation = simulation_options(sc);
  o.threads = threads;
  const MapGrid grid = sc.map_Tm_N_m.empty() ? paper_map_grid() : MapGrid{sc.map_Tm_N_m, sc.map_ratios};
  const MapResult r = run_map(sc, grid, o);
  const MapTables t = map_tables(r);
  s.text(std::to_string(r.cases.size()) + " cases (Tm x dTm = -ratio Tm) of element " + el.name + "; Q1 per case:");
  s.table(table_of(t.q1));
  s.text("Table 4, mean deviations of the normalised metrics at d, e, g, h:");
  s.table(table_of(t.deviations));
  return s;
}

Section provenance_report_section(const nlohmann::json& p) {
  Section s;
  s.md = provenance_markdown(p);
  s.html = "<h2>Provenance</h2>\n";
  Table t{{"key", "value"}, {}};
  for (const char* k : {"clunk_version", "git_commit", "scene_source", "scene_sha256"})
    if (p.contains(k)) t.rows.push_back({k, p.at(k).get<std::string>()});
  t.rows.push_back({"command_line", p.at("command_line").dump()});
  t.rows.push_back({"solver", p.at("solver").dump()});
  std::string tab = html_table(t);
  tab.replace(0, 7, "<table class=\"provenance\">");
  s.html += tab + "<p>The effective scene (its SHA-256 is of exactly this text):</p>\n<pre>" +
            xml_escape(p.at("scene_toml").get<std::string>()) + "</pre>\n";
  return s;
}

const char* const kStyle =
    "body{font-family:'DejaVu Sans',sans-serif;max-width:1000px;margin:2em auto;color:#222}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}"
    "th{background:#eee}table.provenance td{text-align:left;word-break:break-all;font-family:monospace}table.provenance td:first-child{word-break:normal;white-space:nowrap}pre{background:#f6f6f6;padding:1em;overflow-x:auto}figure{margin:1em 0}";

int run_report(const ReportArgs& a) {
  const Scene sc = open_scene(a.scene);
  const nlohmann::json prov = provenance_json(sc, solver_settings_json(simulation_options(sc)));
  OutputDir out(a.out, a.force);
  out.set_provenance(provenance_comment_lines(prov));
  const Solution sol = simulate(sc);
  std::vector<Section> sections;
  sections.push_back(modes_section(sc));
  sections.push_back(simulation_section(out, sc, sol));
  sections.push_back(phase_section(out, sc, sol));
  sections.push_back(map_section(sc, a.threads));
  sections.push_back(provenance_report_section(prov));
  const std::string title = "clunk report: scene " + label(sc);
  std::string md = "# " + title + "\n\nScene `" + sc.source + "`" + (sc.reference.empty() ? "" : " (" + sc.reference + ")") + ".\n\n";
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + xml_escape(title) + "</title><style>" +
                     kStyle + "</style></head>\n<body>\n<h1>" + xml_escape(title) + "</h1>\n<p>Scene <code>" + xml_escape(sc.source) + "</code>" +
                     (sc.reference.empty() ? "" : " (" + xml_escape(sc.reference) + ")") + ".</p>\n";
  for (const Section& s : sections) md += s.md, html += s.html;
  html += "</body></html>\n";
  out.add("report.md", md);
  out.add("report.html", html);
  out.commit();
  std::printf("wrote %s/report.html and %s/report.md\n", a.out.c_str(), a.out.c_str());
  return 0;
}

}  // namespace

Command register_report(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* sub = app.add_subcommand("report", "A self-contained report of any scene: report.html (inline SVG) and report.md");
  add_scene_options(*sub, a->scene);
  add_out_option(*sub, a->out, "Output directory for report.html, report.md and the SVG figures")->required();
  sub->add_option("--threads", a->threads, "Threads for the map (default 2)")->check(CLI::Range(1, 256));
  add_force_flag(*sub, a->force);
  return {sub, [a] { return run_report(*a); }};
}

}  // namespace clunk::cli
