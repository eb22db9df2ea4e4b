#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/metrics/impulse_metrics_internal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <sstream>

#include "clunk/metrics/signals_internal.hpp"
#include "clunk/solver/event_locator.hpp"

namespace clunk {

double Window::xi_per_s() const { return std::log(0.1) / tw2_s; }

double Window::weight(double dt) const {
  if (dt < 0.0) return 0.0;
  if (dt < tw1_s) return 1.0;
  return std::exp(xi_per_s() * (dt - tw1_s));
}

bool Window::IsValid(std::string* error) const {
  std::ostringstream s;
  if (!(tw1_s > 0.0) || !std::isfinite(tw1_s)) s << "tw1 = " << tw1_s << ". Violated constraint: tw1 > 0";
  else if (!(tw2_s > 0.0) || !std::isfinite(tw2_s)) s << "tw2 = " << tw2_s << ". Violated constraint: tw2 > 0";
  else return true;
  if (error) *error = s.str();
  return false;
}

double windowed_mean_square(const Solution& sol, const std::function<double(std::size_t, double)>& f, double tp,
                            const Window& w) {
  const double T = w.tw1_s + w.tw2_s;
  const double integral = integrate_on_segments(
      sol,
      [&](std::size_t seg, double t) {
        const double v = f(seg, t) * w.weight(t - tp);
        return v * v;
      },
      tp, tp + T, {tp + w.tw1_s}, 1e-11);
  return integral / T;
}

namespace {
using cd = std::complex<double>;

// 1/i for the series below (a product instead of a division in each step).
constexpr auto kInv = [] {
  std::array<double, 29> v{};
  for (std::size_t i = 1; i < v.size(); ++i) v[i] = 1.0 / static_cast<double>(i);
  return v;
}();

// psi_m(z) = integral_0^1 x^m e^{z x} dx, m = 0, 1, 2, given ez = e^z.
void psi012(cd z, cd ez, cd psi[3]) {
  if (std::norm(z) < 0.25) {
    // sum_k z^k / (k! (k + m + 1)); the terms beyond k = 25 are below 1/26! < 3e-27, and the sum stops
    // once a term is below 1e-20 (for |z| < 1 the integrand of psi_m turns by under 1 rad and is at least
    // e^{-1} in modulus, so |psi_m| > cos(1) e^{-1} / (m + 1) > 0.06). For 1/2 <= |z| < 1 the closed forms
    // below are within 3, 13 and 80 eps (psi_0, psi_1, psi_2; the worst of 20000 points against 40-digit
    // quadrature), and the series' chain of up to 25 dependent products cost more than that is worth.
    // psi_2 alone by the series, then psi_1 and psi_0 by the downward recurrence psi_m = (e^z - z psi_{m+1})
    // / (m + 1) (integration by parts), which divides psi_2's error by at least 2 / |z| > 2 at each step.
    cd p2 = 0.0;
    cd term = 1.0;
    for (std::size_t k = 0; k <= 25; ++k) {
      p2 += term * kInv[k + 3];
      term *= z * kInv[k + 1];
      if (std::norm(term) < 1e-40) break;
    }
    psi[2] = p2;
    psi[1] = 0.5 * (ez - z * p2);
    psi[0] = ez - z * psi[1];
    return;
  }
  const cd iz = std::conj(z) / std::norm(z);
  psi[0] = (ez - 1.0) * iz;
  psi[1] = (ez - psi[0]) * iz;
  psi[2] = (ez - 2.0 * psi[1]) * iz;
}

// psi_0 alone, (e^z - 1)/z = sum z^k / (k + 1)!: for |z| < 0.1 by Horner's rule, 1 + z/2 (1 + z/3 (1 + ...
// z/top)), to a degree set by |z|: the first term left out, |z|^top / (top + 1)!, is at the top of each range
// 2.5e-19 (|z| = 0.01, top = 7), 2e-20 (0.1, 11), against |psi_0| > 0.95 for |z| < 0.1. Beyond, the closed
// form from the given e^z (a product of the modes' exponentials, a few roundings of it): its relative error,
// a few eps |e^z| / |e^z - 1|, is below 40 eps from |z| = 0.1 on, and the series' chain of dependent
// products (up to 20 of them for |z| < 1) was most of Q7's time.
cd psi0(cd z, cd ez) {
  if (const double r2 = std::norm(z); r2 < 1e-2) {
    const int top = r2 < 1e-4 ? 7 : 11;
    cd s = 1.0;
    for (int i = top; i >= 2; --i) s = 1.0 + z * (s * kInv[static_cast<std::size_t>(i)]);
    return s;
  }
  return (ez - 1.0) * (std::conj(z) / std::norm(z));
}

// The per-window storage of piece_integral: the velocity row of the body per decomposition (the pieces of
// a window share a few configurations), and the piece's vectors (no allocation once sized).
struct PieceScratch {
  std::vector<std::pair<const SpectralPropagator*, Eigen::RowVectorXcd>> rows;
  Eigen::RowVectorXd g;
  Eigen::VectorXcd c, cdot;
  ModalPoint pt;
  std::vector<cd> E, ez;
  const Eigen::RowVectorXcd& row(const SpectralPropagator& p, int n, int body) {
    for (const auto& [q, r] : rows)
      if (q == &p) return r;
    g.setZero(2 * n);
    g(n + body) = p.w0();
    rows.emplace_back(&p, p.functional(g));
    return rows.back().second;
  }
};

// Closed form of the integral of (theta_ddot_i W0 e^{xi (t - a)})^2 over the piece [a, b] of segment seg, or
// nullopt if it cannot be formed (non-finite); adds its rounding estimate to `rounding`.
std::optional<double> piece_integral(const Solution& sol, std::size_t seg, int body, double a, double b, double W0,
                                     double xi, double& rounding, PieceScratch& w) {
  const Segment& sg = sol.segments()[seg];
  const SpectralPropagator& p = *sg.propagator;
  const int n = sol.model().n_inertias();
  const int mr = p.n_rigid(), ms = p.n_free(), m = mr + ms, nq = p.n_modal();
  const Eigen::RowVectorXcd& r = w.row(p, n, body);
  for (int i = 0; i < mr; ++i)
    if (r(i) != 0.0) return std::nullopt;  // rigid displacements carry no velocity by construction
  const double tau = a - sg.t_begin_s, h = b - a;
  Eigen::VectorXcd& cdot = w.cdot;
  p.exponentials(sg.coeffs, tau, w.pt);  // evaluate(coeffs, tau, ...) bit for bit, in reused storage
  p.evaluate(sg.coeffs, w.pt, w.c, cdot);
  const Eigen::VectorXcd& lam = p.eigenvalues();
  std::vector<cd>& E = w.E;
  std::vector<cd>& ez = w.ez;
  E.resize(static_cast<std::size_t>(nq));
  ez.resize(static_cast<std::size_t>(nq));
  cd F = 0.0, G = 0.0;
  double S = 0.0;
  for (int q = 0; q < nq; ++q) {
    const int j = m + q;
    const cd shift = sg.coeffs.b1(j) / lam(q);
    E[static_cast<std::size_t>(q)] = r(j) * (cdot(j) + shift);
    F -= r(j) * shift;
    const int qc = p.conjugate_of(q);
    ez[static_cast<std::size_t>(q)] = qc < q ? std::conj(ez[static_cast<std::size_t>(qc)]) : std::exp(lam(q) * h);
    S += std::abs(E[static_cast<std::size_t>(q)]) + std::abs(r(j) * shift);
  }
  for (int j = mr; j < m; ++j) {
    F += r(j) * cdot(j);
    G += r(j) * sg.coeffs.b1(j);
    S += std::abs(r(j) * cdot(j)) + std::abs(r(j) * sg.coeffs.b1(j)) * h;
  }
  const double e2x = std::exp(2.0 * xi * h);
  cd psi[3];
  cd sum = 0.0;
  // The integrand is real, so the term of a pair of modes and the term of their conjugates are each other's
  // conjugates: only the real part is kept, so one term of each such orbit is formed, counted twice (a pair
  // that is its own conjugate, two real modes or a mode and its conjugate, once).
  for (int j = 0; j < nq; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const int jc = p.conjugate_of(j);
    for (int k = j; k < nq; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      const int kc = p.conjugate_of(k);
      const int lo = std::min(jc, kc), hi = std::max(jc, kc);
      if (lo < j || (lo == j && hi < k)) continue;  // the conjugate pair (lo, hi) comes first and stands for it
      const double orbit = lo == j && hi == k ? 1.0 : 2.0;
      sum += orbit * (k == j ? 1.0 : 2.0) * E[uj] * E[uk] * h * psi0((lam(j) + lam(k) + 2.0 * xi) * h, ez[uj] * ez[uk] * e2x);
    }
    if (jc < j) continue;  // counted with its conjugate
    psi012((lam(j) + 2.0 * xi) * h, ez[uj] * e2x, psi);
    sum += (jc == j ? 2.0 : 4.0) * E[uj] * (F * h * psi[0] + G * h * h * psi[1]);
  }
  psi012(cd(2.0 * xi * h), cd(e2x), psi);
  sum += F * F * h * psi[0] + 2.0 * F * G * h * h * psi[1] + G * G * h * h * h * psi[2];
  const double value = W0 * W0 * sum.real();
  if (!std::isfinite(value)) return std::nullopt;
  rounding += 64.0 * std::numeric_limits<double>::epsilon() * S * S * h * W0 * W0;
  return value;
}
}  // namespace

double windowed_mean_square_acceleration(const Solution& sol, int body, double tp, const Window& w) {
  const double T = w.tw1_s + w.tw2_s;
  const double t1 = std::min(tp + T, sol.t_end()), tk = tp + w.tw1_s;
  if (!(t1 > tp)) return 0.0;
  // Closed form on every piece; if a piece cannot be formed, or the rounding estimate of the whole is above
  // 1e-11 of its value, the window is integrated by adaptive quadrature instead.
  double total = 0.0, rounding = 0.0;
  bool closed = true;
  PieceScratch scratch;
  for (std::size_t seg = sol.segment_index(tp); seg < sol.segments().size() && closed; ++seg) {
    const Segment& sg = sol.segments()[seg];
    const double a = std::max(tp, sg.t_begin_s), b = std::min(t1, sg.t_end_s);
    if (a >= t1) break;
    if (!(b > a)) continue;
    // The flat part of the window, then the decaying part.
    for (const auto& [lo, hi] : {std::pair{a, std::min(b, tk)}, std::pair{std::max(a, tk), b}}) {
      if (!(hi > lo)) continue;
      const bool flat = hi <= tk;
      const auto v = piece_integral(sol, seg, body, lo, hi, flat ? 1.0 : w.weight(lo - tp), flat ? 0.0 : w.xi_per_s(), rounding, scratch);
      closed = closed && v.has_value();
      if (v) total += *v;
    }
  }
  if (closed && rounding <= 1e-11 * std::abs(total)) return total / T;
  std::size_t cached = static_cast<std::size_t>(-1);
  std::optional<SegmentScalar> accel;
  return windowed_mean_square(
      sol,
      [&](std::size_t seg, double t) {
        if (seg != cached) {
          accel.emplace(sol, Quantity{Quantity::Kind::alpha, body}, seg, false);
          cached = seg;
        }
        return (*accel)(t);
      },
      tp, w);
}

double contact_end(const Solution& sol, const Impact& im, int element) {
  for (const Event& ev : sol.events())
    if (ev.element == element && !ev.friction && ev.t_s > im.t_s && ev.to == 0) return ev.t_s;
  return sol.t_end();
}

namespace {
// First peak after tp in sense s of quantity q (its rate turns from s to -s) before t_end; else t_end.
double first_peak(const Solution& sol, const Quantity& q, double tp, double t_end, int s, bool& interrupted,
                  EventLocator& loc, StateRowCache& rows) {
  auto r = first_extremum(sol, q, tp, t_end, s, nullptr, loc, rows);
  interrupted = !r;
  return r ? *r : t_end;
}
}  // namespace

ImpactMetrics impact_metrics(const Solution& sol, const Impact& im, double t_contact_end, const MetricOptions& opt) {
  EventLocator loc;
  return impact_metrics(sol, im, t_contact_end, opt, loc);
}

ImpactMetrics impact_metrics(const Solution& sol, const Impact& im, double t_contact_end, const MetricOptions& opt,
                             EventLocator& loc) {
  StateRowCache rows;
  return impact_metrics(sol, im, t_contact_end, opt, loc, rows);
}

ImpactMetrics impact_metrics(const Solution& sol, const Impact& im, double t_contact_end, const MetricOptions& opt,
                             EventLocator& loc, StateRowCache& rows) {
  const Model& m = sol.model();
  const Element& el = m.element(opt.element);
  const double tp = im.t_s;
  ImpactMetrics r;

  const State before = sol.state_left(tp);
  const double wa = before.omega_rad_s(el.a);
  const double wb = el.b == kGround ? 0.0 : before.omega_rad_s(el.b);
  const double Jb = el.b == kGround ? 0.0 : m.J()(el.b);
  const auto sgn = [](double v) { return v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0; };
  r.Q2 = std::abs(0.5 * m.J()(el.a) * wa * wa * sgn(wa) - 0.5 * Jb * wb * wb * sgn(wb));
  r.Q3 = m.twist(opt.element, before.alpha_rad_s2);  // psi_ddot (with the element's gains)

  const int s = im.side;
  const int sense = opt.body == el.a ? -s : s;
  const Quantity omega{Quantity::Kind::omega, opt.body};
  r.t_peak_Q4_s = first_peak(sol, omega, tp, t_contact_end, sense, r.interrupted_Q4, loc, rows);
  // The values at the peaks by their rows (StateRowCache::value), not by whole states.
  r.Q4 = rows.value(sol, omega, r.t_peak_Q4_s) - rows.value(sol, omega, tp);

  const Quantity torque{Quantity::Kind::element_torque, opt.element};
  r.t_peak_Q5_s = first_peak(sol, torque, tp, t_contact_end, s, r.interrupted_Q5, loc, rows);
  const auto element_torque = [&](double t) {
    const double T = rows.value(sol, torque, t);
    return el.has_friction() ? T + sol.friction_torque(opt.element, t) : T;
  };
  r.Q5 = element_torque(r.t_peak_Q5_s) - element_torque(tp);

  const Quantity alpha{Quantity::Kind::alpha, opt.body};
  const double t_win = tp + opt.window.tw1_s + opt.window.tw2_s;
  // Q6: the first peak of theta_ddot_i in the sense of the impact, then the first opposite peak after it.
  auto e1 = first_extremum(sol, alpha, tp, t_win, sense, nullptr, loc, rows);
  std::optional<double> e2;
  if (e1) e2 = first_extremum(sol, alpha, *e1 + 1e-12, t_win, -sense, nullptr, loc, rows);
  if (e1 && e2) {
    const double a1 = rows.value(sol, alpha, *e1), a2 = rows.value(sol, alpha, *e2);
    r.Q6 = std::abs(a1 - a2);
    r.t_max_Q6_s = a1 >= a2 ? *e1 : *e2;
    r.t_min_Q6_s = a1 >= a2 ? *e2 : *e1;
  } else {
    r.interrupted_Q6 = true;
  }

  r.Q7 = windowed_mean_square_acceleration(sol, opt.body, tp, opt.window);
  r.Q7star = std::sqrt(r.Q7);
  return r;
}

}  // namespace clunk
