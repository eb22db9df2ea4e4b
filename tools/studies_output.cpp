#include "clunk/util/number_text.hpp"
#include "studies_output.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "clunk/metrics/impacts.hpp"
#include "column_names.hpp"
#include "clunk/metrics/signals.hpp"

namespace clunk::cli {
namespace {
// Table 5 of the paper: psi_hat (rad), gamma and gamma* (deg).
const double kPaperPsiHat[] = {-1.219e-3, -1.204e-3, -1.189e-3, -1.175e-3, -1.162e-3, -1.149e-3,
                               -1.138e-3, -1.128e-3, -1.119e-3, -1.110e-3, -1.103e-3};
const double kPaperGamma[] = {0.0229, 0.0286, 0.0379, 0.0572, 0.1140, 90.0, 179.8888, 179.9431, 179.9621, 179.9716, 179.9772};
const double kPaperGammaStar[] = {49.0, 55.2, 62.4, 70.9, 80.1, 90.0, 100.1, 109.2, 117.6, 124.9, 131.1};
}  // namespace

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
    d << number_text(t);
    for (const Panel& p : panels)
      for (double v : p.values(s, t)) d << ',' << number_text(v);
    d << '\n';
  }
  out.add(name + ".csv", d.str());
  for (const std::string ext : {"png", "svg"}) {
    std::ostringstream g;
    g << gnuplot_terminal(ext, 1100, 260 * static_cast<int>(panels.size()) + 60) << "set output " << gnuplot_string(name + "." + ext)
      << "\nset datafile separator ','\nset multiplot layout " << panels.size() << ",1 title " << gnuplot_string(title)
      << "\nset grid\nset key outside right\n";
    int col = 2;
    for (std::size_t k = 0; k < panels.size(); ++k) {
      g << "set ylabel " << gnuplot_string(panels[k].ylabel) << "\n" << (k + 1 == panels.size() ? "set xlabel 't (s)'\n" : "unset xlabel\n") << "plot ";
      for (std::size_t c = 0; c < panels[k].curves.size(); ++c, ++col)
        g << (c ? ", " : "") << gnuplot_string(name + ".csv") << " every ::1 using 1:" << col << " with lines title "
          << gnuplot_string(panels[k].curves[c]);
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
    j.push_back({{"alpha", r.input.alpha_rad}, {"beta", r.input.beta_rad_s}, {"psi_ddot0", r.psi_ddot0_rad_s2},
                 {"Te", r.Te_N_m}, {"impacted", r.impacted}, {"t_impact", r.t_impact_s},
                 {"impact_velocity", r.impact_velocity_rad_s}, {"psi_ddot_impact", r.psi_ddot_impact_rad_s2},
                 {"gamma_deg", r.gamma_deg}, {"gamma_star_deg", r.gamma_star_deg}, {"psi_hat", r.psi_hat_rad},
                 {"psi_hat_from_far_boundary", r.psi_hat_rad - half}, {"t_psi_hat", r.t_psi_hat_s}});
  return j;
}

std::string controlled_table(const std::vector<ControlledResult>& rows, double half) {
  std::ostringstream o;
  char buf[400];
  o << "| case | alpha (rad) | beta (rad/s) | psi_ddot(0) (rad/s^2) | Te (N m) | impact velocity (rad/s) | "
       "psi_hat (rad) | psi_hat - delta/2 (rad) [paper psi_hat] | gamma (deg) [paper] | gamma* (deg) [paper] |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ControlledResult& r = rows[i];
    const bool paper = rows.size() == 11;
    std::snprintf(buf, sizeof buf, "| %zu | %.3e | %.3f | %.0f | %.0f | %.5f | %.4e | %.4e%s | %.4f%s | %.1f%s |\n", i + 1,
                  r.input.alpha_rad, r.input.beta_rad_s, r.psi_ddot0_rad_s2, r.Te_N_m, r.impact_velocity_rad_s,
                  r.psi_hat_rad, r.psi_hat_rad - half,
                  paper ? (" [" + number_text(kPaperPsiHat[i]) + "]").c_str() : "", r.gamma_deg,
                  paper ? (" [" + number_text(kPaperGamma[i]) + "]").c_str() : "", r.gamma_star_deg,
                  paper ? (" [" + number_text(kPaperGammaStar[i]) + "]").c_str() : "");
    o << buf;
  }
  return o.str();
}

