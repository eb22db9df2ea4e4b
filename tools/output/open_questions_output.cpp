// Output of the open-question studies: text, JSON, CSV and gnuplot figures.
#include "output/open_questions_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "clunk/util/number_text.hpp"
#include "clunk/util/json_text.hpp"
#include "output/column_names.hpp"
#include "output/output.hpp"
#include "output/provenance.hpp"

namespace clunk::cli {
namespace {

std::string num(double v) { return std::isfinite(v) ? shortest_number_text(v) : std::string("NaN"); }
nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
const char* direction_name(int d) { return d < 0 ? "tip-out" : "tip-in"; }

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

nlohmann::json summary_json(const ZeroCrossingSummary& s) {
  nlohmann::json bins = nlohmann::json::array();
  for (const PhaseBin& b : s.bins)
    bins.push_back({{"lo_deg", b.lo_deg}, {"hi_deg", b.hi_deg}, {"cases", b.cases}, {"median_Q4_normalised", jnum(b.median_Q4)},
                    {"median_Q7star_normalised", jnum(b.median_Q7star)},
                    {"median_Q7star_cell_normalised", jnum(b.median_Q7star_cell)}, {"median_mode_share_fraction", jnum(b.median_mode_share)}});
  nlohmann::json ramps = nlohmann::json::array();
  for (const RampRow& r : s.ramps)
    ramps.push_back({{"ramp_time_s", r.ramp_time_s}, {"cases", r.cases}, {"mean_phase_deg", jnum(r.mean_phase_deg)},
                     {"median_Q7star_cell_normalised", jnum(r.median_Q7star_cell)}});
  const auto bin = [&](int i) { return i < 0 ? nlohmann::json(nullptr) : nlohmann::json({s.bins[static_cast<std::size_t>(i)].lo_deg, s.bins[static_cast<std::size_t>(i)].hi_deg}); };
  return {{"direction", direction_name(s.direction)}, {"cases", s.cases}, {"with_crossing", s.with_crossing},
          {"with_impact", s.with_impact}, {"phase_bins", bins}, {"ramp_times", ramps}, {"mildest_bin_deg", bin(s.mildest_bin)},
          {"harshest_bin_deg", bin(s.harshest_bin)}, {"ramp_effect_median", jnum(s.ramp_effect_median)},
          {"ramp_effect_max", jnum(s.ramp_effect_max)}, {"corr_log_Q7star_log_rate", jnum(s.corr_log_rate)},
          {"corr_Q7star_cell_cos_phase", jnum(s.corr_cos_phase)}, {"corr_Q7star_cell_sin_phase", jnum(s.corr_sin_phase)},
          {"corr_Q7star_cell_rate_cell", jnum(s.corr_cell_rate)}, {"gap_time_min_s", s.gap_time_min_s},
          {"gap_time_median_s", s.gap_time_median_s}, {"gap_time_max_s", s.gap_time_max_s}};
}

std::vector<int> directions_of(const ZeroCrossingMap& m) {
  std::vector<int> d;
  if (m.grid.tip_out) d.push_back(-1);
  if (m.grid.tip_in) d.push_back(1);
  return d;
}

}  // namespace

nlohmann::json zero_crossing_json(const ZeroCrossingRun& run, const ZeroCrossingMap& map, bool with_cases) {
  nlohmann::json j{{"provenance", run.provenance}, {"scene", run.scene}, {"element", run.element}, {"body", run.body}, {"mode", run.mode},
                   {"mode_f_n_Hz", map.mode_f_Hz}, {"mode_zeta", map.mode_zeta}, {"ta_s", run.ta_s},
                   {"Tm_N_m", map.grid.Tm_N_m}, {"ratios", map.grid.ratios}, {"ramp_times_s", map.grid.ramp_times_s},
                   {"phase_definition", "arg(-s z): z the lowest mode's transient phasor in the element twist, s the crossing direction; "
                                        "0 = mode at its extreme on the side being left, +90 = moving with the crossing, "
                                        "180 = at its extreme on the side entered, -90 = moving against it"}};
  j["summary"] = nlohmann::json::array();
  for (int d : directions_of(map)) j["summary"].push_back(summary_json(summarise(map, d)));
  if (!with_cases) return j;
  j["cases"] = nlohmann::json::array();
  for (const ZeroCrossingCase& c : map.cases) {
    nlohmann::json cj{{"direction", direction_name(c.direction)}, {"Tm_N_m", c.Tm_N_m}, {"dTm_N_m", c.dTm_N_m},
                      {"ramp_time_s", c.ramp_time_s}, {"events", c.events}};
    if (c.crossing)
      cj["crossing"] = {{"t_s", c.crossing->t_s}, {"direction", c.crossing->direction}, {"phase_deg", c.crossing->phase_deg},
                        {"amplitude_rad", c.crossing->amplitude_rad}, {"psi_dot_rad_s", c.crossing->psi_dot_rad_s},
                        {"mode_psi_dot_rad_s", c.crossing->mode_psi_dot_rad_s}, {"during_ramp", c.crossing->during_ramp}};
    if (c.d) {
      cj["d"] = {{"t_s", c.d->t_s}, {"side", c.d->side}};
      cj["d"].update(impact_metrics_json(*c.metrics));
    }
    j["cases"].push_back(cj);
  }
  return j;
}

std::string zero_crossing_text(const ZeroCrossingRun& run, const ZeroCrossingMap& map) {
  std::ostringstream o;
  o << "zero-crossing study: scene " << run.scene << ", clearance " << run.element << ", body " << run.body << ", mode "
    << run.mode << " (" << fmt("%.4f", map.mode_f_Hz) << " Hz, zeta " << fmt("%.4f", map.mode_zeta) << ")\n"
    << "grid: " << map.grid.Tm_N_m.size() << " |Tm| x " << map.grid.ratios.size() << " ratios x " << map.grid.ramp_times_s.size()
    << " ramp times = " << map.cases.size() << " cases\n";
  for (int d : directions_of(map)) {
    const ZeroCrossingSummary s = summarise(map, d);
    o << "\n" << direction_name(d) << ": " << s.cases << " cases, " << s.with_crossing << " with a linear zero crossing, "
      << s.with_impact << " with a primary impact d\n"
      << "  (^: normalised by the direction's largest value; ^cell: by the largest of its (|Tm|, r) cell over the ramp times)\n"
      << "  phase bin (deg)   cases   median |Q4|^   median Q7*^   median Q7*^cell   mode's share of psi_dot\n";
    for (const PhaseBin& b : s.bins) {
      char line[200];
      std::snprintf(line, sizeof line, "  [%4.0f, %4.0f)  %7d   %12.3f   %11.3f   %15.3f   %23.3f\n", b.lo_deg, b.hi_deg, b.cases, b.median_Q4,
                    b.median_Q7star, b.median_Q7star_cell, b.median_mode_share);
      o << line;
    }
    o << "  ramp time (ms)   cases   mean phase (deg)   median Q7*^cell\n";
    for (const RampRow& r : s.ramps) {
      char line[128];
      std::snprintf(line, sizeof line, "  %14.2f  %6d   %16.1f   %15.3f\n", 1e3 * r.ramp_time_s, r.cases, r.mean_phase_deg, r.median_Q7star_cell);
      o << line;
    }
    const auto bin = [&](int i) {
      return i < 0 ? std::string("none") : "[" + fmt("%.0f", s.bins[static_cast<std::size_t>(i)].lo_deg) + ", " +
                                                fmt("%.0f", s.bins[static_cast<std::size_t>(i)].hi_deg) + ") deg";
    };
    o << "  mildest phase bin " << bin(s.mildest_bin) << ", harshest " << bin(s.harshest_bin) << "\n"
      << "  ramp time: Q7* max/min over the ramp times of a (Tm, ratio) cell: median " << fmt("%.3f", s.ramp_effect_median)
      << ", largest " << fmt("%.3f", s.ramp_effect_max) << "\n"
      << "  correlation of log Q7* with log |psi_dot| at the crossing: " << fmt("%.3f", s.corr_log_rate)
      << "; of Q7* with |psi_dot|, both / their cell's largest: " << fmt("%.3f", s.corr_cell_rate) << "\n"
      << "  time the clearance adds, t_d - t0: " << fmt("%.2f", 1e3 * s.gap_time_min_s) << " to " << fmt("%.2f", 1e3 * s.gap_time_max_s)
      << " ms, median " << fmt("%.2f", 1e3 * s.gap_time_median_s) << " ms\n"
      << "  correlation of Q7* / cell max with cos(phase): " << fmt("%.3f", s.corr_cos_phase) << ", with sin(phase): "
      << fmt("%.3f", s.corr_sin_phase) << "\n";
  }
  return o.str();
}

void add_zero_crossing_outputs(OutputDir& out, const ZeroCrossingRun& run, const ZeroCrossingMap& map, bool plots) {
  out.set_provenance(provenance_comment_lines(run.provenance));
  out.add("zero_crossing.json", json_text(zero_crossing_json(run, map, true), -1) + "\n");
  std::ostringstream csv;
  // The twist and its rates are the study element's (column_names.hpp: psi_dot_k23_rad_s).
  csv << "direction,Tm_N_m,dTm_N_m,ratio,ramp_time_s,t_zero_s,zero_direction,phase_deg,amplitude_" << run.element << "_rad,"
      << column::psi_dot(run.element) << ",mode_" << column::psi_dot(run.element)
      << ",during_ramp,t_d_s,side_d,Q2_J,Q3_rad_s2,Q4_rad_s,Q5_N_m,Q6_rad_s2,Q7_rad2_s4,Q7star_rad_s2\n";
  for (const ZeroCrossingCase& c : map.cases) {
    csv << direction_name(c.direction) << ',' << num(c.Tm_N_m) << ',' << num(c.dTm_N_m) << ',' << num(-c.dTm_N_m / c.Tm_N_m) << ','
        << num(c.ramp_time_s) << ',';
    if (c.crossing)
      csv << num(c.crossing->t_s) << ',' << c.crossing->direction << ',' << num(c.crossing->phase_deg) << ','
          << num(c.crossing->amplitude_rad) << ',' << num(c.crossing->psi_dot_rad_s) << ',' << num(c.crossing->mode_psi_dot_rad_s)
          << ',' << (c.crossing->during_ramp ? 1 : 0) << ',';
    else
      csv << ",,,,,,,";
    if (c.metrics)
      csv << num(c.d->t_s) << ',' << int(c.d->side) << ',' << num(c.metrics->Q2) << ',' << num(c.metrics->Q3) << ','
          << num(c.metrics->Q4) << ',' << num(c.metrics->Q5) << ',' << num(c.metrics->Q6) << ',' << num(c.metrics->Q7) << ','
          << num(c.metrics->Q7star) << '\n';
    else
      csv << ",,,,,,,,\n";
  }
  out.add("cases.csv", csv.str());
  std::ostringstream bins;
  bins << "direction,phase_lo_deg,phase_hi_deg,cases,median_Q4_normalised,median_Q7star_normalised,median_Q7star_cell_normalised\n";
  const std::size_t nT = map.grid.Tm_N_m.size(), nr = map.grid.ratios.size(), nt = map.grid.ramp_times_s.size();
  for (int d : directions_of(map)) {
    const ZeroCrossingSummary s = summarise(map, d);
    for (const PhaseBin& b : s.bins)
      bins << direction_name(d) << ',' << num(b.lo_deg) << ',' << num(b.hi_deg) << ',' << b.cases << ',' << num(b.median_Q4) << ','
           << num(b.median_Q7star) << ',' << num(b.median_Q7star_cell) << '\n';
    // gnuplot data: every case of the direction, normalised by the direction's largest |value|
    std::vector<const ZeroCrossingCase*> cs;
    for (const ZeroCrossingCase& c : map.cases)
      if (c.direction == d) cs.push_back(&c);
    double mx[4] = {0, 0, 0, 0};
    for (const ZeroCrossingCase* c : cs)
      if (c->metrics) {
        mx[0] = std::max(mx[0], std::abs(c->metrics->Q4));
        mx[1] = std::max(mx[1], std::abs(c->metrics->Q5));
        mx[2] = std::max(mx[2], std::abs(c->metrics->Q6));
        mx[3] = std::max(mx[3], std::abs(c->metrics->Q7star));
      }
    const auto norm = [&](const ZeroCrossingCase* c, int q) {
      if (!c->metrics || !c->crossing) return std::numeric_limits<double>::quiet_NaN();
      const double v[4] = {c->metrics->Q4, c->metrics->Q5, c->metrics->Q6, c->metrics->Q7star};
      return mx[q] > 0 ? std::abs(v[q]) / mx[q] : 0.0;
    };
    const std::string tag = direction_name(d);
    std::ostringstream dat, bdat, slice_rt, slice_tm;
    // Q7* by the largest of its (|Tm|, r) cell over the ramp times (the summary's ^cell)
    std::vector<double> cell_max(nT * nr, 0.0);
    for (std::size_t i = 0; i < cs.size(); ++i)
      if (cs[i]->metrics) cell_max[i / nt] = std::max(cell_max[i / nt], cs[i]->metrics->Q7star);
    dat << "# |Tm|_N_m ratio ramp_ms phase_deg |Q4|^ |Q5|^ Q6^ Q7*^ Q7*^cell |psi_dot(t0)|_rad_s Q7*_rad_s2\n";
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const ZeroCrossingCase* c = cs[i];
      if (!c->metrics || !c->crossing) continue;
      dat << num(std::abs(c->Tm_N_m)) << ' ' << num(-c->dTm_N_m / c->Tm_N_m) << ' ' << num(1e3 * c->ramp_time_s) << ' '
          << num(c->crossing->phase_deg);
      for (int q = 0; q < 4; ++q) dat << ' ' << num(norm(c, q));
      dat << ' ' << num(cell_max[i / nt] > 0 ? c->metrics->Q7star / cell_max[i / nt] : 0.0) << ' '
          << num(std::abs(c->crossing->psi_dot_rad_s)) << ' ' << num(c->metrics->Q7star) << '\n';
    }
    bdat << "# phase_centre_deg median_|Q4|^ median_Q7*^ median_Q7*^cell\n";
    for (const PhaseBin& b : s.bins)
      bdat << num(0.5 * (b.lo_deg + b.hi_deg)) << ' ' << num(b.median_Q4) << ' ' << num(b.median_Q7star) << ' ' << num(b.median_Q7star_cell) << '\n';
    const std::size_t mT = nT / 2, mt = nt / 2;
    slice_rt << "# |Tm| = " << num(map.grid.Tm_N_m[mT]) << " N m: ramp_ms ratio phase_deg Q7*^\n";
    for (std::size_t ir = 0; ir < nr; ++ir)
      for (std::size_t it = 0; it < nt; ++it) {
        const ZeroCrossingCase* c = cs[(mT * nr + ir) * nt + it];
        slice_rt << num(1e3 * c->ramp_time_s) << ' ' << num(map.grid.ratios[ir]) << ' '
                 << num(c->crossing && c->metrics ? c->crossing->phase_deg : std::numeric_limits<double>::quiet_NaN()) << ' '
                 << num(norm(c, 3)) << '\n';
      }
    slice_tm << "# ramp time = " << num(1e3 * map.grid.ramp_times_s[mt]) << " ms: ratio |Tm|_N_m phase_deg Q7*^\n";
    for (std::size_t iT = 0; iT < nT; ++iT)
      for (std::size_t ir = 0; ir < nr; ++ir) {
        const ZeroCrossingCase* c = cs[(iT * nr + ir) * nt + mt];
        slice_tm << num(map.grid.ratios[ir]) << ' ' << num(map.grid.Tm_N_m[iT]) << ' '
                 << num(c->crossing && c->metrics ? c->crossing->phase_deg : std::numeric_limits<double>::quiet_NaN()) << ' '
                 << num(norm(c, 3)) << '\n';
      }
    out.add("zc_" + tag + ".dat", dat.str());
    out.add("zc_" + tag + "_bins.dat", bdat.str());
    out.add("zc_" + tag + "_ramp_slice.dat", slice_rt.str());
    out.add("zc_" + tag + "_tm_slice.dat", slice_tm.str());
    if (!plots) continue;
    for (const std::string ext : {"png", "svg"}) {
      const std::string term = ext == "png" ? "pngcairo" : "svg";
      std::ostringstream gp;
      gp << "set terminal " << term << " size 1800,1000 font 'DejaVu Sans,10' noenhanced\nset output 'zc_severity_" << tag << "." << ext << "'\n"
         << "set multiplot layout 2,3 title " << gnuplot_string(
                "First primary impact d against the phase of mode " + std::to_string(run.mode) + " (" + fmt("%.2f", map.mode_f_Hz) +
                " Hz) at the linear zero crossing, " + tag + " (" + run.element + ", body " + run.body + ")")
         << "\nset xrange [-180:180]\nset xtics 45\nset xlabel 'phase at the linear zero crossing (deg)'\n"
         << "set palette rgb 33,13,10\nset cblabel 'ramp time tb - ta (ms)'\nset yrange [0:1.05]\n";
      const char* names[4] = {"|Q4|^ velocity rise", "|Q5|^ torque rise", "Q6^ peak-to-peak acceleration", "Q7*^ windowed RMS acceleration"};
      for (int q = 0; q < 4; ++q)
        gp << "set title '" << names[q] << "'\nset ylabel 'normalised'\nplot 'zc_" << tag << ".dat' using 4:" << 5 + q
           << ":3 with points pt 7 ps 0.25 lc palette notitle" << (q == 0 || q == 3 ? ", 'zc_" + tag + "_bins.dat' using 1:" +
                                                                                   std::to_string(q == 0 ? 2 : 3) +
                                                                                   " with linespoints lw 2 lc 'black' title 'median per 30 deg'"
                                                                             : std::string())
           << "\n";
      gp << "set title 'Q7*^cell: Q7* / the largest of its (|Tm|, r) cell'\nplot 'zc_" << tag
         << ".dat' using 4:9:3 with points pt 7 ps 0.25 lc palette notitle, 'zc_" << tag
         << "_bins.dat' using 1:4 with linespoints lw 2 lc 'black' title 'median per 30 deg'\n"
         << "set title 'Q7* against the crossing rate of the linear reference'\nset logscale xy\nset autoscale xy\n"
         << "set xlabel '|psi_dot(t0)| of the linear reference (rad/s)'\nset ylabel 'Q7* at d (rad/s^2)'\nset xtics auto\n"
         << "set cblabel 'phase (deg)'\nset cbrange [-180:180]\nset palette model HSV defined (0 0 1 1, 1 1 1 1)\nplot 'zc_" << tag
         << ".dat' using 10:11:4 with points pt 7 ps 0.25 lc palette notitle\nunset multiplot\n";
      out.add("zc_severity_" + tag + "_" + ext + ".gp", gp.str());
      out.gnuplot("zc_severity_" + tag + "_" + ext + ".gp", {"zc_severity_" + tag + "." + ext});
      if (nr < 2 || nt < 2 || nT < 2) continue;  // heat maps need two values of each axis
      std::ostringstream hm;
      hm << "set terminal " << term << " size 1400,1000 font 'DejaVu Sans,10' noenhanced\nset output 'zc_map_" << tag << "." << ext << "'\n"
         << "set multiplot layout 2,2 title " << gnuplot_string("Zero-crossing map, " + tag + ": phase of mode " + std::to_string(run.mode) +
                                                                " and Q7*^ at d")
         << "\nset view map\nunset key\n";
      const std::string rt = "zc_" + tag + "_ramp_slice.dat", tm = "zc_" + tag + "_tm_slice.dat";
      const std::string rt_title = "|Tm| = " + fmt("%.1f", map.grid.Tm_N_m[mT]) + " N m",
                        tm_title = "ramp time " + fmt("%.1f", 1e3 * map.grid.ramp_times_s[mt]) + " ms";
      hm << "set palette model HSV defined (0 0 1 1, 1 1 1 1)\nset cbrange [-180:180]\nset cblabel 'phase (deg)'\n"
         << "set xlabel 'ramp time tb - ta (ms)'\nset ylabel 'ratio r (dTm = -r Tm)'\nset title " << gnuplot_string("phase, " + rt_title)
         << "\nplot '" << rt << "' using 1:2:3 with image\n"
         << "set palette model RGB defined (0 '#ffffcc', 0.25 '#fed976', 0.5 '#fd8d3c', 0.75 '#e31a1c', 1 '#800026')\nset cbrange [0:1]\nset cblabel 'Q7*^'\nset title " << gnuplot_string("Q7*^ at d, " + rt_title)
         << "\nplot '" << rt << "' using 1:2:4 with image\n"
         << "set palette model HSV defined (0 0 1 1, 1 1 1 1)\nset cbrange [-180:180]\nset cblabel 'phase (deg)'\n"
         << "set xlabel 'ratio r (dTm = -r Tm)'\nset ylabel '|Tm| (N m)'\nset title " << gnuplot_string("phase, " + tm_title)
         << "\nplot '" << tm << "' using 1:2:3 with image\n"
         << "set palette model RGB defined (0 '#ffffcc', 0.25 '#fed976', 0.5 '#fd8d3c', 0.75 '#e31a1c', 1 '#800026')\nset cbrange [0:1]\nset cblabel 'Q7*^'\nset title " << gnuplot_string("Q7*^ at d, " + tm_title)
         << "\nplot '" << tm << "' using 1:2:4 with image\nunset multiplot\n";
      out.add("zc_map_" + tag + "_" + ext + ".gp", hm.str());
      out.gnuplot("zc_map_" + tag + "_" + ext + ".gp", {"zc_map_" + tag + "." + ext});
    }
  }
  out.add("phase_bins.csv", bins.str());
}

