#include "clunk/solution/solution.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <algorithm>
#include <stdexcept>

#include "clunk/errors.hpp"

namespace clunk {

const char* to_string(Termination termination) {
  switch (termination) {
    case Termination::reached_end_time:
      return "reached end time";
  }
  return "unknown";
}

Solution::Solution(std::shared_ptr<const Model> model, std::vector<Segment> segments, std::vector<Event> events,
                   SolverSummary summary)
    : model_(std::move(model)), segments_(std::move(segments)), events_(std::move(events)), summary_(std::move(summary)) {
  if (segments_.empty()) throw std::invalid_argument("a solution needs at least one segment");
}

std::size_t Solution::segment_index(double t) const {
  if (!(t >= t_begin() && t <= t_end())) throw std::out_of_range("time outside the solution");
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                                   [](double v, const Segment& s) { return v < s.t_begin_s; });
  return static_cast<std::size_t>(it - segments_.begin()) - 1;
}

std::size_t Solution::segment_index_left(double t) const {
  if (!(t >= t_begin() && t <= t_end())) throw std::out_of_range("time outside the solution");
  const auto it = std::lower_bound(segments_.begin(), segments_.end(), t,
                                   [](const Segment& s, double v) { return s.t_end_s < v; });
  return std::min(static_cast<std::size_t>(it - segments_.begin()), segments_.size() - 1);
}

State Solution::state_in(std::size_t index, double t) const {
  const Segment& s = segments_[index];
  const SpectralPropagator& p = *s.propagator;
  Eigen::VectorXcd c, cd;
  p.evaluate(s.coeffs, t - s.t_begin_s, c, cd);
  const Eigen::VectorXd x = p.reconstruct(c);
  const Eigen::VectorXd xd = p.reconstruct(cd);
  const int n = p.n_state() / 2;
  State st{x.head(n), p.w0() * x.tail(n), p.w0() * xd.tail(n)};
  if (!st.theta_rad.allFinite() || !st.omega_rad_s.allFinite() || !st.alpha_rad_s2.allFinite())
    throw NumericalError("non-finite state at t = " + std::to_string(t));
  return st;
}

State Solution::state(double t) const { return state_in(segment_index(t), t); }

State Solution::state_left(double t) const { return state_in(segment_index_left(t), t); }

const Configuration& Solution::configuration(double t) const { return segments_[segment_index(t)].propagator->config(); }

Eigen::VectorXd Solution::torque(double t) const {
  const Segment& s = segments_[segment_index(t)];
  return s.u0_N_m + (t - s.t_begin_s) * s.u1_N_m_s;
}

double Solution::twist(int e, double t) const { return model_->twist(e, state(t).theta_rad); }

double Trajectory::element_torque(int e, double t) const {
  const State st = state(t);
  const std::int8_t s = configuration_at(t).state[static_cast<std::size_t>(e)];
  const double T = model().element_torque(e, s, st.theta_rad, st.omega_rad_s);
  return model().element(e).has_friction() ? T + friction_torque(e, t) : T;
}

double Solution::friction_torque(int e, double t) const {
  const Element& el = model_->element(e);
  if (!el.has_friction()) return 0.0;
  const Segment& s = segments_[segment_index(t)];
  const SpectralPropagator& p = *s.propagator;
  const std::int8_t fs = Model::friction_state(p.config(), e);
  if (fs != kStick) return model_->friction_torque(e, fs, 0.0);
  const auto j = static_cast<int>(std::find(p.stuck().begin(), p.stuck().end(), e) - p.stuck().begin());
  Eigen::VectorXcd c, cd;
  p.evaluate(s.coeffs, t - s.t_begin_s, c, cd);
  return model_->friction_torque(e, fs, p.constraint_torque(j, c, torque(t)));
}

double kinetic_energy(const Model& model, const Eigen::VectorXd& omega) {
  return 0.5 * omega.dot(model.J().asDiagonal() * omega);
}

double potential_energy(const Model& model, const Configuration& config, const Eigen::VectorXd& theta) {
  double v = 0.0;
  for (int e = 0; e < model.n_elements(); ++e)
    v += model.spring_energy(e, config.state[static_cast<std::size_t>(e)], model.twist(e, theta));
  return v;
}

namespace {

struct RateContext {
  const Solution* sol;
  const Segment* seg;
  bool dissipation;  // else work rate
};

double rate(double t, void* params) {
  const auto* ctx = static_cast<const RateContext*>(params);
  const Segment& s = *ctx->seg;
  const SpectralPropagator& p = *s.propagator;
  Eigen::VectorXcd c, cd;
  p.evaluate(s.coeffs, t - s.t_begin_s, c, cd);
  const Eigen::VectorXd x = p.reconstruct(c);
  const int n = p.n_state() / 2;
  const Eigen::VectorXd omega = p.w0() * x.tail(n);
  if (!ctx->dissipation) return (s.u0_N_m + (t - s.t_begin_s) * s.u1_N_m_s).dot(omega);
  const Model& m = ctx->sol->model();
  double d = 0.0;
  for (int e = 0; e < m.n_elements(); ++e) {
    const double psid = m.twist(e, omega);
    d += m.damper_torque(e, p.config().state[static_cast<std::size_t>(e)], psid) * psid;
  }
  return d;
}

double integrate(const Solution& sol, bool dissipation, gsl_integration_workspace* ws) {
  double total = 0.0;
  for (const Segment& s : sol.segments()) {
    if (s.t_end_s <= s.t_begin_s) continue;
    RateContext ctx{&sol, &s, dissipation};
    gsl_function f{&rate, &ctx};
    double result = 0.0, err = 0.0;
    const int status = gsl_integration_qag(&f, s.t_begin_s, s.t_end_s, 1e-14, 1e-12, 2000, GSL_INTEG_GAUSS61, ws,
                                           &result, &err);
    if (status != GSL_SUCCESS && status != GSL_EROUND)
      throw NumericalError(std::string("energy quadrature failed: ") + gsl_strerror(status));
    total += result;
  }
  return total;
}

}  // namespace

EnergyBalance energy_balance(const Solution& sol) {
  gsl_set_error_handler_off();
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(2000);
  EnergyBalance b;
  try {
    b.work_in_J = integrate(sol, false, ws);
    b.dissipated_J = integrate(sol, true, ws);
  } catch (...) {
    gsl_integration_workspace_free(ws);
    throw;
  }
  gsl_integration_workspace_free(ws);
  const Model& m = sol.model();
  // Friction work: on a slipping segment psi_dot keeps its sign, so the integral of T_f |psi_dot| is exact.
  if (!m.friction_elements().empty())
    for (std::size_t i = 0; i < sol.segments().size(); ++i) {
      const Segment& s = sol.segments()[i];
      const State a = sol.state_in(i, s.t_begin_s), z = sol.state_in(i, s.t_end_s);
      for (int e : m.friction_elements())
        if (Model::friction_state(s.propagator->config(), e) != kStick)
          b.friction_J += m.element(e).friction_N_m * std::abs(m.twist(e, z.theta_rad) - m.twist(e, a.theta_rad));
    }
  const State s0 = sol.state(sol.t_begin());
  const State s1 = sol.state(sol.t_end());
  b.kinetic_begin_J = kinetic_energy(m, s0.omega_rad_s);
  b.kinetic_end_J = kinetic_energy(m, s1.omega_rad_s);
  b.potential_begin_J = potential_energy(m, sol.segments().front().propagator->config(), s0.theta_rad);
  b.potential_end_J = potential_energy(m, sol.segments().back().propagator->config(), s1.theta_rad);
  return b;
}

}  // namespace clunk
