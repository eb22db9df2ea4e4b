#include "clunk/solver/bdf.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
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
                         SolverSummary summary, Excitation excitation, BdfEvents mode,
                         std::vector<ConfigurationChange> configurations)
    : model_(std::move(model)), t_(std::move(t)), x_(std::move(x)), xdot_(std::move(xdot)), events_(std::move(events)),
      stats_(stats), summary_(std::move(summary)), excitation_(std::move(excitation)), mode_(mode),
      configs_(std::move(configurations)) {}

Configuration BdfSolution::configuration_at(double t) const {
  if (!(t >= t_.front() && t <= t_.back())) throw std::out_of_range("time outside the BDF solution");
  if (mode_ == BdfEvents::located && !configs_.empty()) {
    const auto step = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
    const auto it = std::upper_bound(configs_.begin(), configs_.end(), step,
                                     [](std::size_t i, const ConfigurationChange& c) { return i < c.step; });
    return std::prev(it)->config;
  }
  const State s = state(t);
  Configuration c = model_->configuration_for(s.theta_rad);
  if (mode_ == BdfEvents::step_over && !model_->friction_elements().empty()) {
    c.friction.assign(c.state.size(), kStick);
    for (int e : model_->friction_elements()) {
      const double r = model_->twist(e, s.omega_rad_s);
      c.friction[static_cast<std::size_t>(e)] = r > 0.0 ? kSlipPositive : r < 0.0 ? kSlipNegative : kStick;
    }
  }
  return c;
}

double BdfSolution::friction_torque(int e, double t) const {
  if (!model_->element(e).has_friction()) return 0.0;
  const Configuration c = configuration_at(t);
  const std::int8_t fs = Model::friction_state(c, e);
  if (fs != kStick) return model_->friction_torque(e, fs, 0.0);
  if (mode_ == BdfEvents::step_over) return 0.0;  // sign(0) = 0: its right-hand side has no friction torque
  const std::vector<int> stuck = model_->stuck_elements(c);
  const auto j = static_cast<Eigen::Index>(std::find(stuck.begin(), stuck.end(), e) - stuck.begin());
  const State s = state(t);
  const Eigen::VectorXd F = excitation_.torque(t) + model_->offsets(c) - model_->damping(c) * s.omega_rad_s -
                            model_->stiffness(c) * s.theta_rad;
  return model_->friction_torque(e, fs, model_->stuck_constraint_map(c).row(j).dot(F));
}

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
  // Located mode, cached per configuration (refresh()): K, C, the offsets f, the stuck friction elements,
  // and with s > 0 of them (G = [g_stuck^T], n x s, M = G^T J^-1 G):
  //   PJ = (I - J^-1 G M^-1 G^T) J^-1   (n x n): theta_ddot = PJ F, F = u + f - K theta - C theta_dot
  //   L  = M^-1 G^T J^-1                (s x n): the constraint torques lambda = L F
  Eigen::MatrixXd K = {}, C = {}, PJ = {}, L = {}, G = {};
  Eigen::VectorXd f = {};
  std::vector<int> stuck = {};
  // Step-over mode: the friction signs of the previous evaluation, and how often they changed.
  std::vector<std::int8_t> last_signs = {};
  std::size_t sign_changes = 0;

  void refresh() {
    K = model->stiffness(config);
    C = model->damping(config);
    f = model->offsets(config);
    stuck = model->stuck_elements(config);
    const int n = model->n_inertias();
    if (stuck.empty()) return;
    G.resize(n, static_cast<Eigen::Index>(stuck.size()));
    for (std::size_t j = 0; j < stuck.size(); ++j) G.col(static_cast<Eigen::Index>(j)) = model->twist_row(stuck[j]).transpose();
    const Eigen::MatrixXd JiG = Jinv.asDiagonal() * G;
    L = model->stuck_constraint_map(config);
    PJ = Eigen::MatrixXd(Jinv.asDiagonal()) - JiG * L;
  }

  // Step-over mode: the clearance state from theta and the friction "state" sign(psi_dot) from theta_dot
  // (sign(0) = 0, no friction torque), re-read at every evaluation.
  Configuration config_for(const double* y) const {
    if (mode == BdfEvents::located) return config;
    const int n = model->n_inertias();
    Configuration c = model->configuration_for(Eigen::Map<const Eigen::VectorXd>(y, n));
    if (!model->friction_elements().empty()) {
      c.friction.assign(c.state.size(), kStick);
      const Eigen::Map<const Eigen::VectorXd> om(y + n, n);
      for (int e : model->friction_elements()) {
        const double r = model->twist(e, om);
        c.friction[static_cast<std::size_t>(e)] = r > 0.0 ? kSlipPositive : r < 0.0 ? kSlipNegative : kStick;
      }
    }
    return c;
  }

  // F = u + f - K theta - C theta_dot of the located configuration (N m).
  Eigen::VectorXd load(double t, const Eigen::VectorXd& x) const {
    const int n = model->n_inertias();
    return excitation->torque(t) + f - C * x.tail(n) - K * x.head(n);
  }
};