nlohmann::json clearance_location_json(const ClearanceLocationRun& run, const Model& model, const ClearanceLocationResult& r,
                                       bool with_cases) {
  nlohmann::json j{{"provenance", run.provenance}, {"scene", run.scene}, {"body", run.body}, {"Tm_N_m", r.grid.Tm_N_m}, {"ratios", r.grid.ratios}};
  j["placements"] = nlohmann::json::array();
  for (std::size_t rank = 0; rank < r.ranking.size(); ++rank) {
    const PlacementResult& p = r.placements[r.ranking[rank]];
    nlohmann::json pj{{"rank", rank + 1}, {"placement", p.name}, {"cases", p.cases.size()}, {"with_impact", p.with_impact},
                      {"mean_abs_Q4_rad_s", p.mean_abs_Q4}, {"mean_abs_Q5_N_m", p.mean_abs_Q5}, {"mean_Q6_rad_s2", p.mean_Q6},
                      {"mean_Q7star_rad_s2", p.mean_Q7star}, {"max_Q7star_rad_s2", p.max_Q7star}, {"mean_t_d_s", p.mean_t_d_s}};
    nlohmann::json q1;
    nlohmann::json first;
    for (std::size_t i = 0; i < p.elements.size(); ++i) {
      q1[model.element(p.elements[i]).name] = p.Q1_counts[i];
      first[model.element(p.elements[i]).name] = p.first_counts[i];
    }
    pj["Q1"] = q1;
    pj["first_impact_at"] = first;
    if (with_cases) {
      pj["map"] = nlohmann::json::array();
      for (const LocationCase& c : p.cases) {
        nlohmann::json cj{{"Tm_N_m", c.Tm_N_m}, {"dTm_N_m", c.dTm_N_m}, {"Q1", c.Q1}, {"events", c.events}};
        if (c.d) {
          cj["first_impact"] = {{"element", model.element(p.elements[static_cast<std::size_t>(*c.first)]).name}, {"t_s", c.d->t_s}, {"side", c.d->side}};
          cj["first_impact"].update(impact_metrics_json(*c.metrics));
        }
        pj["map"].push_back(cj);
      }
    }
    j["placements"].push_back(pj);
  }
  return j;
}

