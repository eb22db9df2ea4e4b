// The report's sections and its two renderings (report.hpp).
#include "report/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "clunk/analysis.hpp"
#include "clunk/errors.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/simulation.hpp"
#include "output/column_names.hpp"
#include "output/map_output.hpp"
#include "output/markdown_text.hpp"
#include "output/output.hpp"
#include "output/provenance.hpp"
#include "report/svg_plot.hpp"

namespace clunk::cli {
namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string label(const Scene& sc) { return sc.name.empty() ? sc.source : sc.name; }

std::string md_table(const Table& t) {
  std::string s = "|";
  for (const std::string& h : t.header) s += " " + h + " |";
  s += "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& r : t.rows) {
    s += "|";
    for (std::size_t c = 0; c < r.size(); ++c) s += " " + (c < t.names.size() && t.names[c] ? md_escape(r[c]) : r[c]) + " |";
    s += "\n";
  }
  return s;
}

std::string html_table(const Table& t, const std::string& cls = "") {
  std::string s = cls.empty() ? "<table>\n<tr>" : "<table class=\"" + cls + "\">\n<tr>";
  for (const std::string& h : t.header) s += "<th>" + xml_escape(h) + "</th>";
  s += "</tr>\n";
  for (const auto& r : t.rows) {
    s += "<tr>";
    for (const std::string& c : r) s += "<td>" + xml_escape(c) + "</td>";
    s += "</tr>\n";
  }
  return s + "</table>\n";
}

// ---- the Markdown clunk writes, as HTML ----

// Inline: **bold**, `code`, ![alt](file) (named, not linked), everything else escaped.
std::string inline_html(const std::string& t) {
  std::string out;
  bool bold = false;
  for (std::size_t i = 0; i < t.size();) {
    if (t.compare(i, 2, "**") == 0) {
      out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      i += 2;
    } else if (t[i] == '*' && (i == 0 || t[i - 1] == ' ' || t[i - 1] == '(') && i + 1 < t.size() && std::isalpha(static_cast<unsigned char>(t[i + 1])) &&
               t.find('*', i + 1) != std::string::npos) {  // *emphasis* (not the star of Q7*)
      const std::size_t end = t.find('*', i + 1);
      out += "<em>" + inline_html(t.substr(i + 1, end - i - 1)) + "</em>";
      i = end + 1;
    } else if (t[i] == '`') {
      const std::size_t end = t.find('`', i + 1);
      if (end == std::string::npos) {
        out += xml_escape(t.substr(i));
        break;
      }
      out += "<code>" + xml_escape(t.substr(i + 1, end - i - 1)) + "</code>";
      i = end + 1;
    } else if (t.compare(i, 2, "![") == 0 && t.find("](", i) != std::string::npos && t.find(')', t.find("](", i)) != std::string::npos) {
      const std::size_t mid = t.find("](", i), end = t.find(')', mid);
      out += "<span class=\"figref\">[" + xml_escape(t.substr(i + 2, mid - i - 2)) + ": " + xml_escape(t.substr(mid + 2, end - mid - 2)) +
             ", beside this report]</span>";
      i = end + 1;
    } else if (t[i] == '\\' && i + 1 < t.size() && std::ispunct(static_cast<unsigned char>(t[i + 1]))) {  // a backslash escape
      out += xml_escape(std::string(1, t[i + 1]));
      i += 2;
    } else {
      out += xml_escape(std::string(1, t[i]));
      ++i;
    }
  }
  if (bold) out += "</strong>";
  return out;
}

// The cells of a pipe-table row "| a | b |" ("\|" is a literal bar).
std::vector<std::string> table_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
      cell += "\\|";
      ++i;
    } else if (line[i] == '|') {
      const std::size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
      cells.push_back(a == std::string::npos ? std::string() : cell.substr(a, b - a + 1));
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  return cells;
}

