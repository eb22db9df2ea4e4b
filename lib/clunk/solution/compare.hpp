// Comparing another method's result with the exact solver's (the reference): events, and states on a grid.
#pragma once

#include <vector>

#include "clunk/solution/solution.hpp"

namespace clunk {

struct EventComparison {
  std::size_t reference = 0, other = 0;
  std::size_t matched = 0, missing = 0, spurious = 0;
  double max_time_error_s = 0.0;  ///< over matched events
  bool same_sequence() const { return missing == 0 && spurious == 0; }
};

/// Matches events in order: each reference event takes the first unmatched event of the other list with the
/// same element and states within `window_s`; what is left over is missing or spurious.
EventComparison compare_events(const std::vector<Event>& reference, const std::vector<Event>& other, double window_s = 2e-3);

struct TrajectoryComparison {
  EventComparison events;
  double max_theta_error_rad = 0.0;    ///< over the grid, every inertia
  double max_omega_error_rad_s = 0.0;
};

/// Events as compare_events, and the largest state differences on the grid t_begin + k / rate_hz (k = 0, 1,
/// ...; an index, so that the grid advances even where t + 1/rate == t) within the reference's span. Either
/// side may be any solver's result (the exact Solution, a BdfSolution).
TrajectoryComparison compare_trajectories(const Trajectory& reference, const Trajectory& other, double rate_hz,
                                          double window_s = 2e-3);

}  // namespace clunk