void add_controlled_figures(OutputDir& out, const Scene& scene, const std::vector<ControlledResult>& rows,
                            const ControlledOptions& opt) {
  const double half = 0.5 * scene.model->element(opt.element).clearance_rad;
  std::ostringstream traj, pts;
  const std::string& el = scene.model->element(opt.element).name;
  traj << "# case t_s " << column::psi(el) << ' ' << column::psi_dot(el) << " (blocks separated by two blank lines)\n";
  pts << "case,psi_ddot0_" << el << "_rad_s2,psi_hat_" << el << "_rad,gamma_deg,gamma_star_deg,psi_dot_impact_" << el << "_rad_s\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (const auto& p : rows[i].trajectory) traj << i + 1 << ' ' << number_text(p[0]) << ' ' << number_text(p[1]) << ' ' << number_text(p[2]) << '\n';
    traj << "\n\n";
    pts << i + 1 << ',' << number_text(rows[i].psi_ddot0_rad_s2) << ',' << number_text(rows[i].psi_hat_rad) << ',' << number_text(rows[i].gamma_deg)
        << ',' << number_text(rows[i].gamma_star_deg) << ',' << number_text(rows[i].impact_velocity_rad_s) << '\n';
  }
  out.add("controlled_trajectories.dat", traj.str());
  out.add("controlled.csv", pts.str());
  for (const std::string ext : {"png", "svg"}) {
    std::ostringstream g;
    g << gnuplot_terminal(ext, 1100, 800) << "set output 'fig15." << ext << "'\n"
      << "set title 'Fig. 15: controlled impacts, relative phase plane of the clearance (psi_dot_d = "
      << opt.impact_velocity_rad_s << " rad/s)'\nset xlabel 'psi (rad)'\nset ylabel 'psi_dot (rad/s)'\nset key outside right\n"
      << "set object 1 rect from " << -half << ", graph 0 to " << half << ", graph 1 fc rgb '#eeeeee' behind\n"
      << "plot for [i=0:" << rows.size() - 1 << "] 'controlled_trajectories.dat' index i using 3:4 with lines title sprintf('case %d', i+1)\n";
    out.add("fig15_" + ext + ".gp", g.str());
    out.gnuplot("fig15_" + ext + ".gp", {"fig15." + ext});
    std::ostringstream h;
    h << gnuplot_terminal(ext, 900, 600) << "set output 'fig16." << ext << "'\nset datafile separator ','\n"
      << "set title 'Fig. 16: maximum twist after impact against the initial relative acceleration'\n"
      << "set xlabel 'psi_ddot(0) (rad/s^2)'\nset ylabel 'psi_hat (rad)'\nset grid\n"
      << "plot 'controlled.csv' every ::1 using 2:3 with linespoints pt 7 title 'clunk'\n";
    out.add("fig16_" + ext + ".gp", h.str());
    out.gnuplot("fig16_" + ext + ".gp", {"fig16." + ext});
  }
}

std::string add_phase_plane(OutputDir& out, const Solution& sol, int element, double t0, double t1,
                            const std::string& prefix) {
  const Model& m = sol.model();
  const double half = 0.5 * m.element(element).clearance_rad;
  std::ostringstream d;
  const std::string& el_name = m.element(element).name;
  d << "t_s," << column::psi(el_name) << ',' << column::psi_dot(el_name) << '\n';
  const int n = 20000;
  for (int i = 0; i <= n; ++i) {
    const double t = t0 + (t1 - t0) * i / n;
    const State s = sol.state(t);
    d << number_text(t) << ',' << number_text(m.twist(element, s.theta_rad)) << ',' << number_text(m.twist(element, s.omega_rad_s)) << '\n';
  }
  out.add(prefix + ".csv", d.str());
  ImpactOptions io;
  io.element = element;
  const ImpactAnalysis a = analyse_impacts(sol, io);
  std::ostringstream p, summary, labels;
  p << "label,t_s," << column::psi(el_name) << ',' << column::psi_dot(el_name) << '\n';
  const auto point = [&](const std::string& l, double t) {
    const State s = sol.state_left(t);
    const double psi = m.twist(element, s.theta_rad), psid = m.twist(element, s.omega_rad_s);
    p << l << ',' << number_text(t) << ',' << number_text(psi) << ',' << number_text(psid) << '\n';
    char buf[200];
    std::snprintf(buf, sizeof buf, "%-8s t = %.6f s  psi = %+.4e rad  psi_dot = %+.4f rad/s\n", l.c_str(), t, psi, psid);
    summary << buf;
    if (t >= t0 && t <= t1) labels << "set label " << gnuplot_string(l) << " at " << psi << "," << psid << " point pt 7 offset 0.5,0.5\n";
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
  for (const std::string ext : {"png", "svg"}) {
    std::ostringstream g;
    std::ostringstream title;
    title << "Fig. 13: relative phase plane of " << m.element(element).name << " for " << t0 << " < t < " << t1 << " s";
    g << gnuplot_terminal(ext, 1000, 750) << "set output " << gnuplot_string(prefix + "." + ext) << "\nset datafile separator ','\n"
      << "set title " << gnuplot_string(title.str()) << "\nset xlabel 'psi (rad)'\nset ylabel 'psi_dot (rad/s)'\nset grid\n"
      << "set object 1 rect from " << -half << ", graph 0 to " << half << ", graph 1 fc rgb '#eeeeee' behind\n"
      << labels.str() << "plot " << gnuplot_string(prefix + ".csv") << " every ::1 using 2:3 with lines lc rgb '#1f77b4' notitle\n";
    out.add(prefix + "_" + ext + ".gp", g.str());
    out.gnuplot(prefix + "_" + ext + ".gp", {prefix + "." + ext});
  }
  return summary.str();
}

}  // namespace clunk::cli