int rhs_fn(double t, const double y[], double f[], void* params) {
  auto* s = static_cast<System*>(params);
  ++s->rhs;
  const int n = s->model->n_inertias();
  Eigen::Map<const Eigen::VectorXd> th(y, n), om(y + n, n);
  Eigen::Map<Eigen::VectorXd> dth(f, n), dom(f + n, n);
  dth = om;
  if (s->mode == BdfEvents::located) {
    const Eigen::VectorXd F = s->excitation->torque(t) + s->f - s->C * om - s->K * th;
    if (s->stuck.empty()) dom = s->Jinv.cwiseProduct(F);
    else dom = s->PJ * F;  // the constrained dynamics: G^T theta_ddot = 0
  } else {
    const Configuration c = s->config_for(y);
    if (c.friction != s->last_signs) {
      if (!s->last_signs.empty())
        for (int e : s->model->friction_elements())
          s->sign_changes += c.friction[static_cast<std::size_t>(e)] != s->last_signs[static_cast<std::size_t>(e)];
      s->last_signs = c.friction;
    }
    dom = s->Jinv.cwiseProduct(s->excitation->torque(t) + s->model->offsets(c) - s->model->damping(c) * om -
                               s->model->stiffness(c) * th);
  }
  return dom.allFinite() ? GSL_SUCCESS : GSL_EBADFUNC;
}

int jac_fn(double t, const double y[], double* dfdy, double dfdt[], void* params) {
  auto* s = static_cast<System*>(params);
  ++s->jac;
  const int n = s->model->n_inertias();
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(dfdy, 2 * n, 2 * n);
  J.setZero();
  J.topRightCorner(n, n).setIdentity();
  Eigen::Map<Eigen::VectorXd> ft(dfdt, 2 * n);
  ft.setZero();
  if (s->mode == BdfEvents::located && !s->stuck.empty()) {
    J.bottomLeftCorner(n, n) = -(s->PJ * s->K);
    J.bottomRightCorner(n, n) = -(s->PJ * s->C);
    ft.tail(n) = s->PJ * s->excitation->slope(t);
    return GSL_SUCCESS;
  }
  // Step-over: the friction torque T_f sign(psi_dot) is piecewise constant, so it adds nothing here.
  const Configuration c = s->config_for(y);
  J.bottomLeftCorner(n, n) = -(s->Jinv.asDiagonal() * s->model->stiffness(c));
  J.bottomRightCorner(n, n) = -(s->Jinv.asDiagonal() * s->model->damping(c));
  ft.tail(n) = s->Jinv.cwiseProduct(s->excitation->slope(t));
  return GSL_SUCCESS;
}

// The boundary id of a slip's witness (psi_dot = 0) among a clearance's or curve's breakpoint indices.
constexpr int kSlipEnd = -1;