std::string markdown_html(const std::string& md) {
  std::vector<std::string> lines;
  for (std::size_t at = 0; at < md.size();) {
    const std::size_t end = std::min(md.find('\n', at), md.size());
    lines.push_back(md.substr(at, end - at));
    at = end + 1;
  }
  std::string html, para;
  const auto flush = [&] {
    if (!para.empty()) html += "<p>" + inline_html(para) + "</p>\n";
    para.clear();
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (l.starts_with("```")) {
      flush();
      html += "<pre>";
      for (++i; i < lines.size() && !lines[i].starts_with("```"); ++i) html += xml_escape(lines[i]) + "\n";
      html += "</pre>\n";
    } else if (l.starts_with("#")) {
      flush();
      const std::size_t level = std::min<std::size_t>(l.find_first_not_of('#'), 4);
      const std::string h = std::to_string(level);
      html += "<h" + h + ">" + inline_html(l.substr(std::min(level + 1, l.size()))) + "</h" + h + ">\n";
    } else if (l.starts_with("|")) {
      flush();
      html += "<table>\n";
      bool header = true;
      for (; i < lines.size() && lines[i].starts_with("|"); ++i) {
        if (lines[i].find_first_not_of("|-: ") == std::string::npos) continue;  // the |---| separator
        html += "<tr>";
        for (const std::string& c : table_cells(lines[i])) html += (header ? "<th>" : "<td>") + inline_html(c) + (header ? "</th>" : "</td>");
        html += "</tr>\n";
        header = false;
      }
      --i;
      html += "</table>\n";
    } else if (l.find_first_not_of(' ') == std::string::npos) {
      flush();
    } else {
      para += (para.empty() ? "" : " ") + l;
    }
  }
  flush();
  return html;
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

const char* const kStyle =
    "body{font-family:'DejaVu Sans',sans-serif;max-width:1000px;margin:2em auto;color:#222}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}"
    "th{background:#eee}table.provenance td{text-align:left;word-break:break-all;font-family:monospace}"
    "table.provenance td:first-child{word-break:normal;white-space:nowrap}pre{background:#f6f6f6;padding:1em;overflow-x:auto}"
    "figure{margin:1em 0}.figref{color:#666;font-style:italic}";

}  // namespace

void Section::heading(const std::string& h) { md += "## " + h + "\n\n", html += "<h2>" + xml_escape(h) + "</h2>\n"; }
void Section::text(const std::string& t) { md += t + "\n\n", html += "<p>" + xml_escape(t) + "</p>\n"; }
void Section::text(const std::string& md_text, const std::string& plain) { md += md_text + "\n\n", html += "<p>" + xml_escape(plain) + "</p>\n"; }
void Section::table(const Table& t) { md += md_table(t) + "\n", html += html_table(t); }
void Section::figure(OutputDir& out, const std::string& file, const std::string& svg) {
  out.add(file, svg);
  md += "![" + file + "](" + file + ")\n\n", html += "<figure>" + svg + "</figure>\n";
}
void Section::markdown(const std::string& md_text) { md += md_text, html += markdown_html(md_text); }

Section modes_section(const Scene& sc, const PaperModes* paper, std::size_t max_decomposition_bytes) {
  Section s;
  s.heading("Modes (every clearance in contact)");
  try {
    const ModalAnalysis m = analyse_modes(*sc.model, sc.model->all_contact(), max_decomposition_bytes);
    Table t{{"mode", "undamped f (Hz)", "damped f_n (Hz)", "damped f_d (Hz)", "zeta (%)"}, {}};
    if (paper) t.header.insert(t.header.begin() + 1, "paper f (Hz)"), t.header.push_back("paper zeta (%)");
    for (std::size_t i = 0; i < m.undamped.size(); ++i) {
      const bool d = i < m.damped.size();
      std::vector<std::string> row{std::to_string(i + 1), fmt("%.4f", m.undamped[i].f_Hz), d ? fmt("%.4f", m.damped[i].f_n_Hz) : "-",
                                   d ? fmt("%.4f", m.damped[i].f_d_Hz) : "-", d ? fmt("%.3f", 100.0 * m.damped[i].zeta) : "-"};
      if (paper) {
        row.insert(row.begin() + 1, i < paper->f_Hz.size() ? fmt("%g", paper->f_Hz[i]) : "-");
        row.push_back(i < paper->zeta_percent.size() ? fmt("%g", paper->zeta_percent[i]) : "-");
      }
      t.rows.push_back(std::move(row));
    }
    s.table(t);
  } catch (const NumericalError& e) {
    s.text(std::string("The modal analysis failed: ") + e.what());
  }
  return s;
}

Section simulation_section(OutputDir& out, const Scene& sc, const Solution& sol, const std::string& prefix) {
  Section s;
  const Model& m = *sc.model;
  s.heading("Simulation of the scene's excitation");
  // No wall time: the same scene gives the same report, byte for byte.
  s.text(std::to_string(sol.events().size()) + " contact events over " + fmt("%g", sc.t_begin_s) + " <= t <= " + fmt("%g", sc.t_end_s) +
         " s (exact solver).");
  Table ev{{"t (s)", "element", "from", "to"}, {}, {false, true, false, false}};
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
    s.figure(out, prefix + "_psi_" + el.name + ".svg",
             svg_line_plot("twist of " + el.name + ", scene " + label(sc), "t (s)", column::psi(el.name), {psi}, std::make_pair(-h, h)));
  }
  std::vector<SvgSeries> acc;
  for (int i = 0; i < m.n_inertias(); ++i) {
    SvgSeries a{"alpha " + m.inertias()[static_cast<std::size_t>(i)].name, t, {}};
    for (const State& x : st) a.y.push_back(x.alpha_rad_s2(i));
    acc.push_back(std::move(a));
  }
  s.figure(out, prefix + "_alpha.svg", svg_line_plot("accelerations, scene " + label(sc), "t (s)", "theta_ddot (rad/s^2)", acc));
  return s;
}