namespace {

std::string q1_text(const std::map<std::string, int>& counts) {
  std::string s;
  for (const char* k : {"0", "S(1)", "S(m)", "D(1)", "D(m)"}) {
    auto it = counts.find(k);
    if (it == counts.end()) continue;
    if (!s.empty()) s += ' ';
    s.append(k).append("x").append(std::to_string(it->second));
  }
  return s;
}

}  // namespace

std::string clearance_location_text(const ClearanceLocationRun& run, const ClearanceLocationResult& r) {
  std::ostringstream o;
  o << "clearance-location study: scene " << run.scene << ", body of interest " << run.body << ", map " << r.grid.Tm_N_m.size()
    << " Tm x " << r.grid.ratios.size() << " ratios per placement\n"
    << "rank  placement   impacts  mean|Q4| rad/s  mean|Q5| N m  mean Q6 rad/s2  mean Q7* rad/s2  max Q7* rad/s2  mean t_d s  Q1 per clearance\n";
  for (std::size_t rank = 0; rank < r.ranking.size(); ++rank) {
    const PlacementResult& p = r.placements[r.ranking[rank]];
    char line[256];
    std::snprintf(line, sizeof line, "%4zu  %-10s  %3d/%-3zu  %14.4g  %12.4g  %14.4g  %15.4g  %14.4g  %10.5f  ", rank + 1,
                  p.name.c_str(), p.with_impact, p.cases.size(), p.mean_abs_Q4, p.mean_abs_Q5, p.mean_Q6, p.mean_Q7star,
                  p.max_Q7star, p.mean_t_d_s);
    o << line;
    std::string sep;
    std::size_t start = 0;
    for (std::size_t i = 0; i < p.Q1_counts.size(); ++i) {
      const std::size_t plus = p.name.find('+', start);
      const std::string el = p.name.substr(start, plus == std::string::npos ? std::string::npos : plus - start);
      start = plus == std::string::npos ? p.name.size() : plus + 1;
      o << sep << el << ": " << q1_text(p.Q1_counts[i]);
      if (p.elements.size() > 1) o << ", first impact " << p.first_counts[i];
      sep = "; ";
    }
    o << '\n';
  }
  return o.str();
}