// The earliest time in [ta, tb] at which w, a witness read on the step's cubic Hermite interpolant, leaves
// its state (falls below zero), or tb + 1 if it holds. Every witness is affine in the state and the input
// (piecewise linear, with the breakpoints as step limits), so along the interpolant it is a cubic in t: its
// critical points split the step into monotone pieces, and the first piece that falls through zero
// brackets the root, so a crossing that enters and leaves within the step is found too. wa = w(ta) < 0:
// the state was already left at ta.
double first_exit(const std::function<double(double)>& w, double ta, double tb, double wa) {
  if (wa < 0.0) return ta;
  const double h = tb - ta;
  const double v1 = w(ta + h / 3.0), v2 = w(ta + 2.0 * h / 3.0), v3 = w(tb);
  // p(u) = a0 + a1 u + a2 u^2 + a3 u^3 through (0, wa), (1/3, v1), (2/3, v2), (1, v3); p'(u) = 0 at the
  // critical points.
  const double a1 = (-11.0 * wa + 18.0 * v1 - 9.0 * v2 + 2.0 * v3) / 2.0,
               a2 = 9.0 * (2.0 * wa - 5.0 * v1 + 4.0 * v2 - v3) / 2.0, a3 = 9.0 * (-wa + 3.0 * v1 - 3.0 * v2 + v3) / 2.0;
  std::vector<double> u{0.0};
  const double qa = 3.0 * a3, qb = 2.0 * a2, qc = a1;
  if (qa != 0.0) {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc >= 0.0) {
      const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
      if (q != 0.0) u.insert(u.end(), {q / qa, qc / q});
    }
  } else if (qb != 0.0) {
    u.push_back(-qc / qb);
  }
  u.erase(std::remove_if(u.begin() + 1, u.end(), [](double x) { return !(x > 0.0 && x < 1.0); }), u.end());
  std::sort(u.begin() + 1, u.end());
  u.push_back(1.0);
  double t_lo = ta, w_lo = wa;
  for (std::size_t k = 1; k < u.size(); ++k) {
    const double t_hi = k + 1 == u.size() ? tb : ta + u[k] * h;
    const double w_hi = k + 1 == u.size() ? v3 : w(t_hi);
    if (w_hi < 0.0) {
      // On the boundary at t_lo (w = 0) the witness leaves after t_lo, not at it.
      const double f_lo = w_lo > 0.0 ? w_lo : std::numeric_limits<double>::min();
      return brent_root([&](double tt) { return tt == t_lo ? f_lo : w(tt); }, t_lo, t_hi, 1e-14);
    }
    t_lo = t_hi;
    w_lo = w_hi;
  }
  return tb + 1.0;
}

// Located mode, friction. The witnesses of the exact solver (simulate.cpp, witnesses_for), >= 0 while the
// state holds: slipping, sigma psi_dot (-> stick); stuck, T_f - lambda (-> slip+) and T_f + lambda
// (-> slip-), lambda = L F of the current configuration.
struct FrictionWitness {
  int element;
  std::int8_t to;
  int stuck_index;  // row of L (stuck), or -1 (slipping)
};

// The earliest crossing of a located step: when, which element and witness, and the state it leads to.
struct Crossing {
  double t;
  int element;
  bool friction;
  std::int8_t to;
  int boundary;
};

// One run of the BDF: its main loop (run) in phases, and the state they share. Each iteration is one
// accepted step of GSL's msbdf from t; step-over mode reads the events the step passed over
// (read_step_over_events); located mode looks for the first crossing within it (locate_crossing) and, if
// there is one, redoes the step up to it and switches there (fire_crossing), else it ends the step at a
// breakpoint of the input if it reached one (end_located_step). summarize makes the BdfSolution once t
// reaches the end time. Preconditions of the constructor: the options are valid.
class BdfRun {
 public:
  BdfRun(std::shared_ptr<const Model> model, const Excitation& excitation, const InitialState& initial, double t0,
         double t_end, const BdfOptions& opt, std::chrono::steady_clock::time_point wall0);
  BdfRun(const BdfRun&) = delete;
  BdfRun& operator=(const BdfRun&) = delete;
  BdfSolution run();

 private:
  void check_caps() const;
  void read_step_over_events(double ta, const Eigen::VectorXd& ya);
  std::optional<Crossing> locate_crossing(double ta, const Eigen::VectorXd& ya);
  void fire_crossing(const Crossing& c, double ta, const Eigen::VectorXd& ya);
  void end_located_step();
  BdfSolution summarize();

