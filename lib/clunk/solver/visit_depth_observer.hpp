// The gap-depth measurement of SimulationOptions::visit_depth_element, as a SegmentObserver: the depth of
// each gap visit of one clearance element (Event::visit_extreme_rad), from the points and bounds the
// event search forms anyway. Private to the library (it reads the event search's samples).
#pragma once

#include <cstdint>

#include "clunk/solver/event_locator.hpp"
#include "clunk/solver/segment_observer.hpp"

namespace clunk {

class VisitDepthObserver final : public SegmentObserver {
 public:
  /// Throws InputError unless `element` is a clearance element of `model`.
  VisitDepthObserver(const Model& model, int element);
  void on_segment_start(const SegmentStartView& v) override;
  void on_interval(const ScanIntervalView& v) override;
  void on_segment_end(const SegmentEndView&) override {}
  void on_event(const EventView& v) override;

 private:
  int element_;
  double eps_;  ///< the certificate's resolution: 1e-12 of the clearance (rad)
  /// The side the current visit entered from (0: none, or entered from the centre), and the smallest
  /// side psi so far, from the witness of the element's other boundary (sigma = side) with its offsets
  /// dropped.
  std::int8_t side_ = 0;
  Extremum min_;
  Witness witness_;
  bool measuring_ = false;  ///< this segment is in a visit of the gap
  /// A measurement that fails (NumericalError: no certificate within the search's budget) leaves the visit
  /// unmeasured, so that the run goes on as it would without it, and the impact analysis searches that
  /// visit itself (and reports the trouble only if it needs that depth: a visit that crosses does not).
  bool failed_ = false;
};

}  // namespace clunk
