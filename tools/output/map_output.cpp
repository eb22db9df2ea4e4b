// clunk map's output: the JSON, the text table and the files (CSV, figures) of an excitation map.
#include "output/map_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <vector>

#include "clunk/util/number_text.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/util/json_text.hpp"
#include "output/column_names.hpp"
#include "output/output.hpp"
#include "output/provenance.hpp"

namespace clunk::cli {
namespace {

std::string num(double v) { return std::isnan(v) ? std::string("NaN") : shortest_number_text(v); }

}  // namespace

nlohmann::json map_provenance(const Scene& sc, const MapOptions& o) {
  nlohmann::json solver = solver_settings_json(o.simulation);
  solver["threads"] = o.threads;
  return provenance_json(sc, solver);
}

nlohmann::json map_case_json(const MapCase& c) {
  nlohmann::json cj{{"j", c.j}, {"k", c.k}, {"Tm_N_m", c.Tm_N_m}, {"dTm_N_m", c.dTm_N_m}, {"Q1", c.impacts.Q1},
                    {"primaries", c.impacts.primaries}, {"secondaries", c.impacts.secondaries},
                    {"single_sided", c.impacts.single_sided}, {"events", c.events}};
  if (c.impacts.t_c_s) cj["t_c_s"] = *c.impacts.t_c_s;
  if (c.impacts.t_f_s) cj["t_f_s"] = *c.impacts.t_f_s;
  cj["impacts"] = nlohmann::json::array();
  for (const Impact& im : c.impacts.impacts) {
    nlohmann::json ij{{"t_s", im.t_s}, {"t_entry_s", im.t_entry_s}, {"side", im.side}, {"kind", to_string(im.kind)},
                      {"depth_fraction", im.depth_fraction}};
    if (!im.label.empty()) {
      ij["label"] = im.label;
      ij.update(impact_metrics_json(c.metrics.at(im.label)));
    }
    cj["impacts"].push_back(ij);
  }
  return cj;
}

namespace {
nlohmann::json deviations_json(const MapResult& r) {
  nlohmann::json dev;  // null when there are none
  for (const auto& [p, t] : r.deviations) {
    nlohmann::json tj{{"cases", t.cases}};
    for (const auto& [k, v] : t.value) tj[k] = std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
    dev[p] = tj;
  }
  return dev;
}
}  // namespace

nlohmann::json map_json(const Scene& sc, const MapResult& r, const MapOptions& o) {
  nlohmann::json j;
  j["provenance"] = map_provenance(sc, o);
  j["scene"] = sc.source;
  j["element"] = sc.model->element(o.impacts.element).name;
  j["body"] = sc.model->inertias()[static_cast<std::size_t>(o.metrics.body)].name;
  j["tw1_s"] = o.metrics.window.tw1_s;
  j["tw2_s"] = o.metrics.window.tw2_s;
  j["min_depth_fraction"] = o.impacts.min_depth_fraction;
  j["Tm_N_m"] = r.grid.Tm_N_m;
  j["ratios"] = r.grid.ratios;
  j["cases"] = nlohmann::json::array();
  for (const MapCase& c : r.cases) j["cases"].push_back(map_case_json(c));
  j["deviations"] = deviations_json(r);
  return j;
}

namespace {

// One JSON object's members, each value's text formed as it is added, written in nlohmann::json's order
// (its std::map sorts the keys) and in json_text(..., 2)'s layout: the text json_text gives the same tree.
// Keys are this file's literals and impact_metrics_json's, which need no escaping.
class ObjectText {
 public:
  void number(const char* key, double v) {
    open(key);
    append_json_number(buf_, v);
  }
  void boolean(const char* key, bool v) {
    open(key);
    buf_ += v ? "true" : "false";
  }
  void scalar(const char* key, const nlohmann::json& v) {
    open(key);
    append_json_text(buf_, v);
  }
  /// A value written by `f(text)` (nested values: the object's level + 1).
  template <class F>
  void nested(const char* key, F&& f) {
    open(key);
    f(buf_);
  }
  /// Empty again, its storage kept (one object serves the impacts of a case in turn).
  void clear() {
    buf_.clear();
    members_.clear();
  }
  /// The object's text, `level` levels deep.
  void write(std::string& out, int level) {
    if (!members_.empty()) members_.back().end = buf_.size();
    std::sort(members_.begin(), members_.end(), [](const Member& a, const Member& b) { return a.key < b.key; });
    out += '{';
    for (std::size_t i = 0; i < members_.size(); ++i) {
      out += i ? ",\n" : "\n";
      out.append(static_cast<std::size_t>(2 * (level + 1)), ' ');
      out += '"';
      out += members_[i].key;
      out += "\": ";
      out.append(buf_, members_[i].at, members_[i].end - members_[i].at);
    }
    out += '\n';
    out.append(static_cast<std::size_t>(2 * level), ' ');
    out += '}';
  }