void add_clearance_location_outputs(OutputDir& out, const ClearanceLocationRun& run, const Model& model,
                                    const ClearanceLocationResult& r, bool plots) {
  out.set_provenance(provenance_comment_lines(run.provenance));
  out.add("clearance_location.json", json_text(clearance_location_json(run, model, r, true), 1) + "\n");
  std::ostringstream rank, cases, dat;
  rank << "rank,placement,cases,with_impact,mean_abs_Q4_rad_s,mean_abs_Q5_N_m,mean_Q6_rad_s2,mean_Q7star_rad_s2,max_Q7star_rad_s2,"
          "mean_t_d_s\n";
  dat << "# rank placement mean_Q7* max_Q7* mean_|Q5| impact_fraction\n";
  for (std::size_t i = 0; i < r.ranking.size(); ++i) {
    const PlacementResult& p = r.placements[r.ranking[i]];
    rank << i + 1 << ',' << p.name << ',' << p.cases.size() << ',' << p.with_impact << ',' << num(p.mean_abs_Q4) << ','
         << num(p.mean_abs_Q5) << ',' << num(p.mean_Q6) << ',' << num(p.mean_Q7star) << ',' << num(p.max_Q7star) << ','
         << num(p.mean_t_d_s) << '\n';
    dat << i + 1 << " \"" << p.name << "\" " << num(p.mean_Q7star) << ' ' << num(p.max_Q7star) << ' ' << num(p.mean_abs_Q5) << ' '
        << num(static_cast<double>(p.with_impact) / static_cast<double>(p.cases.size())) << '\n';
  }
  cases << "placement,Tm_N_m,dTm_N_m,Q1,first_element,t_d_s,Q2_J,Q3_rad_s2,Q4_rad_s,Q5_N_m,Q6_rad_s2,Q7_rad2_s4,Q7star_rad_s2\n";
  for (const PlacementResult& p : r.placements)
    for (const LocationCase& c : p.cases) {
      std::string q1;
      for (const std::string& q : c.Q1) q1 += (q1.empty() ? "" : "/") + q;
      cases << p.name << ',' << num(c.Tm_N_m) << ',' << num(c.dTm_N_m) << ',' << q1 << ',';
      if (c.d)
        cases << model.element(p.elements[static_cast<std::size_t>(*c.first)]).name << ',' << num(c.d->t_s) << ',' << num(c.metrics->Q2)
              << ',' << num(c.metrics->Q3) << ',' << num(c.metrics->Q4) << ',' << num(c.metrics->Q5) << ',' << num(c.metrics->Q6)
              << ',' << num(c.metrics->Q7) << ',' << num(c.metrics->Q7star) << '\n';
      else
        cases << ",,,,,,,,\n";
    }
  out.add("ranking.csv", rank.str());
  out.add("cases.csv", cases.str());
  out.add("location_ranking.dat", dat.str());
  if (!plots) return;
  for (const std::string ext : {"png", "svg"}) {
    std::ostringstream gp;
    gp << "set terminal " << (ext == "png" ? "pngcairo" : "svg") << " size 1400,1100 font 'DejaVu Sans,10'\nset output 'location_ranking."
       << ext << "'\nset datafile missing 'NaN'\nset multiplot layout 3,1 title "
       << gnuplot_string("Clearance placements ranked by mean Q7* at the first impact (body " + run.body + ")")
       << "\nset style fill solid 0.6 border -1\nset boxwidth 0.7\nset xtics rotate by -40 scale 0\nunset key\nset grid ytics\n"
       << "set yrange [0:*]\nset title 'Q7* at the first impact: mean (bars) and largest (points) over the map'\nset ylabel 'Q7* (rad/s^2)'\n"
       << "plot 'location_ranking.dat' using 1:3:xtic(2) with boxes lc rgb '#4060c0', '' using 1:4 with points pt 7 ps 1.2 lc rgb '#c03030'\n"
       << "set title 'mean |Q5| (torque rise of the impacting element)'\nset ylabel '|Q5| (N m)'\n"
       << "plot 'location_ranking.dat' using 1:5:xtic(2) with boxes lc rgb '#40a060'\n"
       << "set title 'fraction of the map with a primary impact'\nset ylabel 'fraction'\nset yrange [0:1.05]\n"
       << "plot 'location_ranking.dat' using 1:6:xtic(2) with boxes lc rgb '#909090'\nunset multiplot\n";
    out.add("location_ranking_" + ext + ".gp", gp.str());
    out.gnuplot("location_ranking_" + ext + ".gp", {"location_ranking." + ext});
  }
}

}  // namespace clunk::cli