Section phase_section(OutputDir& out, const Scene& sc, const Solution& sol, std::optional<std::pair<double, double>> span) {
  Section s;
  const Model& m = *sc.model;
  const auto [t0, t1] = span.value_or(std::make_pair(sc.t_begin_s, sc.t_end_s));
  s.heading("Phase planes of the clearances");
  if (m.clearance_elements().empty()) s.text("The scene has no clearance element.");
  for (int e : m.clearance_elements()) {
    const Element& el = m.element(e);
    SvgSeries ph{"[psi, psi_dot] " + el.name, {}, {}};
    const int n = 6000;
    for (int i = 0; i <= n; ++i) {
      const State x = sol.state(t0 + (t1 - t0) * i / n);
      ph.x.push_back(m.twist(e, x.theta_rad));
      ph.y.push_back(m.twist(e, x.omega_rad_s));
    }
    ImpactOptions io;
    io.element = e;
    const ImpactAnalysis a = analyse_impacts(sol, io);
    const std::string when = span ? ", " + fmt("%g", t0) + " < t < " + fmt("%g", t1) + " s" : "";
    s.figure(out, "report_phase_" + el.name + ".svg",
             svg_line_plot("phase plane of " + el.name + when + ", scene " + label(sc), column::psi(el.name), column::psi_dot(el.name), {ph}));
    const std::string counts = ": " + std::to_string(a.primaries) + " primary, " + std::to_string(a.secondaries) + " secondary and " +
                               std::to_string(a.single_sided) + " single-sided impacts over the whole run; Q1 = " + a.Q1 + ".";
    s.text(md_escape(el.name) + counts, el.name + counts);
  }
  return s;
}

bool map_applies(const Scene& sc) { return sc.ramp && !sc.model->clearance_elements().empty(); }

MapOptions report_map_options(const Scene& sc, int threads) {
  MapOptions o;
  const AnalysisOptions an = analysis_options(sc);
  o.impacts = an.impacts;
  o.metrics = an.metrics;
  o.simulation = simulation_options(sc);
  o.threads = threads;
  return o;
}

Section map_section(const Scene& sc, const MapResult* r, const std::map<std::string, std::vector<std::string>>* paper_table4,
                    const std::string& left_out) {
  Section s;
  s.heading("Excitation map");
  if (!r) {
    s.text(left_out.empty() ? "Not applicable: the map varies a single ramp excitation of a scene with a clearance." : left_out);
    return s;
  }
  if (paper_table4) {
    s.markdown(std::to_string(r->cases.size()) + " cases (Tm x dTm = -ratio Tm) of scene " + md_escape(label(sc)) +
               ": Q1 over the grid and Table 4 at each point, the paper's values beside clunk's.\n\n" + map_markdown(*r, paper_table4) + "\n");
    return s;
  }
  const MapTables t = map_tables(*r);
  const std::string cases = std::to_string(r->cases.size()) + " cases (Tm x dTm = -ratio Tm) of scene ";
  s.text(cases + md_escape(label(sc)) + "; Q1 per case:", cases + label(sc) + "; Q1 per case:");
  s.table(table_of(t.q1));
  s.text("Table 4, mean deviations of the normalised metrics at d, e, g, h:");
  s.table(table_of(t.deviations));
  return s;
}

Section provenance_section(const nlohmann::json& p) {
  Section s;
  s.md = provenance_markdown(p);
  s.html = "<h2>Provenance</h2>\n";
  Table t{{"key", "value"}, {}};
  for (const char* k : {"clunk_version", "git_commit", "scene_source", "scene_sha256"})
    if (p.contains(k)) t.rows.push_back({k, p.at(k).get<std::string>()});
  t.rows.push_back({"command_line", p.at("command_line").dump()});
  t.rows.push_back({"solver", p.at("solver").dump()});
  s.html += html_table(t, "provenance") + "<p>The effective scene (its SHA-256 is of exactly this text):</p>\n<pre class=\"scene\">" +
            xml_escape(p.at("scene_toml").get<std::string>()) + "</pre>\n";
  return s;
}

void add_report(OutputDir& out, const std::string& title, const std::string& intro, const std::vector<Section>& sections) {
  std::string md = "# " + md_escape(title) + "\n\n" + intro + "\n\n";
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + xml_escape(title) + "</title><style>" +
                     kStyle + "</style></head>\n<body>\n<h1>" + xml_escape(title) + "</h1>\n" + markdown_html(intro);
  for (const Section& s : sections) md += s.md, html += s.html;
  html += "</body></html>\n";
  out.add("report.md", md);
  out.add("report.html", html);
}

}  // namespace clunk::cli
