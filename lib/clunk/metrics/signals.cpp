#include "clunk/metrics/signals.hpp"
#include "clunk/metrics/signals_internal.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_roots.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "clunk/errors.hpp"
#include "clunk/solver/event_locator.hpp"
#include "clunk/util/number_text.hpp"

namespace clunk {

SegmentScalar::SegmentScalar(const Solution& sol, const Quantity& q, std::size_t seg, bool derivative)
    : seg_(&sol.segments()[seg]) {
  const SpectralPropagator& p = *seg_->propagator;
  const Model& m = sol.model();
  const int n = m.n_inertias();
  // Functionals on the balanced state x~ = [theta; theta_dot / w0]: g.x~, g.x~', g.x~''.
  Eigen::RowVectorXd g0 = Eigen::RowVectorXd::Zero(2 * n), g1 = g0, g2 = g0;
  // Order k of the time derivative of x~ that the quantity's value uses: omega -> x~ (velocity part),
  // alpha -> x~', jerk -> x~'', twist -> x~, torque -> x~ and x~'. `derivative` adds one.
  if (derivative && q.kind == Quantity::Kind::jerk) throw std::logic_error("the derivative of jerk is not available");
  const int shift = derivative ? 1 : 0;
  const auto put = [&](int order, int index, double v) {
    Eigen::RowVectorXd& g = order == 0 ? g0 : order == 1 ? g1 : g2;
    g(index) += v;
  };
  const auto twist_rows = [&](int e, int order, double scale) {
    for (const TwistTerm& t : m.terms(e)) put(order, t.inertia, t.gain * scale);
  };
  double friction = 0.0;  // slipping_torque's +-T_f, added to the spring's constant below
  switch (q.kind) {
    case Quantity::Kind::omega: put(shift, n + q.index, p.w0()); break;
    case Quantity::Kind::alpha: put(1 + shift, n + q.index, p.w0()); break;
    case Quantity::Kind::jerk: put(2, n + q.index, p.w0()); break;
    case Quantity::Kind::twist: twist_rows(q.index, shift, 1.0); break;
    case Quantity::Kind::slipping_torque:
      if (m.element(q.index).has_friction()) {
        const std::int8_t fs = Model::friction_state(p.config(), q.index);
        if (fs == kStick) throw std::logic_error("a stuck friction element's torque is a constraint torque");
        if (!derivative) friction = m.friction_torque(q.index, fs, 0.0);
      }
      [[fallthrough]];
    case Quantity::Kind::element_torque: {
      const std::int8_t st = p.config().state[static_cast<std::size_t>(q.index)];
      const Piece& pc = m.piece(q.index, st);
      if (m.spring_active(q.index, st)) {
        twist_rows(q.index, shift, pc.slope_N_m_per_rad);
        if (!derivative) constant_ = pc.offset_N_m();
      }
      if (m.damper_active(q.index, st)) twist_rows(q.index, 1 + shift, pc.damping_N_m_s_per_rad);
      break;
    }
  }
  if (q.kind == Quantity::Kind::slipping_torque) constant_ += friction;
  if (shift + 1 > 2 && q.kind == Quantity::Kind::alpha) throw std::logic_error("third derivative not available");
  // A functional that reads nothing is the zero row, exactly (no product with the basis).
  const auto row = [&](const Eigen::RowVectorXd& g) {
    return g.isZero(0.0) ? Eigen::RowVectorXcd::Zero(p.n_state()).eval() : p.functional(g);
  };
  // A clearance's twist is the event search's own witness row, which a small model's decomposition keeps
  // (SpectralPropagator::twist_functional: the same product, formed once).
  if (is_kept_twist(m, q, derivative))
    p.twist_functional(m, q.index, r0_);
  else
    r0_ = row(g0);
  r1_ = row(g1);
  r2_ = row(g2);
  need1_ = !g1.isZero(0.0);
  need2_ = g2.cwiseAbs().maxCoeff() > 0.0;
}

double SegmentScalar::operator()(double t) const {
  const SpectralPropagator& p = *seg_->propagator;
  p.evaluate(seg_->coeffs, t - seg_->t_begin_s, c_, cd_);
  double v = real_dot(r0_, c_) + real_dot(r1_, cd_) + constant_;
  if (need2_) {
    p.second_derivative(seg_->coeffs, cd_, cdd_);
    v += real_dot(r2_, cdd_);
  }
  return v;
}

void SegmentScalar::state_row(Eigen::RowVectorXcd& p, double& k0, double& k1) const {
  const SpectralPropagator& prop = *seg_->propagator;
  const ModalCoeffs& k = seg_->coeffs;
  // Re(r1 c') = Re(P1 c) + a0 + a1 tau; Re(r2 c'') = d/dtau Re(r2 c') = Re(P2 c') + b1
  //           = Re(P22 c) + c0 + b1 + c1 tau.
  double a0 = 0.0, a1 = 0.0, b0 = 0.0, b1 = 0.0, c0 = 0.0, c1 = 0.0;
  // A zero row on c' adds nothing (derivative_row of it is zero, and a0 = a1 = 0).
  if (need1_) p = r0_ + prop.derivative_row(r1_, k, a0, a1);
  else p = r0_;
  if (need2_) p += prop.derivative_row(prop.derivative_row(r2_, k, b0, b1), k, c0, c1);
  k0 = constant_ + a0 + c0 + b1;
  k1 = a1 + c1;
}

void SegmentScalar::state_row(const Solution& sol, const Quantity& q, std::size_t seg, bool derivative,
                              Eigen::RowVectorXcd& p, double& k0, double& k1) {
  if (is_kept_twist(sol.model(), q, derivative)) {  // r0 alone, no constant: state_row would copy it
    sol.segments()[seg].propagator->twist_functional(sol.model(), q.index, p);
    k0 = k1 = 0.0;
    return;
  }
  SegmentScalar(sol, q, seg, derivative).state_row(p, k0, k1);
}

void StateRowCache::state_row(const Solution& sol, const Quantity& q, std::size_t seg, bool derivative,
                              Eigen::RowVectorXcd& p, double& k0, double& k1) {
  const Segment& sg = sol.segments()[seg];
  const SpectralPropagator& prop = *sg.propagator;
  Entry* e = nullptr;
  for (Entry& x : entries_)
    if (x.prop == sg.propagator && x.q.kind == q.kind && x.q.index == q.index && x.derivative == derivative) {
      e = &x;
      break;
    }
  if (!e) {
    Entry& n = entries_.emplace_back();
    n.prop = sg.propagator;
    n.q = q;
    n.derivative = derivative;
    n.kept = SegmentScalar::is_kept_twist(sol.model(), q, derivative);
    if (n.kept) {
      prop.twist_functional(sol.model(), q.index, n.p);
    } else {
      // SegmentScalar::state_row's rows; its constants are formed per segment below, by the same sums.
      const SegmentScalar s(sol, q, seg, derivative);
      double unused0 = 0.0, unused1 = 0.0;
      n.r1 = s.r1_;
      n.r2 = s.r2_;
      n.constant = s.constant_;
      n.need1 = s.need1_;
      n.need2 = s.need2_;
      n.p = n.need1 ? (s.r0_ + prop.derivative_row(s.r1_, sg.coeffs, unused0, unused1)).eval() : s.r0_;
      if (n.need2) {
        n.d2 = prop.derivative_row(s.r2_, sg.coeffs, unused0, unused1);
        n.p += prop.derivative_row(n.d2, sg.coeffs, unused0, unused1);
      }
    }
    e = &n;
  }
  p = e->p;
  if (e->kept) {
    k0 = k1 = 0.0;
    return;
  }
  double a0 = 0.0, a1 = 0.0, b0 = 0.0, b1 = 0.0, c0 = 0.0, c1 = 0.0;
  if (e->need1) prop.input_terms(e->r1, sg.coeffs, a0, a1);
  if (e->need2) {
    prop.input_terms(e->r2, sg.coeffs, b0, b1);
    prop.input_terms(e->d2, sg.coeffs, c0, c1);
  }
  k0 = e->constant + a0 + c0 + b1;
  k1 = a1 + c1;
}

double StateRowCache::value(const Solution& sol, const Quantity& q, double t_s) {
  const std::size_t seg = sol.segment_index(t_s);
  double k0 = 0.0, k1 = 0.0;
  state_row(sol, q, seg, false, p_, k0, k1);
  const Segment& sg = sol.segments()[seg];
  const double tau = t_s - sg.t_begin_s;
  // The coordinates alone (evaluate's c bit for bit, without the rates), into reused storage.
  sg.propagator->exponentials(sg.coeffs, tau, pt_);
  sg.propagator->evaluate(sg.coeffs, pt_, c_, cd_, false);
  const double v = real_dot(p_, c_) + k0 + k1 * tau;
  if (!std::isfinite(v)) throw NumericalError("non-finite state at t = " + std::to_string(t_s));
  return v;
}

namespace {
int sgn(double v) { return v > 0.0 ? 1 : v < 0.0 ? -1 : 0; }
}  // namespace

std::size_t analysis_scan_budget(const Solution& sol) {
  const SolverSummary& s = sol.summary();
  return s.max_scan_intervals > s.scan_intervals ? s.max_scan_intervals - s.scan_intervals : 0;
}

void charge_analysis_scan(EventLocator& loc, const Solution& sol, const SpectralPropagator& p, double t_s) {
  std::size_t& left = loc.scan_budget(&sol, analysis_scan_budget(sol));
  if (left > 0) {
    --left;
    return;
  }
  const SolverSummary& s = sol.summary();
  const double rate = p.max_rate();
  throw NumericalError("scan limit: the analysis of the solution (metrics, studies) needs more than the " +
                       std::to_string(analysis_scan_budget(sol)) + " scan intervals its run left of max_scan_intervals = " +
                       std::to_string(s.max_scan_intervals) + " (the run took " + std::to_string(s.scan_intervals) +
                       ") before t = " + number_text(t_s) + " s; the fastest mode of the configuration (|lambda| = " +
                       number_text(rate) + " 1/s, f_n = " + number_text(rate / (2.0 * std::numbers::pi)) +
                       " Hz) sets its interval (a quarter period, " + number_text(0.5 * std::numbers::pi / rate) + " s)");
}

std::optional<double> first_extremum(const Solution& sol, const Quantity& q, double t0, double t1, int from_sign,
                                     int* found_sign) {
  EventLocator loc;
  return first_extremum(sol, q, t0, t1, from_sign, found_sign, loc);
}

std::optional<double> first_extremum(const Solution& sol, const Quantity& q, double t0, double t1, int from_sign,
                                     int* found_sign, EventLocator& loc) {
  StateRowCache rows;
  return first_extremum(sol, q, t0, t1, from_sign, found_sign, loc, rows);
}

std::optional<double> first_extremum(const Solution& sol, const Quantity& q, double t0, double t1, int from_sign,
                                     int* found_sign, EventLocator& loc, StateRowCache& rows) {
  t1 = std::min(t1, sol.t_end());
  if (!(t1 > t0)) return std::nullopt;
  constexpr double kTol = 1e-13;  // s: the event search's tolerance, and the step off a root
  int prev = 0;  // sign of the derivative at the end of the previous piece (0 = none yet)
  const auto matches = [&](int a, int b) { return a != 0 && b == -a && (from_sign == 0 || a == from_sign); };
  // The locator's storage, reused from segment to segment and from search to search.
  Sample &A = loc.scratch_sample(0), &B = loc.scratch_sample(1);
  Witness &plus = loc.scratch_witness(0), &w = loc.scratch_witness(1);
  for (std::size_t seg = sol.segment_index(t0); seg < sol.segments().size(); ++seg) {
    const Segment& sg = sol.segments()[seg];
    const double a = std::max(t0, sg.t_begin_s), b = std::min(t1, sg.t_end_s);
    if (a > t1) break;
    if (!(b > a)) continue;
    const SpectralPropagator& p = *sg.propagator;
    // The derivative on this segment, W(tau) = Re(r c) + k0 + k1 tau; the witness is cur W (positive
    // until W changes sign from cur).
    // W = +1 times the derivative; the witness of a search is cur W (its kernel is the same).
    rows.state_row(sol, q, seg, true, plus.p, plus.kappa, plus.kappa1);
    plus.sigma = 1.0;  // the locator's witness may come from another search
    loc.bind(&p, &sg.coeffs, kTol, sg.t_begin_s);
    loc.prepare(plus);
    const auto W = [&](const Sample& s) { return loc.value_at(plus, s); };
    const double tb = b - sg.t_begin_s;
    double ta = a - sg.t_begin_s;
    loc.point(ta, A);
    int cur = sgn(W(A));
    if (prev != 0 && matches(prev, cur) && a > t0) {
      if (found_sign) *found_sign = prev;
      return a;  // a kink at the segment boundary
    }
    // A quarter period of the fastest mode (measured: 1/8 to 1/32, or 1/2 to 2 periods, cost more).
    const double H = p.max_rate() > 0.0 ? 0.5 * std::numbers::pi / p.max_rate() : tb - ta;
    while (ta < tb) {
      // On a zero of the derivative (where the piece starts, or a root passed over): the sign just after it.
      for (int step = 1; cur == 0 && step <= 8 && ta < tb; ++step) {
        ta = std::min(tb, ta + kTol);
        loc.point(ta, A);
        cur = sgn(W(A));
      }
      if (cur == 0) break;
      // The first sign change of the derivative from cur, certified scan interval by scan interval.
      w = plus;
      w.sigma = cur;
      w.kappa = cur * plus.kappa;
      w.kappa1 = cur * plus.kappa1;
      std::optional<double> root;
      while (!root && ta < tb) {
        const double tn = std::min(ta + H, tb);
        charge_analysis_scan(loc, sol, p, sg.t_begin_s + ta);
        loc.step(A, H, tn, B);
        root = loc.find_first(w, A, B);
        if (!root) {
          std::swap(A, B);
          ta = tn;
        }
      }
      if (!root) break;
      if (matches(cur, -cur)) {
        if (found_sign) *found_sign = cur;
        return sg.t_begin_s + *root;
      }
      // A sign change the other way: go on from the root with the sign it changed to (0 if on it exactly).
      ta = *root;
      loc.point(ta, A);
      cur = sgn(W(A)) == -cur ? -cur : 0;
    }
    loc.point(tb, B);
    if (const int end = sgn(W(B)); end != 0) prev = end;
    else if (cur != 0) prev = cur;
  }
  return std::nullopt;
}

double certified_minimum(const Solution& sol, const Quantity& q, double sign, double t0, double t1, double eps) {
  EventLocator loc;
  return certified_minimum(sol, q, sign, t0, t1, eps, loc);
}

double certified_minimum(const Solution& sol, const Quantity& q, double sign, double t0, double t1, double eps,
                         EventLocator& loc) {
  return certified_minimum_at(sol, q, sign, t0, t1, eps, loc).value;
}

CertifiedMinimum certified_minimum_at(const Solution& sol, const Quantity& q, double sign, double t0, double t1,
                                      double eps) {
  EventLocator loc;
  return certified_minimum_at(sol, q, sign, t0, t1, eps, loc);
}

CertifiedMinimum certified_minimum_at(const Solution& sol, const Quantity& q, double sign, double t0, double t1,
                                      double eps, EventLocator& loc) {
  t1 = std::min(t1, sol.t_end());
  Extremum best;
  double t_best = t0;  // where best.value is taken: best.tau in the segment that last lowered it
  Sample &lo = loc.scratch_sample(0), &hi = loc.scratch_sample(1);  // the locator's storage, reused
  Witness& w = loc.scratch_witness(0);
  for (std::size_t seg = sol.segment_index(t0); seg < sol.segments().size(); ++seg) {
    const Segment& sg = sol.segments()[seg];
    const double a = std::max(t0, sg.t_begin_s), b = std::min(t1, sg.t_end_s);
    if (a > t1) break;
    if (b < a) continue;
    const SpectralPropagator& p = *sg.propagator;
    // q as a witness: sign (Re(p c) + k0 + k1 tau); a twist or a speed is a row alone (k0 = k1 = 0).
    SegmentScalar::state_row(sol, q, seg, false, w.p, w.kappa, w.kappa1);
    w.sigma = sign;
    w.kappa *= sign;
    w.kappa1 *= sign;
    loc.bind(&p, &sg.coeffs, 1e-13, sg.t_begin_s);
    loc.prepare(w);
    const double h = p.max_rate() > 0.0 ? 0.5 * std::numbers::pi / p.max_rate() : b - a;
    // In the segment's local time, where the scan steps its points (EventLocator::step).
    const double ta0 = a - sg.t_begin_s, te = b - sg.t_begin_s;
    loc.point(ta0, lo);
    if (!(te > ta0)) {
      if (const double v = loc.value_at(w, lo); v < best.value) best.value = v, t_best = a;
      continue;
    }
    // The interval doubles while whole intervals are excluded at once, as the event scan's does (only the
    // cost depends on it), and returns to the quarter period when one is not.
    for (double ta = ta0, step = h; ta < te;) {
      const double tb = std::min(ta + step, te);
      charge_analysis_scan(loc, sol, p, sg.t_begin_s + ta);
      loc.step(lo, step, tb, hi);
      const double before = best.value;
      loc.lower_minimum(w, lo, hi, eps, best);
      if (best.value != before) t_best = sg.t_begin_s + best.tau;
      step = loc.last_excluded_at_once() ? 2.0 * step : h;
      std::swap(lo, hi);
      ta = tb;
    }
  }
  if (!std::isfinite(best.value)) throw NumericalError("certified_minimum: empty or non-finite interval");
  return {best.value, t_best};
}

namespace {
struct IntegrandContext {
  const std::function<double(std::size_t, double)>* g;
  std::size_t seg;
};
double integrand(double t, void* p) {
  auto* c = static_cast<IntegrandContext*>(p);
  return (*c->g)(c->seg, t);
}
}  // namespace

double integrate_on_segments(const Solution& sol, const std::function<double(std::size_t, double)>& g, double t0,
                             double t1, const std::vector<double>& breaks, double epsrel) {
  gsl_set_error_handler_off();
  t1 = std::min(t1, sol.t_end());
  if (!(t1 > t0)) return 0.0;
  std::unique_ptr<gsl_integration_workspace, void (*)(gsl_integration_workspace*)> ws(
      gsl_integration_workspace_alloc(1000), gsl_integration_workspace_free);
  double total = 0.0;
  for (std::size_t seg = sol.segment_index(t0); seg < sol.segments().size(); ++seg) {
    const Segment& sg = sol.segments()[seg];
    const double a = std::max(t0, sg.t_begin_s), b = std::min(t1, sg.t_end_s);
    if (a >= t1) break;
    if (!(b > a)) continue;
    std::vector<double> cuts{a};
    for (double x : breaks)
      if (x > a && x < b) cuts.push_back(x);
    cuts.push_back(b);
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      IntegrandContext ctx{&g, seg};
      gsl_function F{&integrand, &ctx};
      double r = 0.0, err = 0.0;
      const int st = gsl_integration_qag(&F, cuts[i], cuts[i + 1], 0.0, epsrel, 1000, GSL_INTEG_GAUSS61, ws.get(), &r, &err);
      if (st != GSL_SUCCESS && st != GSL_EROUND)
        throw NumericalError(std::string("quadrature failed: ") + gsl_strerror(st));
      total += r;
    }
  }
  return total;
}

}  // namespace clunk
