// Where the clearance sits (the paper's Section 7: "a better understanding of the significance of
// the location of clearances and the effect of multiple clearances").
//
// A placement is a set of one or two elements that get a clearance; every other clearance of the scene is
// closed (delta = 0). Singles: each element in turn with delta; pairs: every two elements, the first in
// element order with delta, the second with second_delta (the same by default). Each placement's scene
// runs the excitation map (the scene's [map] grid, else eq 8) exactly as `clunk map` does: per clearance of
// the placement the impacts are classified (Q1, metrics/impacts.hpp); the case's *first impact* is the
// earliest first primary impact d among the placement's clearances, and Q2-Q7 are evaluated there with
// that clearance as the metrics element and one body of interest for every placement (the scene's metrics
// body, J3 in the paper: one sensor, so that Q4, Q6, Q7 compare across placements; Q5 is the torque of the
// impacting element itself). For a single placement at the scene's own clearance this is `clunk map`.
//
// Cases run on threads, each with a fresh workspace per case (placements have different models), and are
// stored by index: the result does not depend on the thread count.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/scene/scene.hpp"

namespace clunk {

struct ClearanceLocationOptions {
  double delta_rad = 0.001;         ///< clearance of a single placement and of the first of a pair
  double second_delta_rad = 0.001;  ///< clearance of the second element of a pair
  bool pairs = true;                ///< also every pair of elements
  int body = 2;                     ///< body of interest for Q4, Q6, Q7 (every placement)
  double rebound_fraction = 0.25, min_depth_fraction = 0.0;  ///< as ImpactOptions
  Window window;
  MapGrid grid;
  int threads = 1;
  std::function<void(std::size_t, std::size_t)> progress;  ///< (done, total), one call at a time
};

struct LocationCase {
  double Tm_N_m = 0.0, dTm_N_m = 0.0;
  std::vector<std::string> Q1;      ///< per clearance of the placement, in its order
  std::optional<int> first;         ///< index into the placement's elements of the first impact's clearance
  std::optional<Impact> d;          ///< that first impact
  std::optional<ImpactMetrics> metrics;
  std::size_t events = 0;
};

struct PlacementResult {
  std::vector<int> elements;        ///< element indices, ascending
  std::string name;                 ///< "k23" or "k23+k45"
  std::vector<LocationCase> cases;  ///< the map's cases, row-major (Tm, then ratio)
  /// Summary: cases with an impact; Q1 counts per clearance ("k23" -> {"D(m)" -> 40, ...}); the means over
  /// those cases of |Q4|, |Q5|, Q6, Q7*, the largest Q7*, the mean first-impact time.
  int with_impact = 0;
  std::vector<std::map<std::string, int>> Q1_counts;
  std::vector<int> first_counts;    ///< per clearance: cases whose first impact is at it
  double mean_abs_Q4 = 0, mean_abs_Q5 = 0, mean_Q6 = 0, mean_Q7star = 0, max_Q7star = 0, mean_t_d_s = 0;
};

struct ClearanceLocationResult {
  MapGrid grid;
  std::vector<PlacementResult> placements;  ///< singles in element order, then pairs (i < j)
  /// Indices into placements, by mean Q7* at the first impact, harshest first (no impact last).
  std::vector<std::size_t> ranking;
};

/// Every placement of the model: each element alone (element order), then every pair (i < j) if `pairs`.
std::vector<std::vector<int>> clearance_placements(const Model& model, bool pairs);  // curve elements excluded
/// The scene with clearances only at `elements` (zero_crossing.hpp's with_clearances): delta at the first,
/// second_delta at the second. InputError for a clearance the model refuses.
Scene placement_scene(const Scene& scene, const std::vector<int>& elements, double delta_rad, double second_delta_rad);

/// Runs the study. InputError if the scene has no ramp, the grid or an option is bad.
ClearanceLocationResult run_clearance_location(const Scene& scene, const ClearanceLocationOptions& options);

}  // namespace clunk