 private:
  struct Member {
    std::string_view key;
    std::size_t at = 0, end = 0;
  };
  void open(const char* key) {
    if (!members_.empty()) members_.back().end = buf_.size();
    members_.push_back({key, buf_.size(), 0});
  }
  std::string buf_;
  std::vector<Member> members_;
};

// map_case_json(c)'s text as json_text(..., 2) writes it `level` levels deep.
void append_case_text(std::string& out, const MapCase& c, int level) {
  ObjectText o;
  o.scalar("j", c.j);
  o.scalar("k", c.k);
  o.number("Tm_N_m", c.Tm_N_m);
  o.number("dTm_N_m", c.dTm_N_m);
  o.scalar("Q1", c.impacts.Q1);
  o.scalar("primaries", c.impacts.primaries);
  o.scalar("secondaries", c.impacts.secondaries);
  o.scalar("single_sided", c.impacts.single_sided);
  o.scalar("events", c.events);
  if (c.impacts.t_c_s) o.number("t_c_s", *c.impacts.t_c_s);
  if (c.impacts.t_f_s) o.number("t_f_s", *c.impacts.t_f_s);
  o.nested("impacts", [&](std::string& text) {
    const int at = level + 1;
    if (c.impacts.impacts.empty()) {
      text += "[]";
      return;
    }
    text += '[';
    bool first = true;
    ObjectText io;
    for (const Impact& im : c.impacts.impacts) {
      text += first ? "\n" : ",\n";
      first = false;
      text.append(static_cast<std::size_t>(2 * (at + 1)), ' ');
      io.clear();
      io.number("t_s", im.t_s);
      io.number("t_entry_s", im.t_entry_s);
      io.scalar("side", im.side);
      io.scalar("kind", to_string(im.kind));
      io.number("depth_fraction", im.depth_fraction);
      if (!im.label.empty()) {
        io.scalar("label", im.label);
        visit_impact_metrics(c.metrics.at(im.label), [&](const char* key, auto value) {
          if constexpr (std::is_same_v<decltype(value), bool>) io.boolean(key, value);
          else io.number(key, value);
        });
      }
      io.write(text, at + 1);
    }
    text += '\n';
    text.append(static_cast<std::size_t>(2 * at), ' ');
    text += ']';
  });
  o.write(out, level);
}

}  // namespace

void write_map_json(std::ostream& out, const Scene& sc, const MapResult& r, const MapOptions& o) {
  // map_json's members in its (std::map's) order, the cases one at a time, each written straight to text:
  // json_text(map_json, 2) byte for byte (tests/test_output.cpp), without the tree in memory.
  JsonObjectStream s(out);
  s.member("Tm_N_m", r.grid.Tm_N_m);
  s.member("body", sc.model->inertias()[static_cast<std::size_t>(o.metrics.body)].name);
  std::string text;
  s.array_text_member("cases", r.cases.size(), [&](std::size_t i) -> const std::string& {
    text.clear();
    append_case_text(text, r.cases[i], 2);
    return text;
  });
  s.member("deviations", deviations_json(r));
  s.member("element", sc.model->element(o.impacts.element).name);
  s.member("min_depth_fraction", o.impacts.min_depth_fraction);
  s.member("provenance", map_provenance(sc, o));
  s.member("ratios", r.grid.ratios);
  s.member("scene", sc.source);
  s.member("tw1_s", o.metrics.window.tw1_s);
  s.member("tw2_s", o.metrics.window.tw2_s);
  s.end();
}

namespace {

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

std::string appendf_to_string(const char* fmt, double v) {
  std::string s;
  appendf(s, fmt, v);
  return s;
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
void add_figures(OutputDir& out, const Scene& sc, const MapResult& r, const std::string& p, bool plots) {
  const std::string scene = sc.name.empty() ? sc.source : sc.name;
  const std::size_t nk = r.grid.ratios.size();
  std::map<std::string, std::vector<double>> norm;
  for (const char* q : kMetricNames) norm[q] = r.normalised(p, q);
  // The cell of a grid value in Fig. 9: from the midpoint to its next lower value to the midpoint to its
  // next higher one (at an end, as far out as in), so that the cells tile a non-uniform grid.
  const auto cells = [](const std::vector<double>& v, double alone) {
    std::vector<std::pair<double, double>> c(v.size());
    for (std::size_t a = 0; a < v.size(); ++a) {
      double below = -INFINITY, above = INFINITY;
      for (const double x : v) {
        if (x < v[a]) below = std::max(below, x);
        if (x > v[a]) above = std::min(above, x);
      }
      const double lo = std::isfinite(below) ? 0.5 * (v[a] - below) : std::isfinite(above) ? 0.5 * (above - v[a]) : alone;
      const double hi = std::isfinite(above) ? 0.5 * (above - v[a]) : lo;
      c[a] = {v[a] - lo, v[a] + hi};
    }
    return c;
  };
  std::vector<double> x_ratio;
  for (const double k : r.grid.ratios) x_ratio.push_back(-k);
  const auto cell_Tm = cells(r.grid.Tm_N_m, 5.0), cell_ratio = cells(x_ratio, 0.05);
  std::ostringstream dat;
  dat << "# point " << p << ": Tm_N_m dTm_over_Tm normalised Q2 Q3 Q4 Q5 Q6 Q7 Q7*, then the cell's dTm/Tm low, high, Tm_N_m low, high\n";
  for (std::size_t j = 0; j < r.grid.Tm_N_m.size(); ++j) {
    for (std::size_t k = 0; k < nk; ++k) {
      const std::size_t i = j * nk + k;
      dat << num(r.grid.Tm_N_m[j]) << ' ' << num(-r.grid.ratios[k]);
      for (const char* q : kMetricNames) dat << ' ' << num(norm[q][i]);
      dat << ' ' << num(cell_ratio[k].first) << ' ' << num(cell_ratio[k].second) << ' ' << num(cell_Tm[j].first) << ' '
          << num(cell_Tm[j].second) << '\n';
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
    // A heat map per metric (the value in colour, a colour bar of the normalised value 0..1): easier to read
    // than the paper's surfaces, and every grid point is visible.
    gp << "set terminal " << term << "\nset output 'fig9_" << p << "." << ext << "'\n"
       << "set datafile missing 'NaN'\nset multiplot layout 3,2 title "
       << gnuplot_string("Fig. 9: normalised metrics at point " + p + " over the excitation map, scene " + scene)
       << "\nset xlabel 'dTm/Tm'\nset ylabel 'Tm (N m)'\n"
       << "set palette rgbformulae 33,13,10\nset cbrange [0:1]\nset colorbox\nset cblabel 'Q^ (normalised; white: no such point)'\n"
       << "set style fill solid 1.0 noborder\nset autoscale fix\n";
    // One cell per grid point, centred on it (the grid need not be uniform), coloured by its value.
    for (int q = 0; q < 6; ++q)
      gp << "set title '" << titles[q] << "'\nplot '" << data << "' using 2:1:10:11:12:13:" << q + 3 << " with boxxy fc palette notitle, '"
         << data << "' using 2:1 with points pt 7 ps 0.5 lc rgb 'black' notitle\n";
    gp << "unset multiplot\n";
    if (r.grid.Tm_N_m.size() >= 2 && nk >= 2) {  // a surface needs two values of each parameter
      out.add("fig9_" + p + "_" + ext + ".gp", gp.str());
      out.gnuplot("fig9_" + p + "_" + ext + ".gp", {"fig9_" + p + "." + ext});
    }

    std::ostringstream g10;
    g10 << "set terminal " << (ext == "png" ? "pngcairo size 1400,1100 font 'DejaVu Sans,10'" : "svg size 1400,1100 font 'DejaVu Sans,10'")
        << "\nset output 'fig10_" << p << "." << ext << "'\nset datafile missing 'NaN'\n"
        << "set multiplot layout 3,2 title " << gnuplot_string("Fig. 10: normalised metrics at point " + p + " against dTm/Tm, scene " + scene) << "\n"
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

namespace {

// A table as CSV: reals with every digit (NaN where missing), integers, text as it is.
std::string table_csv(const SweepTable& t) {
  std::ostringstream o;
  for (std::size_t c = 0; c < t.columns.size(); ++c) o << (c ? "," : "") << t.columns[c].name;
  o << '\n';
  for (const Row& r : t.rows) {
    for (std::size_t c = 0; c < r.size(); ++c) {
      if (c) o << ',';
      if (const auto* x = std::get_if<double>(&r[c])) o << num(*x);
      else if (const auto* i = std::get_if<std::int64_t>(&r[c])) o << *i;
      else if (const auto* s = std::get_if<std::string>(&r[c])) o << *s;
      else o << "NaN";
    }
    o << '\n';
  }
  return o.str();
}

}  // namespace

MapTables map_tables(const MapResult& r) {
  MapTables t;
  using CT = ColumnType;
  t.q1.columns = {{"j", CT::integer}, {"k", CT::integer}, {"Tm_N_m", CT::real}, {"dTm_N_m", CT::real}, {"Q1", CT::text},
                  {"primaries", CT::integer}, {"secondaries", CT::integer}, {"single_sided", CT::integer}};
  t.metrics.columns = {{"j", CT::integer}, {"k", CT::integer}, {"Tm_N_m", CT::real}, {"dTm_N_m", CT::real}, {"point", CT::text},
                       {"t_s", CT::real}, {"side", CT::integer}, {"kind", CT::text}, {"depth_fraction", CT::real}};
  for (const char* q : {column::kQ2, column::kQ3, column::kQ4, column::kQ5, column::kQ6, column::kQ7, column::kQ7star})
    t.metrics.columns.push_back({q, CT::real});
  t.deviations.columns = {{"point", CT::text}, {"ratio", CT::text}, {"mean_deviation", CT::real}, {"cases", CT::integer}};
  const auto i64 = [](auto v) { return Cell{static_cast<std::int64_t>(v)}; };
  for (const MapCase& c : r.cases) {
    t.q1.rows.push_back({i64(c.j), i64(c.k), c.Tm_N_m, c.dTm_N_m, c.impacts.Q1, i64(c.impacts.primaries), i64(c.impacts.secondaries),
                         i64(c.impacts.single_sided)});
    for (const Impact& im : c.impacts.impacts) {
      if (im.label.empty()) continue;
      const ImpactMetrics& m = c.metrics.at(im.label);
      t.metrics.rows.push_back({i64(c.j), i64(c.k), c.Tm_N_m, c.dTm_N_m, im.label, im.t_s, i64(im.side), std::string(to_string(im.kind)),
                                im.depth_fraction, m.Q2, m.Q3, m.Q4, m.Q5, m.Q6, m.Q7, m.Q7star});
    }
  }
  for (const auto& [p, d] : r.deviations)
    for (const auto& [k, v] : d.value) t.deviations.rows.push_back({p, k, v, i64(d.cases)});
  return t;
}

void add_map_outputs(OutputDir& out, const Scene& sc, const MapResult& r, const MapOptions& o, bool plots, bool hdf5) {
  const nlohmann::json prov = map_provenance(sc, o);
  out.set_provenance(provenance_comment_lines(prov));
  out.add("map.json", json_text(map_json(sc, r, o), 1) + "\n");
  const MapTables t = map_tables(r);
  if (hdf5) {
    out.add("map.h5", hdf5_groups_image({{"q1", t.q1}, {"metrics", t.metrics}, {"deviations", t.deviations}}, provenance_attributes(prov)));
  } else {
    out.add("q1.csv", table_csv(t.q1));
    out.add("metrics.csv", table_csv(t.metrics));
    out.add("deviations.csv", table_csv(t.deviations));
  }
  for (const char* p : kMapPoints) add_figures(out, sc, r, p, plots);
}

std::string map_markdown(const MapResult& r, const std::map<std::string, std::vector<std::string>>* paper) {
  std::string out = "Q1 (rows Tm in N m, columns -dTm/Tm):\n\n| Tm |";
  const std::size_t nk = r.grid.ratios.size();
  for (double k : r.grid.ratios) appendf(out, " %.3f |", k);
  out += "\n|---|";
  for (std::size_t k = 0; k < nk; ++k) out += "---|";
  out += "\n";
  for (std::size_t j = 0; j < r.grid.Tm_N_m.size(); ++j) {
    appendf(out, "| %g |", r.grid.Tm_N_m[j]);
    for (std::size_t k = 0; k < nk; ++k) appendf(out, " %s |", r.cases[j * nk + k].impacts.Q1.c_str());
    out += "\n";
  }
  const char* ratios[] = {"Q5/Q4", "Q6/Q4", "Q6/Q5", "Q7/Q4", "Q7/Q5", "Q7/Q6", "Q7*/Q4", "Q7*/Q5", "Q7*/Q6"};
  for (const auto& [p, t] : r.deviations) {
    const std::vector<std::string>* pv = nullptr;
    if (paper && paper->count(p)) pv = &paper->at(p);
    appendf(out, "\nTable 4, point %s: mean deviation over the %d cases where it occurs\n\n| ratio | clunk |%s\n|---|---|%s\n",
            p.c_str(), t.cases, pv ? " paper |" : "", pv ? "---|" : "");
    for (std::size_t i = 0; i < 9; ++i) {
      auto it = t.value.find(ratios[i]);
      const double v = it == t.value.end() ? NAN : it->second;
      appendf(out, "| %s | %s |", ratios[i], std::isnan(v) ? "-" : (appendf_to_string("%.2f", v)).c_str());
      if (pv && i < pv->size()) appendf(out, " %s |", (*pv)[i].c_str());
      out += "\n";
    }
  }
  return out;
}

std::string map_text(const Scene& sc, const MapResult& r, const MapOptions& o) { return text_of(sc, r, o); }

}  // namespace clunk::cli