  Eigen::VectorXd rate_at(double tt, const Eigen::VectorXd& x);
  void restart();
  void friction_witnesses();
  double fvalue(const FrictionWitness& w, double tt, const Eigen::VectorXd& x) const;
  void record_friction(double tt, int e, std::int8_t from, std::int8_t to);
  void project_stuck(Eigen::VectorXd& x) const;
  double boundary_value(int e, int b, const Eigen::VectorXd& x) const;
  void enter_boundary(int e, int b);
  void prune_boundary(const Eigen::VectorXd& x);
  void project_onto_breakpoint(Eigen::VectorXd& x, int e, int boundary) const;
  void settle(double tt, Eigen::VectorXd& x, std::vector<int> changed);
  void note_configuration();

  std::shared_ptr<const Model> model_ptr;
  const Model& model;
  const BdfOptions& opt;
  const std::chrono::steady_clock::time_point wall0;
  const int n;
  const double t_end;
  System sys;
  const std::vector<int>& fric;
  gsl_odeiv2_system gs;
  std::unique_ptr<gsl_odeiv2_driver, void (*)(gsl_odeiv2_driver*)> drv{nullptr, gsl_odeiv2_driver_free};
  Eigen::VectorXd y;
  std::vector<Event> events;
  BdfStatistics st;
  std::vector<FrictionWitness> fwits;
  // The witnesses on the boundary they were switched across, as (element, boundary; kSlipEnd for a slip's),
  // until a step ends with them inside their state. They start at zero by construction, heading in; where
  // the crossing was tangential (a breakaway on a smooth input starts with psi_ddot = 0, a contact without
  // load leaves with psi_dot = 0) their motion over the first steps is of the order of the BDF's error, so
  // each is shifted by its error band (rate_band, twist_band in locate_crossing) and fires only beyond it, as
  // the exact solver shifts a witness held on its boundary by its rounding scale (simulate.cpp).
  std::vector<std::pair<int, int>> on_boundary;
  std::vector<double> ts;
  std::vector<Eigen::VectorXd> xs, xds;
  // Located mode: the configuration of each stored step point, kept where it changes.
  std::vector<BdfSolution::ConfigurationChange> configs;
  const Excitation& excitation;
  Configuration prev;  // step-over mode: the configuration read at the last accepted step
  double t, h;
  std::vector<double> bps;
  std::size_t next_bp = 0;
  std::size_t step_cap;
};

BdfRun::BdfRun(std::shared_ptr<const Model> model_in, const Excitation& excitation_in, const InitialState& initial,
               double t0, double t_end_in, const BdfOptions& opt_in, std::chrono::steady_clock::time_point wall0_in)
    : model_ptr(std::move(model_in)),
      model(*model_ptr),
      opt(opt_in),
      wall0(wall0_in),
      n(model.n_inertias()),
      t_end(t_end_in),
      sys{&model, &excitation_in, opt.events, initial.config ? *initial.config : model.configuration_for(initial.theta_rad),
          0, 0, model.J().cwiseInverse()},
      fric(model.friction_elements()),
      y(2 * n),
      excitation(excitation_in),
      t(t0),
      h(std::min(1e-6, opt.hmax_s)),
      step_cap(opt.step_cap(n)) {
  if (!fric.empty()) {
    // As the exact solver: a friction element starts stuck unless its initial twist rate is not zero.
    if (sys.config.friction.empty()) sys.config.friction.assign(sys.config.state.size(), kStick);
    for (int e : fric) {
      const double rate = model.twist(e, initial.omega_rad_s);
      if (rate != 0.0) sys.config.friction[static_cast<std::size_t>(e)] = rate > 0.0 ? kSlipPositive : kSlipNegative;
    }
  }
  sys.refresh();
  gs = gsl_odeiv2_system{rhs_fn, jac_fn, static_cast<std::size_t>(2 * n), &sys};
  drv.reset(gsl_odeiv2_driver_alloc_y_new(&gs, gsl_odeiv2_step_msbdf, std::min(1e-6, opt.hmax_s), opt.atol_value(), opt.rtol));
  if (!drv) throw NumericalError("cannot allocate the GSL BDF driver");
  y << initial.theta_rad, initial.omega_rad_s;
  for (double b : excitation_in.breakpoints())
    if (b > t0 && b < t_end) bps.push_back(b);
}

