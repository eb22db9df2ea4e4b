#include "clunk/metrics/nvh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "clunk/metrics/signals.hpp"

namespace clunk {

namespace {

// The certificate's tolerance: 1e-12 of the largest |value| at a segment end (the smallest normal number
// if all are zero), as the sweep's peak_alpha.
template <class F>
double certificate_eps(const Solution& sol, F&& value_at) {
  double scale = 0.0;
  for (const Segment& sg : sol.segments())
    for (const double t : {sg.t_begin_s, sg.t_end_s}) scale = std::max(scale, std::abs(value_at(t)));
  return 1e-12 * std::max(scale, std::numeric_limits<double>::min());
}

struct Extremes {
  double max, t_max, min, t_min;
};

Extremes certified_extremes(const Solution& sol, const Quantity& q, double eps) {
  const CertifiedMinimum hi = certified_minimum_at(sol, q, -1.0, sol.t_begin(), sol.t_end(), eps);
  const CertifiedMinimum lo = certified_minimum_at(sol, q, 1.0, sol.t_begin(), sol.t_end(), eps);
  return {-hi.value, hi.t_s, lo.value, lo.t_s};
}

}  // namespace

ElementTorqueExtremes element_torque_extremes(const Solution& sol, int e) {
  ElementTorqueExtremes r;
  r.element = e;
  r.final_N_m = sol.element_torque(e, sol.t_end());
  // A friction element that sticks in some segment: its torque there is the constraint torque, not a row.
  bool sticks = false;
  if (sol.model().element(e).has_friction())
    for (const Segment& sg : sol.segments()) sticks = sticks || Model::friction_state(sg.propagator->config(), e) == kStick;
  if (sticks) {
    r.exact = false;
    r.max_N_m = r.t_max_s = r.min_N_m = r.t_min_s = r.overshoot_N_m = r.undershoot_N_m =
        std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  // Both sides of every event: the torque of a damped element jumps where its contact changes.
  const auto left = [&](double t) { return std::max(sol.t_begin(), std::nextafter(t, -INFINITY)); };
  const double eps = certificate_eps(sol, [&](double t) {
    return std::max(std::abs(sol.element_torque(e, t)), std::abs(sol.element_torque(e, left(t))));
  });
  const Extremes x = certified_extremes(sol, {Quantity::Kind::slipping_torque, e}, eps);
  r.max_N_m = x.max;
  r.t_max_s = x.t_max;
  r.min_N_m = x.min;
  r.t_min_s = x.t_min;
  r.overshoot_N_m = r.max_N_m - r.final_N_m;
  r.undershoot_N_m = r.final_N_m - r.min_N_m;
  return r;
}

BodyJerkExtremes body_jerk_extremes(const Solution& sol, int i) {
  const Quantity q{Quantity::Kind::jerk, i};
  double scale = 0.0;
  for (std::size_t s = 0; s < sol.segments().size(); ++s) {
    const SegmentScalar f(sol, q, s, false);
    scale = std::max({scale, std::abs(f(sol.segments()[s].t_begin_s)), std::abs(f(sol.segments()[s].t_end_s))});
  }
  const Extremes x = certified_extremes(sol, q, 1e-12 * std::max(scale, std::numeric_limits<double>::min()));
  return {i, x.max, x.t_max, x.min, x.t_min};
}

VehicleExtremes vehicle_extremes(const Solution& sol, int body, double r) {
  if (body < 0 || body >= sol.model().n_inertias()) throw std::invalid_argument("vehicle_extremes: no such body");
  if (!(std::isfinite(r) && r > 0.0)) throw std::invalid_argument("vehicle_extremes: the wheel radius must be finite and > 0");
  const double eps = certificate_eps(sol, [&](double t) {
    return std::max(std::abs(sol.state(t).alpha_rad_s2(body)), std::abs(sol.state_left(t).alpha_rad_s2(body)));
  });
  const Extremes a = certified_extremes(sol, {Quantity::Kind::alpha, body}, eps);
  const BodyJerkExtremes j = body_jerk_extremes(sol, body);
  return {body, r, r * a.max, a.t_max, r * a.min, a.t_min, r * j.max_rad_s3, j.t_max_s, r * j.min_rad_s3, j.t_min_s};
}

FirstImpact first_impact(const Solution& sol, int e) {
  FirstImpact r;
  r.element = e;
  for (const Event& ev : sol.events())
    if (ev.element == e && !ev.friction && ev.from == 0 && ev.to != 0 && ev.t_s > sol.t_begin()) {
      r.t_s = ev.t_s;
      r.side = ev.to;
      break;
    }
  return r;
}

NvhSummary nvh_summary(const Solution& sol) {
  NvhSummary s;
  const Model& m = sol.model();
  for (int e = 0; e < m.n_elements(); ++e) {
    s.elements.push_back(element_torque_extremes(sol, e));
    if (m.element(e).has_clearance()) s.first_impacts.push_back(first_impact(sol, e));
  }
  for (int i = 0; i < m.n_inertias(); ++i) s.bodies.push_back(body_jerk_extremes(sol, i));
  return s;
}

}  // namespace clunk
