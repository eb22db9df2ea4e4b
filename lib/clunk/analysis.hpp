// The scene level of the metrics: which clearance, which body, which Q7 window and which depth threshold a
// scene's analyses use (its [metrics] table, doc/scene-format.md), beside simulation_options for the solver.
// This is the one home of those defaults: the commands, the map, the studies, the sweeps and the Python
// module take their analysis options here, so a scene means the same analysis everywhere.
#pragma once

#include <optional>

#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/scene/scene.hpp"

namespace clunk {

/// What a caller may change of a scene's analysis without editing the scene. Unset fields keep the scene's.
struct AnalysisOverrides {
  std::optional<int> element;  ///< a clearance element (index), instead of the scene's
  std::optional<int> body;     ///< an inertia (index), instead of the scene's
  std::optional<double> tw1_s, tw2_s, min_depth_fraction;
};

struct AnalysisOptions {
  ImpactOptions impacts;
  MetricOptions metrics;
};

/// The clearance element of the scene's metrics: [metrics] element, else its first clearance element.
/// InputError (the scene's source, "element") for a scene without one.
int metric_element(const Scene& scene);
/// The body of interest of clearance element `element`: [metrics] body, else the element's `to` body (its
/// `from` where `to` is ground).
int metric_body(const Scene& scene, int element);
/// The options of the impact analysis and the metrics of `scene`, with `overrides` applied (the body
/// follows an overridden element unless the scene or the overrides name one). Not validated here: the
/// analyses check the window (Window::IsValid).
AnalysisOptions analysis_options(const Scene& scene, const AnalysisOverrides& overrides = {});

}  // namespace clunk
