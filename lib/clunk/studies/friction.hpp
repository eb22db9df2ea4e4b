// How friction in one element changes the first impact: the clutch damper's hysteresis against
// the severity of the lash closing on a tip-out.
//
// The scene runs once per friction torque T_f of `friction_N_m` on the element `element` (its other
// parameters as the scene has them). Each case reports, at the first primary impact d of the scene's
// metrics clearance (metrics/impacts.hpp), Q4, Q6, Q7 and Q7* (and the rest of Q2-Q7), and how the friction
// element moved: its breakaways, its sticks, the friction work. A reference run with the element locked for
// the whole run (T_f = 1e12 N m: it never breaks away) gives the largest torque the locked element has to
// hold, sampled every 10 us: a T_f above it keeps the element locked throughout, and every metric is then
// that of the locked run. Cases run on threads and are stored by index (output independent of the count).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/scene/scene.hpp"

namespace clunk {

struct FrictionStudyOptions {
  int element = 0;                    ///< the friction element
  std::vector<double> friction_N_m;   ///< the T_f of each case, >= 0
  int threads = 1;
  std::function<void(std::size_t, std::size_t)> progress;  ///< (done, total), one call at a time
};

struct FrictionCase {
  double friction_N_m = 0.0;
  std::string Q1;                      ///< the impact class of the run (metrics/impacts.hpp)
  std::optional<Impact> d;             ///< the first primary impact
  std::optional<ImpactMetrics> metrics;  ///< Q2-Q7 at d
  std::size_t events = 0, breakaways = 0, sticks = 0;  ///< every event; the friction element's stick -> slip, slip -> stick
  std::size_t breakaways_before_d = 0;  ///< its breakaways before the first impact (all of them without one)
  double friction_work_J = 0.0;        ///< energy dissipated by that element's friction
};

struct FrictionStudy {
  std::string element;                 ///< its name
  std::string metrics_element;         ///< the clearance whose impacts are measured
  std::string body;                    ///< the body of interest of Q4, Q6, Q7
  double lock_torque_N_m = 0.0;        ///< the largest |torque| the locked element holds over the run
  std::vector<FrictionCase> cases;     ///< in the order of friction_N_m
};

/// Runs the study. InputError if the element is not of the scene or cannot carry friction, a T_f is
/// negative or not finite, or the scene has no clearance to measure.
FrictionStudy run_friction_study(const Scene& scene, const FrictionStudyOptions& options);

}  // namespace clunk
