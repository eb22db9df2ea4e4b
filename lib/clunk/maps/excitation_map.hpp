// The excitation map M of paper eq 8 and the metric study of Section 5.1 (Figs. 9-10, Table 4).
//
// A map is a grid of initial torques Tm_j and ratios r_k with dTm_jk = -r_k Tm_j (eq 8c: r = 1/1.4 ... 1.4).
// Each case is simulated exactly, its impacts classified (Q1) and Q2-Q7 evaluated at the labelled points
// d, e, g, h. Metrics are then normalised per point by the value of greatest magnitude over the map
// (Q^ = Q / Q_extreme, so the extreme is 1 whatever its sign), and Table 4's mean deviations
// (Q^_r / Q^_q averaged over the cases where the point exists) are formed.
//
// Cases run on `threads` threads, each with its own workspace; results are stored by case index, so the
// output is identical whatever the thread count.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solver/simulate.hpp"

namespace clunk {

struct MapGrid {
  std::vector<double> Tm_N_m;  ///< rows j
  std::vector<double> ratios;  ///< columns k: dTm = -ratio * Tm
  /// Validates: non-empty, finite, non-zero Tm, finite ratios, at most 10000 cases. Throws InputError.
  void validate(const std::string& source) const;
};

/// Eq 8: Tm = 40 ... 120 N m, ratios 1/1.4, 1/1.3, 1/1.2, 1/1.1, 1, 1.1, 1.2, 1.3, 1.4.
MapGrid paper_map_grid();

struct MapOptions {
  ImpactOptions impacts;
  MetricOptions metrics;
  SimulationOptions simulation;
  int threads = 1;
  /// Called after each case (cases done, total), from the worker threads one at a time; optional.
  std::function<void(std::size_t done, std::size_t total)> progress;
};

inline const std::array<const char*, 4> kMapPoints{"d", "e", "g", "h"};

struct MapCase {
  int j = 0, k = 0;  ///< 1-based, as in the paper
  double Tm_N_m = 0.0, dTm_N_m = 0.0;
  ImpactAnalysis impacts;
  std::map<std::string, ImpactMetrics> metrics;  ///< by label, for the labelled points present
  std::size_t events = 0;
  double solve_time_s = 0.0;
};

/// Mean deviation table of one point: rows Q5..Q7* against columns Q4..Q7 (Table 4), NaN where undefined.
struct DeviationTable {
  std::map<std::string, double> value;  ///< key "Qr/Qq", e.g. "Q7*/Q4"
  int cases = 0;                        ///< cases in which the point exists
};

struct MapResult {
  MapGrid grid;
  std::vector<MapCase> cases;  ///< row-major: j then k
  std::map<std::string, DeviationTable> deviations;  ///< by point label
  /// Normalised metric Q^ (name "Q2".."Q7", "Q7*") at a point for each case; NaN where the point is absent.
  std::vector<double> normalised(const std::string& point, const std::string& metric) const;
};

/// The per-case analysis shared by the map and the sweeps (lib/clunk/sweeps): impacts of the element
/// classified (Q1) and Q2-Q7, Q7* at each labelled point d, e, g, h present.
struct CaseAnalysis {
  ImpactAnalysis impacts;
  std::map<std::string, ImpactMetrics> metrics;  ///< by label
};
CaseAnalysis analyse_case(const Solution& sol, const ImpactOptions& impacts, const MetricOptions& metrics);

/// Runs the map on a ramp scene. Throws InputError for a bad grid or a scene without a ramp.
MapResult run_map(const Scene& scene, const MapGrid& grid, const MapOptions& options);

/// The raw value of a metric by name.
double metric_value(const ImpactMetrics& m, const std::string& name);
inline const std::array<const char*, 7> kMetricNames{"Q2", "Q3", "Q4", "Q5", "Q6", "Q7", "Q7*"};

}  // namespace clunk
