#include "clunk/util/number_text.hpp"
#include "output/studies_output.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "clunk/metrics/impacts.hpp"
#include "output/column_names.hpp"
#include "clunk/metrics/signals.hpp"
#include "clunk/scene/scene_writer.hpp"

namespace clunk::cli {
namespace {
// Table 5 of the paper: psi_hat (rad), gamma and gamma* (deg), as printed (the text keeps the paper's digits).
const char* const kPaperPsiHatText[] = {"-1.219e-3", "-1.204e-3", "-1.189e-3", "-1.175e-3", "-1.162e-3", "-1.149e-3",
                                        "-1.138e-3", "-1.128e-3", "-1.119e-3", "-1.110e-3", "-1.103e-3"};
const char* const kPaperGammaText[] = {"0.0229", "0.0286", "0.0379", "0.0572", "0.1140", "90.0",
                                       "179.8888", "179.9431", "179.9621", "179.9716", "179.9772"};
const char* const kPaperGammaStarText[] = {"49.0", "55.2", "62.4", "70.9", "80.1", "90.0", "100.1", "109.2", "117.6", "124.9", "131.1"};
// Eleven distinct colours (Fig. 15 has eleven cases; gnuplot's default cycle repeats after eight).
const char* const kCaseColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                                    "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#000000"};
}  // namespace

std::string scene_label(const Scene& scene) { return scene.name.empty() ? scene.source : scene.name; }

bool is_paper_table5(const Scene& scene, const std::vector<ControlledCase>& cases, const ControlledOptions& opt) {
  const std::vector<ControlledCase> t5 = table5_cases();
  const ControlledOptions def;
  if (cases.size() != t5.size() || opt.element != def.element || opt.impact_velocity_rad_s != def.impact_velocity_rad_s) return false;
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (cases[i].alpha_rad != t5[i].alpha_rad || cases[i].beta_rad_s != t5[i].beta_rad_s) return false;
  return scene_to_toml(scene) == scene_to_toml(paper_scene());
}

std::string gnuplot_terminal(const std::string& ext, int w, int h) {
  return (ext == "png" ? "set terminal pngcairo size " : "set terminal svg size ") + std::to_string(w) + "," +
         std::to_string(h) + " font 'DejaVu Sans,10' noenhanced\n";
}

void add_time_plot(OutputDir& out, const std::string& name, const std::string& title, const std::function<State(double)>& state,
                   double t0, double t1, int n, const std::vector<Panel>& panels) {
  std::ostringstream d;
  d << "t_s";
  for (const Panel& p : panels)
    for (const std::string& c : p.columns) d << ',' << c;
  d << '\n';
  for (int i = 0; i <= n; ++i) {
    const double t = t0 + (t1 - t0) * i / n;
    const State s = state(t);
    d << shortest_number_text(t);
    for (const Panel& p : panels)
      for (double v : p.values(s, t)) d << ',' << shortest_number_text(v);
    d << '\n';
  }
  out.add(name + ".csv", d.str());
  for (const std::string ext : {"png", "svg"}) {
    std::ostringstream g;
    g << gnuplot_terminal(ext, 1100, 260 * static_cast<int>(panels.size()) + 60) << "set output " << gnuplot_string(name + "." + ext)
      << "\nset datafile separator ','\nset multiplot layout " << panels.size() << ",1 title " << gnuplot_string(title)
      << "\nset grid\nset key outside right width 2\nset lmargin 12\nset rmargin 22\n";
    int col = 2;
    for (std::size_t k = 0; k < panels.size(); ++k) {
      g << "set ylabel " << gnuplot_string(panels[k].ylabel) << "\n" << (k + 1 == panels.size() ? "set xlabel 't (s)'\n" : "unset xlabel\n");
      const double h = panels[k].band_half_width;
      if (h > 0.0) g << "set object 1 rect from graph 0, first " << -h << " to graph 1, first " << h << " fc rgb '#e8e8e8' fs solid behind\n";
      else g << "unset object 1\n";
      g << "plot ";
      for (std::size_t c = 0; c < panels[k].curves.size(); ++c, ++col)
        g << (c ? ", " : "") << gnuplot_string(name + ".csv") << " every ::1 using 1:" << col << " with lines title "
          << gnuplot_string(panels[k].curves[c]);
      if (h > 0.0) g << ", " << h << " with lines lc rgb '#555555' dt 2 title '+-delta/2', " << -h << " with lines lc rgb '#555555' dt 2 notitle";
      g << '\n';
    }
    g << "unset multiplot\n";
    out.add(name + "_" + ext + ".gp", g.str());
    out.gnuplot(name + "_" + ext + ".gp", {name + "." + ext});
  }
}