// The loop: one accepted step per iteration (pre of each: t, y the state of the last accepted step, stored
// in ts, xs, xds; sys.config the current state in located mode). Post: t = t_end.
BdfSolution BdfRun::run() {
  settle(t, y, {});
  ts.push_back(t);
  xs.push_back(y);
  xds.push_back(rate_at(t, y));
  note_configuration();
  prev = sys.mode == BdfEvents::located ? sys.config : sys.config_for(y.data());
  while (t < t_end) {
    check_caps();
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
      read_step_over_events(ta, ya);
    } else if (const std::optional<Crossing> c = locate_crossing(ta, ya)) {
      fire_crossing(*c, ta, ya);
      continue;
    } else {
      end_located_step();
    }
    ts.push_back(t);
    xs.push_back(y);
    xds.push_back(rate_at(t, y));
    note_configuration();
  }
  return summarize();
}

// The step and storage caps, before a step (NumericalError).
void BdfRun::check_caps() const {
  if (st.steps >= opt.max_steps)
    throw NumericalError("BDF step limit (" + std::to_string(opt.max_steps) + ") reached at t = " + std::to_string(t));
  if (ts.size() >= step_cap && step_cap == opt.max_steps)
    throw NumericalError("BDF step limit (" + std::to_string(opt.max_steps) + ") reached at t = " + std::to_string(t));
  if (ts.size() >= step_cap)
    throw NumericalError("BDF stored steps would exceed max_stored_bytes = " + std::to_string(opt.max_stored_bytes) +
                         " (" + std::to_string(step_cap) + " steps) at t = " + std::to_string(t) +
                         "; raise the cap or hmax, or shorten the span");
}

// Step-over mode, after the step from (ta, ya) to (t, y): the events are the state changes between the
// configurations read at the two accepted steps. Post: prev is the configuration at t.
void BdfRun::read_step_over_events(double ta, const Eigen::VectorXd& ya) {
  const Configuration now = sys.config_for(y.data());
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
  // Friction: a sign change of psi_dot between the accepted steps (time by linear interpolation of psi_dot).
  for (int e : fric) {
    const std::int8_t a = Model::friction_state(prev, e), b = Model::friction_state(now, e);
    if (a == b) continue;
    const double ra = model.twist(e, ya.tail(n)), rb = model.twist(e, y.tail(n));
    const double frac = rb != ra ? std::clamp(ra / (ra - rb), 0.0, 1.0) : 1.0;
    events.push_back({ta + frac * (t - ta), e, a, b, true});
  }
  prev = now;
}

// Located mode, after the step from (ta, ya) to (t, y): the earliest crossing of the current state's
// witnesses within the step, on the cubic Hermite interpolant of the step; none if every witness holds.
std::optional<Crossing> BdfRun::locate_crossing(double ta, const Eigen::VectorXd& ya) {
  const Eigen::VectorXd fa = rate_at(ta, ya), fb = rate_at(t, y);
  const double tb = t;
  const auto interp = [&](double tt) {
    const double hh = tb - ta, u = (tt - ta) / hh;
    const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u), h01 = u * u * (3 - 2 * u),
                 h11 = u * u * (u - 1);
    return Eigen::VectorXd(h00 * ya + h10 * hh * fa + h01 * y + h11 * hh * fb);
  };
  Crossing best{t, -1, false, 0, 0};
  const auto consider = [&](double tc, int e, bool friction, std::int8_t to, int boundary) {
    if (tc <= t && (tc < best.t || best.element < 0)) best = Crossing{tc, e, friction, to, boundary};
  };
  // The band by which a witness on its boundary is shifted: what the BDF's error control lets a step leave
  // in the witness. For a slip's rate psi_dot = g theta_dot, the per-component
  // bound sum |g_i| (atol + rtol |theta_dot_i|); for a twist the same bound would carry rtol times the
  // chain's rigid wind-up (17 rad in the driveline's static state), wider than its lashes, so the twist's
  // own scale is taken: sum |g_i| atol + rtol |psi|.
  const auto rate_band = [&](int e, const Eigen::VectorXd& om) {
    return model.twist_row(e).cwiseAbs().dot((opt.atol_value() + opt.rtol * om.array().abs()).matrix().transpose());
  };
  const auto twist_band = [&](int e, const Eigen::VectorXd& th) {
    return model.twist_row(e).cwiseAbs().sum() * opt.atol_value() + opt.rtol * std::abs(model.twist(e, th));
  };
  const auto on = [&](int e, int boundary) {
    return std::find(on_boundary.begin(), on_boundary.end(), std::pair{e, boundary}) != on_boundary.end();
  };
  for (int e : model.nonlinear_elements()) {
    // The exact solver's witnesses (model.hpp): >= 0 while the state holds.
    const std::int8_t s = sys.config.state[static_cast<std::size_t>(e)];
    for (const BoundaryWitness& w : model.witnesses(e, s)) {
      const auto value = [&](double tt) { return w.value(model.twist(e, interp(tt).head(n))); };
      const double wa = w.value(model.twist(e, ya.head(n)));
      const double band = on(e, w.boundary) ? twist_band(e, ya.head(n)) : 0.0;
      consider(first_exit([&](double tt) { return value(tt) + band; }, ta, t, wa + band), e, false, w.to, w.boundary);
    }
  }
  friction_witnesses();
  for (const FrictionWitness& w : fwits) {
    const auto value = [&](double tt) { return fvalue(w, tt, interp(tt)); };
    const double band = w.stuck_index < 0 && on(w.element, kSlipEnd) ? rate_band(w.element, ya.tail(n)) : 0.0;
    consider(first_exit([&](double tt) { return value(tt) + band; }, ta, t, fvalue(w, ta, ya) + band), w.element,
             true, w.to, 0);
  }
  if (best.element < 0) return std::nullopt;
  return best;
}

