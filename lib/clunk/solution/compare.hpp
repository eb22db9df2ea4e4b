// Comparing another method's events with the exact solver's (the reference).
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

}  // namespace clunk