nlohmann::json controlled_json(const std::vector<ControlledResult>& rows, double half) {
  nlohmann::json j = nlohmann::json::array();
  for (const ControlledResult& r : rows)
    j.push_back({{"alpha_rad", r.input.alpha_rad}, {"beta_rad_s", r.input.beta_rad_s}, {"psi_ddot0_rad_s2", r.psi_ddot0_rad_s2},
                 {"Te_N_m", r.Te_N_m}, {"impacted", r.impacted}, {"t_impact_s", r.t_impact_s},
                 {"impact_velocity_rad_s", r.impact_velocity_rad_s}, {"psi_ddot_impact_rad_s2", r.psi_ddot_impact_rad_s2},
                 {"gamma_deg", r.gamma_deg}, {"gamma_star_deg", r.gamma_star_deg}, {"psi_hat_rad", r.psi_hat_rad},
                 {"psi_hat_from_far_boundary_rad", r.psi_hat_rad - half}, {"t_psi_hat_s", r.t_psi_hat_s}});
  return j;
}

std::string controlled_table(const std::vector<ControlledResult>& rows, double half, bool paper) {
  std::ostringstream o;
  char buf[400];
  o << "| case | alpha (rad) | beta (rad/s) | psi_ddot(0) (rad/s^2) | Te (N m) | impact velocity (rad/s) | psi_hat (rad) | "
    << (paper ? "psi_hat - delta/2 (rad) [paper psi_hat] | gamma (deg) [paper] | gamma* (deg) [paper] |\n"
              : "psi_hat - delta/2 (rad) | gamma (deg) | gamma* (deg) |\n")
    << "|---|---|---|---|---|---|---|---|---|---|\n";
  const auto bracket = [&](const char* const* v, std::size_t i) { return paper ? std::string(" [") + v[i] + "]" : std::string(); };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ControlledResult& r = rows[i];
    // clunk's values to the digits Table 5 prints (psi_hat 4 significant, gamma 4 decimals, gamma* 1).
    std::snprintf(buf, sizeof buf, "| %zu | %.3e | %.3f | %.0f | %.0f | %.5f | %.3e | %.3e%s | %.4f%s | %.1f%s |\n", i + 1,
                  r.input.alpha_rad, r.input.beta_rad_s, r.psi_ddot0_rad_s2, r.Te_N_m, r.impact_velocity_rad_s, r.psi_hat_rad,
                  r.psi_hat_rad - half, bracket(kPaperPsiHatText, i).c_str(), r.gamma_deg, bracket(kPaperGammaText, i).c_str(),
                  r.gamma_star_deg, bracket(kPaperGammaStarText, i).c_str());
    o << buf;
  }
  return o.str();
}