// Located mode, a crossing c within the step from (ta, ya): the step is redone from its start exactly to
// the crossing (its steps stored), the state switches there, the friction changes of the instant settle,
// and the multistep history restarts. Post: t, y at the crossing, stored as the last step.
void BdfRun::fire_crossing(const Crossing& c, double ta, const Eigen::VectorXd& ya) {
  y = ya;
  t = ta;
  restart();
  double hh = std::min(c.t - ta, opt.hmax_s);
  while (t < c.t) {
    hh = std::min(hh, opt.hmax_s);
    const int s2 = gsl_odeiv2_evolve_apply(drv->e, drv->c, drv->s, &gs, &t, c.t, &hh, y.data());
    if (s2 != GSL_SUCCESS) throw NumericalError(std::string("BDF step failed: ") + gsl_strerror(s2));
    ++st.steps;
    ts.push_back(t);
    xs.push_back(y);
    xds.push_back(rate_at(t, y));
    note_configuration();
  }
  prune_boundary(y);
  const auto i = static_cast<std::size_t>(c.element);
  std::vector<int> changed;
  if (c.friction) {
    record_friction(t, c.element, sys.config.friction[i], c.to);
    sys.config.friction[i] = c.to;
    sys.refresh();
    if (c.to == kStick) project_stuck(y);
    changed.push_back(c.element);
  } else {
    events.push_back({t, c.element, sys.config.state[i], c.to});
    sys.config.state[i] = c.to;
    sys.refresh();
    project_onto_breakpoint(y, c.element, c.boundary);
    enter_boundary(c.element, c.boundary);
  }
  settle(t, y, changed);
  restart();
  ++st.restarts;
  xs.back() = y;
  xds.back() = rate_at(t, y);
  note_configuration();
  h = std::min(1e-6, opt.hmax_s);
}

// Located mode: the configuration from the last stored step on, kept where it changes (one entry per step).
void BdfRun::note_configuration() {
  if (sys.mode != BdfEvents::located) return;
  const std::size_t step = ts.size() - 1;
  if (!configs.empty() && configs.back().config == sys.config) return;
  if (!configs.empty() && configs.back().step == step) configs.back().config = sys.config;
  else configs.push_back({step, sys.config});
}

// Located mode, a step without a crossing: the witnesses that moved into their state leave their boundary,
// and at a breakpoint of the input the history restarts and the friction states settle.
void BdfRun::end_located_step() {
  prune_boundary(y);
  if (next_bp < bps.size() && t >= bps[next_bp]) {
    ++next_bp;
    restart();
    ++st.restarts;
    settle(t, y, {});  // a corner of the input may break a stuck element away at once
  }
}

