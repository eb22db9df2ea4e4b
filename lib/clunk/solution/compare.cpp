#include "clunk/solution/compare.hpp"

#include <algorithm>
#include <cmath>

namespace clunk {

EventComparison compare_events(const std::vector<Event>& ref, const std::vector<Event>& other, double window) {
  EventComparison c;
  c.reference = ref.size();
  c.other = other.size();
  std::vector<bool> used(other.size(), false);
  std::size_t start = 0;
  for (const Event& r : ref) {
    bool found = false;
    for (std::size_t j = start; j < other.size(); ++j) {
      if (used[j]) continue;
      if (other[j].t_s > r.t_s + window) break;
      if (other[j].element == r.element && other[j].friction == r.friction && other[j].from == r.from && other[j].to == r.to &&
          std::abs(other[j].t_s - r.t_s) <= window) {
        used[j] = true;
        ++c.matched;
        c.max_time_error_s = std::max(c.max_time_error_s, std::abs(other[j].t_s - r.t_s));
        found = true;
        while (start < other.size() && used[start]) ++start;
        break;
      }
    }
    if (!found) ++c.missing;
  }
  c.spurious = c.other - c.matched;
  return c;
}

TrajectoryComparison compare_trajectories(const Trajectory& ref, const Trajectory& other, double rate, double window) {
  TrajectoryComparison c;
  c.events = compare_events(ref.events(), other.events(), window);
  const double t0 = ref.t_begin(), t1 = ref.t_end();
  for (double k = 0.0;; ++k) {
    const double t = t0 + k / rate;
    if (t > t1) break;
    const State a = ref.state(t), b = other.state(t);
    c.max_theta_error_rad = std::max(c.max_theta_error_rad, (a.theta_rad - b.theta_rad).cwiseAbs().maxCoeff());
    c.max_omega_error_rad_s = std::max(c.max_omega_error_rad_s, (a.omega_rad_s - b.omega_rad_s).cwiseAbs().maxCoeff());
  }
  return c;
}

}  // namespace clunk