void add_controlled_figures(OutputDir& out, const Scene& scene, const std::vector<ControlledResult>& rows,
                            const ControlledOptions& opt, bool paper) {
  const double half = 0.5 * scene.model->element(opt.element).clearance_rad;
  std::ostringstream traj, pts;
  const std::string& el = scene.model->element(opt.element).name;
  traj << "# case t_s " << column::psi(el) << ' ' << column::psi_dot(el) << " (blocks separated by two blank lines)\n";
  pts << "case,psi_ddot0_" << el << "_rad_s2,psi_hat_" << el << "_rad,gamma_deg,gamma_star_deg,psi_dot_impact_" << el << "_rad_s\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (const auto& p : rows[i].trajectory) traj << i + 1 << ' ' << shortest_number_text(p[0]) << ' ' << shortest_number_text(p[1]) << ' ' << shortest_number_text(p[2]) << '\n';
    traj << "\n\n";
    pts << i + 1 << ',' << shortest_number_text(rows[i].psi_ddot0_rad_s2) << ',' << shortest_number_text(rows[i].psi_hat_rad) << ',' << shortest_number_text(rows[i].gamma_deg)
        << ',' << shortest_number_text(rows[i].gamma_star_deg) << ',' << shortest_number_text(rows[i].impact_velocity_rad_s) << '\n';
  }
  out.add("controlled_trajectories.dat", traj.str());
  out.add("controlled.csv", pts.str());
  if (paper) {  // Table 5's psi_hat, from the far boundary in the paper: + delta/2 puts it on clunk's axis
    std::ostringstream p;
    p << "case," << "psi_ddot0_" << el << "_rad_s2," << column::psi_hat(el) << '\n';
    for (std::size_t i = 0; i < rows.size(); ++i)
      p << i + 1 << ',' << shortest_number_text(rows[i].psi_ddot0_rad_s2) << ',' << shortest_number_text(std::stod(kPaperPsiHatText[i]) + half) << '\n';
    out.add("fig16_paper.csv", p.str());
  }
  const std::string label = scene_label(scene);
  for (const std::string ext : {"png", "svg"}) {
    std::ostringstream g;
    g << gnuplot_terminal(ext, 1100, 800) << "set output 'fig15." << ext << "'\n"
      << "set title " << gnuplot_string(std::string(paper ? "Fig. 15: " : "") + "controlled impacts, relative phase plane of " + el +
                                         " (psi_dot_d = " + shortest_number_text(opt.impact_velocity_rad_s) + " rad/s), scene " + label)
      << "\nset xlabel 'psi (rad)'\nset ylabel 'psi_dot (rad/s)'\nset key outside right\n"
      << "set object 1 rect from " << -half << ", graph 0 to " << half << ", graph 1 fc rgb '#eeeeee' behind\n";
    for (std::size_t i = 0; i < rows.size(); ++i)
      g << "set linetype " << i + 1 << " lc rgb '" << kCaseColours[i % 11] << "' lw 1.5" << (i >= 11 ? " dt 2" : "") << "\n";
    g << "plot for [i=0:" << rows.size() - 1 << "] 'controlled_trajectories.dat' index i using 3:4 with lines lt (i+1) title sprintf('case %d', i+1)\n";
    out.add("fig15_" + ext + ".gp", g.str());
    out.gnuplot("fig15_" + ext + ".gp", {"fig15." + ext});
    std::ostringstream h;
    h << gnuplot_terminal(ext, 900, 600) << "set output 'fig16." << ext << "'\nset datafile separator ','\n"
      << "set title " << gnuplot_string(std::string(paper ? "Fig. 16: " : "") + "maximum twist after impact against the initial relative acceleration, scene " + label)
      << "\nset xlabel 'psi_ddot(0) (rad/s^2)'\nset ylabel 'psi_hat (rad)'\nset grid\nset key bottom right box opaque\n"
      << "plot 'controlled.csv' every ::1 using 2:3 with linespoints pt 7 title 'clunk'"
      << (paper ? ", 'fig16_paper.csv' every ::1 using 2:3 with points pt 6 ps 1.8 lc rgb '#d62728' title 'paper (Table 5, + delta/2)'" : "") << "\n";
    out.add("fig16_" + ext + ".gp", h.str());
    out.gnuplot("fig16_" + ext + ".gp", {"fig16." + ext});
  }
}