BdfSolution BdfRun::summarize() {
  st.rhs_evaluations = sys.rhs;
  st.jacobian_evaluations = sys.jac;
  st.friction_sign_changes = sys.sign_changes;
  st.rejected_steps = drv->e->failed_steps;
  SolverSummary sum;
  sum.solver = opt.events == BdfEvents::step_over ? "bdf step-over" : "bdf located";
  sum.termination = Termination::reached_end_time;
  sum.events = events.size();
  sum.evaluations = sys.rhs;
  sum.segments = st.steps;
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return BdfSolution(std::move(model_ptr), std::move(ts), std::move(xs), std::move(xds), std::move(events), st, sum,
                     excitation, opt.events, std::move(configs));
}

// x' at (tt, x), for the output: not counted as solver work, and leaving step-over mode's sign record as it was.
Eigen::VectorXd BdfRun::rate_at(double tt, const Eigen::VectorXd& x) {
  Eigen::VectorXd f(2 * n);
  const std::vector<std::int8_t> signs = sys.last_signs;
  const std::size_t changes = sys.sign_changes;
  rhs_fn(tt, x.data(), f.data(), &sys);
  --sys.rhs;  // output only, not solver work
  sys.last_signs = signs;
  sys.sign_changes = changes;
  return f;
}

void BdfRun::restart() {
  gsl_odeiv2_evolve_reset(drv->e);
  gsl_odeiv2_step_reset(drv->s);
}

void BdfRun::friction_witnesses() {
  fwits.clear();
  for (int e : fric) {
    const std::int8_t s = Model::friction_state(sys.config, e);
    if (s != kStick) {
      fwits.push_back({e, kStick, -1});
      continue;
    }
    const auto j = static_cast<int>(std::find(sys.stuck.begin(), sys.stuck.end(), e) - sys.stuck.begin());
    fwits.push_back({e, kSlipPositive, j});
    fwits.push_back({e, kSlipNegative, j});
  }
}

double BdfRun::fvalue(const FrictionWitness& w, double tt, const Eigen::VectorXd& x) const {
  const double Tf = model.element(w.element).friction_N_m;
  if (w.stuck_index < 0) {
    const double sigma = Model::friction_state(sys.config, w.element) > 0 ? 1.0 : -1.0;
    return sigma * model.twist(w.element, x.tail(n));
  }
  const double lambda = sys.L.row(w.stuck_index).dot(sys.load(tt, x));
  return w.to == kSlipPositive ? Tf - lambda : Tf + lambda;
}

// Records a friction change of element e at tt as the exact solver's `fire` does: a slip that sticks and
// breaks away again at the same instant is one event (slip+ -> slip-), a round trip to the same state none.
void BdfRun::record_friction(double tt, int e, std::int8_t from, std::int8_t to) {
  if (!events.empty() && events.back().friction && events.back().element == e && events.back().t_s == tt &&
      events.back().to == kStick) {
    if (events.back().from == to) events.pop_back();
    else events.back().to = to;
    return;
  }
  events.push_back({tt, e, from, to, true});
}

// Sets the stuck twist rates to exactly zero (to rounding) by the mass-weighted projection
// theta_dot -= J^-1 G M^-1 G^T theta_dot, which keeps the momentum J theta_dot in the directions
// the constraint leaves free.
void BdfRun::project_stuck(Eigen::VectorXd& x) const {
  if (sys.stuck.empty()) return;
  // M^-1 G^T theta_dot = L J theta_dot.
  x.tail(n) -= sys.Jinv.cwiseProduct(sys.G * (sys.L * model.J().cwiseProduct(x.tail(n))));
}

// The value at x of the witness on boundary b of element e in the current state (NaN: none).
double BdfRun::boundary_value(int e, int b, const Eigen::VectorXd& x) const {
  if (b == kSlipEnd) {
    const std::int8_t s = Model::friction_state(sys.config, e);
    return s == kStick ? std::numeric_limits<double>::quiet_NaN() : (s > 0 ? 1.0 : -1.0) * model.twist(e, x.tail(n));
  }
  for (const BoundaryWitness& w : model.witnesses(e, sys.config.state[static_cast<std::size_t>(e)]))
    if (w.boundary == b) return w.value(model.twist(e, x.head(n)));
  return std::numeric_limits<double>::quiet_NaN();
}

