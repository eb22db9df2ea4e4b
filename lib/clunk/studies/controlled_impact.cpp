#include "clunk/studies/controlled_impact.hpp"

#include <cmath>
#include <numbers>

#include "clunk/errors.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/signals.hpp"
#include "clunk/simulation.hpp"

namespace clunk {

std::vector<ControlledCase> table5_cases() {
  return {{3.000e-4, 0.0},     {2.500e-4, 0.0},     {1.667e-4, 0.0},     {0.0, 0.0},
          {0.0, -0.707},       {0.0, -1.000},       {0.0, -1.225},       {0.0, -1.414},
          {8.333e-5, -1.500},  {1.875e-4, -1.500},  {2.500e-4, -1.500}};
}

std::vector<ControlledResult> run_controlled_impacts(const Scene& scene, const std::vector<ControlledCase>& cases,
                                                     const ControlledOptions& opt) {
  const Model& m = *scene.model;
  const Element& el = m.element(opt.element);
  if (!el.has_clearance()) throw InputError(scene.source, "element", "the controlled impact needs a clearance element");
  // Sub-system A: the inertia 'from' of the clearance and the inertia joined to it by the first element.
  const int i2 = el.a;
  int i1 = -1, k12 = -1;
  for (int e = 0; e < m.n_elements(); ++e) {
    if (e == opt.element) continue;
    const Element& x = m.element(e);
    if (x.b == i2 && x.a != kGround) { i1 = x.a; k12 = e; break; }
    if (x.a == i2 && x.b != kGround) { i1 = x.b; k12 = e; break; }
  }
  if (i1 < 0) throw InputError(scene.source, "element", "sub-system A needs a second inertia joined to '" + m.inertias()[static_cast<std::size_t>(i2)].name + "'");
  const double J1 = m.J()(i1), J2 = m.J()(i2), k = m.element(k12).k_N_m_per_rad, delta = el.clearance_rad;
  std::vector<ControlledResult> out;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const ControlledCase& cs = cases[c];
    if (!(std::abs(cs.alpha_rad) < 0.5 * delta))
      throw InputError("controlled", "case[" + std::to_string(c + 1) + "].alpha", "must lie inside the clearance (|alpha| < delta/2)");
    ControlledResult r;
    r.input = cs;
    const double vd = opt.impact_velocity_rad_s;
    r.psi_ddot0_rad_s2 = (-vd * vd + cs.beta_rad_s * cs.beta_rad_s) / (delta - 2.0 * cs.alpha_rad);  // eq 20
    r.Te_N_m = (J1 + J2) * r.psi_ddot0_rad_s2;
    if (!std::isfinite(r.Te_N_m))  // else the excitation would report its own, internal field path
      throw InputError("controlled", "case[" + std::to_string(c + 1) + "]",
                       "the torque of eq 20 overflows (impact velocity " + shortest_number_text(vd) + " rad/s, beta " +
                           shortest_number_text(cs.beta_rad_s) + " rad/s)");
    // The case as a scene of its own: the model, the constant torque Te on J1, the constructed initial state.
    Scene run = scene;
    run.excitation = Excitation::constant(i1, m.n_inertias(), r.Te_N_m);
    run.ramp.reset();
    run.excitation_ramps = {std::nullopt};
    run.excitation_files.clear();
    run.static_initial = false;
    run.theta0_rad = Eigen::VectorXd::Zero(m.n_inertias());
    run.omega0_rad_s = Eigen::VectorXd::Zero(m.n_inertias());
    run.theta0_rad(i2) = -cs.alpha_rad;
    run.theta0_rad(i1) = (r.Te_N_m - J1 * r.psi_ddot0_rad_s2) / k - cs.alpha_rad;
    run.omega0_rad_s(i1) = run.omega0_rad_s(i2) = cs.beta_rad_s;
    run.t_begin_s = 0.0;
    run.t_end_s = opt.t_end_s;
    const Solution sol = simulate(run);
    ImpactOptions io;
    io.element = opt.element;
    const ImpactAnalysis a = analyse_impacts(sol, io);
    if (a.impacts.empty()) {
      out.push_back(r);
      continue;
    }
    const Impact& im = a.impacts.front();
    r.impacted = true;
    r.t_impact_s = im.t_s;
    const State before = sol.state_left(im.t_s);
    r.impact_velocity_rad_s = m.twist(opt.element, before.omega_rad_s);
    r.psi_ddot_impact_rad_s2 = m.twist(opt.element, before.alpha_rad_s2);
    const double s = im.side;
    r.gamma_deg = std::atan2(std::abs(r.impact_velocity_rad_s), s * r.psi_ddot_impact_rad_s2) * 180.0 / std::numbers::pi;
    r.gamma_star_deg = std::atan2(opt.axis_scale * std::abs(r.impact_velocity_rad_s), s * r.psi_ddot_impact_rad_s2) * 180.0 / std::numbers::pi;
    // psi_hat: the first extremum of psi after the impact in its sense (psi_dot turns from s to -s).
    if (auto t = first_extremum(sol, Quantity{Quantity::Kind::twist, opt.element}, im.t_s, sol.t_end(), im.side)) {
      r.t_psi_hat_s = *t;
      r.psi_hat_rad = sol.twist(opt.element, *t);
    }
    const double t_plot = std::min(sol.t_end(), 2.0 * std::max(r.t_psi_hat_s, r.t_impact_s));
    for (int i = 0; i <= 1000; ++i) {
      const double t = t_plot * i / 1000.0;
      const State st = sol.state(t);
      r.trajectory.push_back({t, m.twist(opt.element, st.theta_rad), m.twist(opt.element, st.omega_rad_s)});
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace clunk
