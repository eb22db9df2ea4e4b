// Internal to the clunk library (not installed): analyse_impacts with the caller's event locator
// (signals_internal.hpp), which the map shares with the metrics of the same solution.
#pragma once

#include "clunk/metrics/impacts.hpp"

namespace clunk {
class EventLocator;
}

namespace clunk {

/// analyse_impacts with the caller's locator (see first_extremum).
ImpactAnalysis analyse_impacts(const Solution& sol, const ImpactOptions& options, EventLocator& loc);

}  // namespace clunk