// Element e switched across boundary b (a breakpoint, or kSlipEnd for a slip's start): its earlier entry of
// the same kind is void.
void BdfRun::enter_boundary(int e, int b) {
  std::erase_if(on_boundary, [&](const std::pair<int, int>& p) { return p.first == e && (p.second == kSlipEnd) == (b == kSlipEnd); });
  on_boundary.emplace_back(e, b);
}

// At the end of a step (state x): a witness that has moved into its state (> 0) is no longer on its boundary.
void BdfRun::prune_boundary(const Eigen::VectorXd& x) {
  std::erase_if(on_boundary, [&](const std::pair<int, int>& p) { return !(boundary_value(p.first, p.second, x) <= 0.0); });
}

// Puts a clearance or curve element that has just crossed breakpoint `boundary` exactly on it: theta moves
// by the mass-weighted correction -J^-1 g^T (psi - psi_b) / (g J^-1 g^T), no larger than the BDF's error
// between the located crossing and the step redone to it. Its new state's witness then starts at zero
// (to rounding) rather than up to a step's error outside its state, where a return through the boundary
// would not be seen.
void BdfRun::project_onto_breakpoint(Eigen::VectorXd& x, int e, int boundary) const {
  const Eigen::RowVectorXd g = model.twist_row(e);
  const double level = model.breakpoints(e)[static_cast<std::size_t>(boundary)];
  const Eigen::VectorXd Jig = sys.Jinv.cwiseProduct(g.transpose());
  x.head(n) -= Jig * ((g.dot(x.head(n)) - level) / g.dot(Jig));
}

// Every friction witness that fails at this instant fires, pass after pass, until none does (the exact
// solver's segment start). `changed` holds the elements that changed state at this instant.
void BdfRun::settle(double tt, Eigen::VectorXd& x, std::vector<int> changed) {
  if (sys.mode != BdfEvents::located || fric.empty()) return;
  const int max_passes = 2 * static_cast<int>(fric.size()) + 2;
  for (int pass = 0;; ++pass) {
    friction_witnesses();
    Configuration next = sys.config;
    bool any = false, sticks = false;
    for (const FrictionWitness& w : fwits) {
      const auto i = static_cast<std::size_t>(w.element);
      if (next.friction[i] != sys.config.friction[i]) continue;  // one change per element per pass
      // A slip entered at this instant starts on its boundary, psi_dot = 0, heading out by construction:
      // its breakaway found T_f -+ lambda < 0, i.e. sigma psi_ddot > 0, or = 0 at a breakaway located on a
      // smooth input, where the next derivative (lambda_dot) takes over. Its sign at this instant is
      // rounding, so it does not fire here (the exact solver's on-boundary rule, simulate.cpp).
      if (w.stuck_index < 0 && std::find(changed.begin(), changed.end(), w.element) != changed.end()) continue;
      if (!(fvalue(w, tt, x) < 0.0)) continue;
      record_friction(tt, w.element, sys.config.friction[i], w.to);
      next.friction[i] = w.to;
      sticks = sticks || w.to == kStick;
      changed.push_back(w.element);
      any = true;
    }
    if (!any) {
      for (int e : changed)
        if (Model::friction_state(sys.config, e) != kStick) enter_boundary(e, kSlipEnd);
      return;
    }
    if (pass + 1 >= max_passes)
      throw NumericalError("BDF friction event storm: more than " + std::to_string(max_passes) +
                           " friction changes at t = " + std::to_string(tt));
    sys.config = next;
    sys.refresh();
    if (sticks) project_stuck(x);
  }
}

}  // namespace

BdfSolution simulate_bdf(std::shared_ptr<const Model> model_ptr, const Excitation& excitation,
                         const InitialState& initial, double t0, double t_end, const BdfOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::string err;
  if (!opt.IsValid(&err)) throw InputError("options", "bdf", err);
  gsl_set_error_handler_off();
  return BdfRun(std::move(model_ptr), excitation, initial, t0, t_end, opt, wall0).run();
}

}  // namespace clunk
