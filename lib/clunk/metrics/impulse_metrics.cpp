#include "clunk/metrics/impulse_metrics.hpp"

#include <cmath>
#include <optional>
#include <sstream>

#include "clunk/metrics/signals.hpp"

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

double contact_end(const Solution& sol, const Impact& im, int element) {
  for (const Event& ev : sol.events())
    if (ev.element == element && !ev.friction && ev.t_s > im.t_s && ev.to == 0) return ev.t_s;
  return sol.t_end();
}

namespace {
// First peak after tp in sense s of quantity q (its rate turns from s to -s) before t_end; else t_end.
double first_peak(const Solution& sol, const Quantity& q, double tp, double t_end, int s, bool& interrupted) {
  auto r = first_extremum(sol, q, tp, t_end, s);
  interrupted = !r;
  return r ? *r : t_end;
}
}  // namespace

ImpactMetrics impact_metrics(const Solution& sol, const Impact& im, double t_contact_end, const MetricOptions& opt) {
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
  r.t_peak_Q4_s = first_peak(sol, omega, tp, t_contact_end, sense, r.interrupted_Q4);
  r.Q4 = sol.state(r.t_peak_Q4_s).omega_rad_s(opt.body) - sol.state(tp).omega_rad_s(opt.body);

  const Quantity torque{Quantity::Kind::element_torque, opt.element};
  r.t_peak_Q5_s = first_peak(sol, torque, tp, t_contact_end, s, r.interrupted_Q5);
  r.Q5 = sol.element_torque(opt.element, r.t_peak_Q5_s) - sol.element_torque(opt.element, tp);

  const Quantity alpha{Quantity::Kind::alpha, opt.body};
  const double t_win = tp + opt.window.tw1_s + opt.window.tw2_s;
  // Q6: the first peak of theta_ddot_i in the sense of the impact, then the first opposite peak after it.
  auto e1 = first_extremum(sol, alpha, tp, t_win, sense);
  std::optional<double> e2;
  if (e1) e2 = first_extremum(sol, alpha, *e1 + 1e-12, t_win, -sense);
  if (e1 && e2) {
    const double a1 = sol.state(*e1).alpha_rad_s2(opt.body), a2 = sol.state(*e2).alpha_rad_s2(opt.body);
    r.Q6 = std::abs(a1 - a2);
    r.t_max_Q6_s = a1 >= a2 ? *e1 : *e2;
    r.t_min_Q6_s = a1 >= a2 ? *e2 : *e1;
  } else {
    r.interrupted_Q6 = true;
  }

  std::size_t cached = static_cast<std::size_t>(-1);
  std::optional<SegmentScalar> accel;
  r.Q7 = windowed_mean_square(
      sol,
      [&](std::size_t seg, double t) {
        if (seg != cached) {
          accel.emplace(sol, alpha, seg, false);
          cached = seg;
        }
        return (*accel)(t);
      },
      tp, opt.window);
  r.Q7star = std::sqrt(r.Q7);
  return r;
}

}  // namespace clunk