std::string add_phase_plane(OutputDir& out, const Solution& sol, int element, double t0, double t1,
                            const std::string& prefix, const std::string& title) {
  const Model& m = sol.model();
  const double half = 0.5 * m.element(element).clearance_rad;
  std::ostringstream d;
  const std::string& el_name = m.element(element).name;
  d << "t_s," << column::psi(el_name) << ',' << column::psi_dot(el_name) << '\n';
  const int n = 20000;
  for (int i = 0; i <= n; ++i) {
    const double t = t0 + (t1 - t0) * i / n;
    const State s = sol.state(t);
    d << shortest_number_text(t) << ',' << shortest_number_text(m.twist(element, s.theta_rad)) << ',' << shortest_number_text(m.twist(element, s.omega_rad_s)) << '\n';
  }
  out.add(prefix + ".csv", d.str());
  ImpactOptions io;
  io.element = element;
  const ImpactAnalysis a = analyse_impacts(sol, io);
  std::ostringstream p, summary, labels;
  struct Mark {
    std::string label;
    double psi, psi_dot;
  };
  std::vector<Mark> marks;
  p << "label,t_s," << column::psi(el_name) << ',' << column::psi_dot(el_name) << '\n';
  const auto point = [&](const std::string& l, double t) {
    const State s = sol.state_left(t);
    const double psi = m.twist(element, s.theta_rad), psid = m.twist(element, s.omega_rad_s);
    p << l << ',' << shortest_number_text(t) << ',' << shortest_number_text(psi) << ',' << shortest_number_text(psid) << '\n';
    char buf[200];
    std::snprintf(buf, sizeof buf, "%-8s t = %.6f s  psi = %+.4e rad  psi_dot = %+.4f rad/s\n", l.c_str(), t, psi, psid);
    summary << buf;
    if (t >= t0 && t <= t1) marks.push_back({l, psi, psid});
  };
  if (a.t_c_s) point("c", *a.t_c_s);
  for (const Impact& im : a.impacts) {
    if (im.label.empty()) continue;
    if (im.label == "g" && a.t_f_s) point("f", *a.t_f_s);
    point(im.label, im.t_s);
    if (auto t = first_extremum(sol, Quantity{Quantity::Kind::twist, element}, im.t_s, sol.t_end(), im.side))
      point("psi_hat_" + im.label, *t);
  }
  out.add(prefix + "_points.csv", p.str());
  // Labels that would print on top of each other (d and e on one boundary, psi_hat of d and e near one rest
  // point; likewise g and h) are staggered: of such a pair the one with the larger psi_dot is labelled above
  // its point, the other below; psi_hat labels sit further out, on an opaque box over the curve.
  const auto partner = [](const std::string& l) -> std::string {
    for (const auto& [x, y] : {std::pair<const char*, const char*>{"d", "e"}, {"g", "h"}, {"psi_hat_d", "psi_hat_e"}, {"psi_hat_g", "psi_hat_h"}}) {
      if (l == x) return y;
      if (l == y) return x;
    }
    return "";
  };
  for (const Mark& k : marks) {
    const std::string other = partner(k.label);
    bool below = k.label == "c";
    for (const Mark& o : marks)
      if (o.label == other) below = o.psi_dot > k.psi_dot;
    const bool hat = k.label.rfind("psi_hat_", 0) == 0;
    const std::string text = hat ? std::string("^").append(k.label, 8, std::string::npos) : k.label;
    const char* offset = hat ? (below ? "offset 1.5,-2.2" : "offset 1.5,2.2") : (below ? "offset 0.7,-1.0" : "offset 0.7,0.9");
    labels << "set label " << gnuplot_string(text) << " at " << k.psi << "," << k.psi_dot << " point pt 7 ps 0.8 " << offset
           << (hat ? " boxed front" : " front") << "\n";
  }
  for (const std::string ext : {"png", "svg"}) {
    std::ostringstream g;
    g << gnuplot_terminal(ext, 1000, 750) << "set output " << gnuplot_string(prefix + "." + ext) << "\nset datafile separator ','\n"
      << "set title " << gnuplot_string(title + " (labels c-h; ^d: psi_hat after d)") << "\nset xlabel 'psi (rad)'\nset ylabel 'psi_dot (rad/s)'\nset grid\n"
      << "set object 1 rect from " << -half << ", graph 0 to " << half << ", graph 1 fc rgb '#eeeeee' behind\n"
      << "set style textbox opaque noborder\n" << labels.str() << "plot " << gnuplot_string(prefix + ".csv") << " every ::1 using 2:3 with lines lc rgb '#1f77b4' notitle\n";
    out.add(prefix + "_" + ext + ".gp", g.str());
    out.gnuplot(prefix + "_" + ext + ".gp", {prefix + "." + ext});
  }
  return summary.str();
}

}  // namespace clunk::cli
