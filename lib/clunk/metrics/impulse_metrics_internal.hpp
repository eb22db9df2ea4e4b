// Internal to the clunk library (not installed): impact_metrics with the caller's event locator and cache of
// state rows (signals_internal.hpp), which the map shares across the impacts of one solution.
#pragma once

#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/metrics/signals_internal.hpp"

namespace clunk {

/// impact_metrics with the caller's locator (see first_extremum).
ImpactMetrics impact_metrics(const Solution& sol, const Impact& im, double t_contact_end_s, const MetricOptions& opt,
                             EventLocator& loc);
/// The same with the caller's cache of state rows too (the impacts of one solution share it).
ImpactMetrics impact_metrics(const Solution& sol, const Impact& im, double t_contact_end_s, const MetricOptions& opt,
                             EventLocator& loc, StateRowCache& rows);

}  // namespace clunk
