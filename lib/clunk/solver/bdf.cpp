#include "clunk/solver/bdf.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "clunk/errors.hpp"
#include "clunk/util/brent.hpp"

namespace clunk {

bool BdfOptions::IsValid(std::string* error) const {
  std::ostringstream s;
  if (!(rtol > 0.0) || !(rtol < 1.0)) s << "rtol = " << rtol << ". Violated constraint: 0 < rtol < 1";
  else if (!(atol_value() > 0.0) || !std::isfinite(atol_value())) s << "atol = " << atol << ". Violated constraint: atol > 0";
  else if (!(hmax_s > 0.0) || !std::isfinite(hmax_s)) s << "hmax = " << hmax_s << ". Violated constraint: hmax > 0";
  else if (max_steps == 0) s << "max_steps = 0. Violated constraint: max_steps > 0";
  else if (max_stored_bytes < bytes_per_step(1) * 2)
    s << "max_stored_bytes = " << max_stored_bytes << ". Violated constraint: room for two steps";
  else return true;
  if (error) *error = s.str();
  return false;
}

std::size_t BdfOptions::bytes_per_step(int n) {
  // t, then x and x': an Eigen vector header and a heap block (about 16 bytes of allocator overhead) each.
  const std::size_t vector = sizeof(Eigen::VectorXd) + 2 * static_cast<std::size_t>(n) * sizeof(double) + 16;
  return sizeof(double) + 2 * vector;
}

std::size_t BdfOptions::step_cap(int n) const { return std::min(max_steps, max_stored_bytes / bytes_per_step(n)); }

BdfSolution::BdfSolution(std::shared_ptr<const Model> model, std::vector<double> t, std::vector<Eigen::VectorXd> x,
                         std::vector<Eigen::VectorXd> xdot, std::vector<Event> events, BdfStatistics stats,
                         SolverSummary summary)
    : model_(std::move(model)), t_(std::move(t)), x_(std::move(x)), xdot_(std::move(xdot)), events_(std::move(events)),
      stats_(stats), summary_(std::move(summary)) {}

State BdfSolution::state(double t) const {
  if (!(t >= t_.front() && t <= t_.back())) throw std::out_of_range("time outside the BDF solution");
  const std::size_t i = std::min<std::size_t>(
      static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()), t_.size() - 1);
  const std::size_t a = i == 0 ? 0 : i - 1, b = std::max<std::size_t>(i, 1);
  const double h = t_[b] - t_[a];
  const int n = model_->n_inertias();
  State s;
  if (h <= 0.0) {
    s = {x_[b].head(n), x_[b].tail(n), xdot_[b].tail(n)};
    return s;
  }
  const double u = (t - t_[a]) / h;
  const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u), h01 = u * u * (3 - 2 * u),
               h11 = u * u * (u - 1);
  const Eigen::VectorXd x = h00 * x_[a] + h10 * h * xdot_[a] + h01 * x_[b] + h11 * h * xdot_[b];
  s.theta_rad = x.head(n);
  s.omega_rad_s = x.tail(n);
  s.alpha_rad_s2 = (1 - u) * xdot_[a].tail(n) + u * xdot_[b].tail(n);
  return s;
}

namespace {

struct System {
  const Model* model;
  const Excitation* excitation;
  BdfEvents mode;
  Configuration config;  // located mode: the current state; step-over: scratch
  std::size_t rhs = 0, jac = 0;
  Eigen::VectorXd Jinv;

  Configuration config_for(const double* y) {
    if (mode == BdfEvents::located) return config;
    const int n = model->n_inertias();
    return model->configuration_for(Eigen::Map<const Eigen::VectorXd>(y, n));
  }
};

int rhs_fn(double t, const double y[], double f[], void* params) {
  auto* s = static_cast<System*>(params);
  ++s->rhs;
  const int n = s->model->n_inertias();
  const Configuration c = s->config_for(y);
  Eigen::Map<const Eigen::VectorXd> th(y, n), om(y + n, n);
  Eigen::Map<Eigen::VectorXd> dth(f, n), dom(f + n, n);
  dth = om;
  dom = s->Jinv.cwiseProduct(s->excitation->torque(t) + s->model->offsets(c) - s->model->damping(c) * om -
                             s->model->stiffness(c) * th);
  return dom.allFinite() ? GSL_SUCCESS : GSL_EBADFUNC;
}

int jac_fn(double t, const double y[], double* dfdy, double dfdt[], void* params) {
  auto* s = static_cast<System*>(params);
  ++s->jac;
  const int n = s->model->n_inertias();
  const Configuration c = s->config_for(y);
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(dfdy, 2 * n, 2 * n);
  J.setZero();
  J.topRightCorner(n, n).setIdentity();
  J.bottomLeftCorner(n, n) = -(s->Jinv.asDiagonal() * s->model->stiffness(c));
  J.bottomRightCorner(n, n) = -(s->Jinv.asDiagonal() * s->model->damping(c));
  Eigen::Map<Eigen::VectorXd> ft(dfdt, 2 * n);
  ft.setZero();
  ft.tail(n) = s->Jinv.cwiseProduct(s->excitation->slope(t));
  return GSL_SUCCESS;
}

}  // namespace

BdfSolution simulate_bdf(std::shared_ptr<const Model> model_ptr, const Excitation& excitation,
                         const InitialState& initial, double t0, double t_end, const BdfOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::string err;
  if (!opt.IsValid(&err)) throw InputError("options", "bdf", err);
  gsl_set_error_handler_off();
  const Model& model = *model_ptr;
  const int n = model.n_inertias();
  System sys{&model, &excitation, opt.events, initial.config ? *initial.config : model.configuration_for(initial.theta_rad),
             0, 0, model.J().cwiseInverse()};
  gsl_odeiv2_system gs{rhs_fn, jac_fn, static_cast<std::size_t>(2 * n), &sys};
  std::unique_ptr<gsl_odeiv2_driver, void (*)(gsl_odeiv2_driver*)> drv(
      gsl_odeiv2_driver_alloc_y_new(&gs, gsl_odeiv2_step_msbdf, std::min(1e-6, opt.hmax_s), opt.atol_value(), opt.rtol),
      gsl_odeiv2_driver_free);
  if (!drv) throw NumericalError("cannot allocate the GSL BDF driver");

  Eigen::VectorXd y(2 * n);
  y << initial.theta_rad, initial.omega_rad_s;
  std::vector<double> ts{t0};
  std::vector<Eigen::VectorXd> xs{y}, xds;
  std::vector<Event> events;
  BdfStatistics st;
  const auto rate_at = [&](double t, const Eigen::VectorXd& x) {
    Eigen::VectorXd f(2 * n);
    rhs_fn(t, x.data(), f.data(), &sys);
    --sys.rhs;  // output only, not solver work
    return f;
  };
  xds.push_back(rate_at(t0, y));
  Configuration prev = sys.mode == BdfEvents::located ? sys.config : model.configuration_for(y.head(n));
  double t = t0, h = std::min(1e-6, opt.hmax_s);
  std::vector<double> bps;
  for (double b : excitation.breakpoints())
    if (b > t0 && b < t_end) bps.push_back(b);
  std::size_t next_bp = 0;
  const std::size_t step_cap = opt.step_cap(n);

  while (t < t_end) {
    if (st.steps >= opt.max_steps)
      throw NumericalError("BDF step limit (" + std::to_string(opt.max_steps) + ") reached at t = " + std::to_string(t));
    if (ts.size() >= step_cap)
      throw NumericalError("BDF stored steps would exceed max_stored_bytes = " + std::to_string(opt.max_stored_bytes) +
                           " (" + std::to_string(step_cap) + " steps) at t = " + std::to_string(t) +
                           "; raise the cap or hmax, or shorten the span");
    // Step-over mode knows nothing of the breakpoints either (the paper's usage); located mode stops there.
    const double t_lim = sys.mode == BdfEvents::located && next_bp < bps.size() ? bps[next_bp] : t_end;
    const double ta = t;
    const Eigen::VectorXd ya = y;
    h = std::min(h, opt.hmax_s);
    const double t1 = std::min(t + opt.hmax_s, t_lim);
    const int status = gsl_odeiv2_evolve_apply(drv->e, drv->c, drv->s, &gs, &t, t1, &h, y.data());
    if (status != GSL_SUCCESS) throw NumericalError(std::string("BDF step failed: ") + gsl_strerror(status) + " at t = " + std::to_string(t));
    ++st.steps;
    if (sys.mode == BdfEvents::step_over) {
      const Configuration now = model.configuration_for(y.head(n));
      for (int e : model.nonlinear_elements()) {
        const std::int8_t a = prev.state[static_cast<std::size_t>(e)], b = now.state[static_cast<std::size_t>(e)];
        if (a == b) continue;
        const double pa = model.twist(e, ya.head(n)), pb = model.twist(e, y.head(n));
        // Breakpoints crossed in order (a clearance crossed whole in one step gives two events: a -> 0 -> b).
        const int dir = b > a ? 1 : -1;
        for (int from = a; from != b; from += dir) {
          const int to = from + dir;
          const double level = model.breakpoints(e)[static_cast<std::size_t>(std::min(from, to) - model.min_state(e))];
          const double frac = pb != pa ? std::clamp((level - pa) / (pb - pa), 0.0, 1.0) : 1.0;
          events.push_back({ta + frac * (t - ta), e, static_cast<std::int8_t>(from), static_cast<std::int8_t>(to)});
        }
      }
      prev = now;
    } else {
      // Located mode: the earliest crossing of the current state's witnesses within the step.
      double best = t;
      int best_e = -1;
      std::int8_t best_to = 0;
      const auto interp_psi = [&](int e, double tt) {
        const double hh = t - ta, u = (tt - ta) / hh;
        const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u), h01 = u * u * (3 - 2 * u),
                     h11 = u * u * (u - 1);
        const Eigen::VectorXd fa = rate_at(ta, ya), fb = rate_at(t, y);
        const Eigen::VectorXd x = h00 * ya + h10 * hh * fa + h01 * y + h11 * hh * fb;
        return model.twist(e, x.head(n));
      };
      for (int e : model.nonlinear_elements()) {
        // The exact solver's witnesses (model.hpp): >= 0 while the state holds.
        const std::int8_t s = sys.config.state[static_cast<std::size_t>(e)];
        for (const BoundaryWitness& w : model.witnesses(e, s)) {
          const double wa = w.value(model.twist(e, ya.head(n)));
          const double wb = w.value(model.twist(e, y.head(n)));
          if (!(wa >= 0.0 && wb < 0.0)) continue;
          const double tc = brent_root([&](double tt) { return w.value(interp_psi(e, tt)); }, ta, t, 1e-14);
          if (tc < best || best_e < 0) {
            best = tc;
            best_e = e;
            best_to = w.to;
          }
        }
      }
      if (best_e >= 0) {
        // Redo the step from its start exactly to the crossing, then switch and restart the history.
        y = ya;
        t = ta;
        gsl_odeiv2_evolve_reset(drv->e);
        gsl_odeiv2_step_reset(drv->s);
        double hh = std::min(best - ta, opt.hmax_s);
        while (t < best) {
          hh = std::min(hh, opt.hmax_s);
          const int s2 = gsl_odeiv2_evolve_apply(drv->e, drv->c, drv->s, &gs, &t, best, &hh, y.data());
          if (s2 != GSL_SUCCESS) throw NumericalError(std::string("BDF step failed: ") + gsl_strerror(s2));
          ++st.steps;
          ts.push_back(t);
          xs.push_back(y);
          xds.push_back(rate_at(t, y));
        }
        events.push_back({t, best_e, sys.config.state[static_cast<std::size_t>(best_e)], best_to});
        sys.config.state[static_cast<std::size_t>(best_e)] = best_to;
        gsl_odeiv2_evolve_reset(drv->e);
        gsl_odeiv2_step_reset(drv->s);
        ++st.restarts;
        xds.back() = rate_at(t, y);
        h = std::min(1e-6, opt.hmax_s);
        continue;
      }
      if (next_bp < bps.size() && t >= bps[next_bp]) {
        ++next_bp;
        gsl_odeiv2_evolve_reset(drv->e);
        gsl_odeiv2_step_reset(drv->s);
        ++st.restarts;
      }
    }
    ts.push_back(t);
    xs.push_back(y);
    xds.push_back(rate_at(t, y));
  }
  st.rhs_evaluations = sys.rhs;
  st.jacobian_evaluations = sys.jac;
  st.rejected_steps = drv->e->failed_steps;
  SolverSummary sum;
  sum.solver = opt.events == BdfEvents::step_over ? "bdf step-over" : "bdf located";
  sum.events = events.size();
  sum.evaluations = sys.rhs;
  sum.segments = st.steps;
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return BdfSolution(std::move(model_ptr), std::move(ts), std::move(xs), std::move(xds), std::move(events), st, sum);
}

}  // namespace clunk
