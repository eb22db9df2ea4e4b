#include "clunk/solver/visit_depth_observer.hpp"

#include <cmath>

#include "clunk/errors.hpp"

namespace clunk {

VisitDepthObserver::VisitDepthObserver(const Model& model, int element) : element_(element) {
  if (element < 0 || element >= model.n_elements() || !model.element(element).has_clearance())
    throw InputError("options", "visit_depth_element", "must name a clearance element");
  eps_ = 1e-12 * model.element(element).clearance_rad;
}

// In a visit of the gap: the witness of the other boundary, sigma = side, watches side psi; without its
// offsets (0 for a clearance's twist, but for a rounding shift when it starts on its boundary) its minima
// are those of side psi. It shares the witness's kernel.
void VisitDepthObserver::on_segment_start(const SegmentStartView& v) {
  measuring_ = false;
  if (side_ == 0 || v.config.state[static_cast<std::size_t>(element_)] != 0) return;
  for (std::size_t i = 0; i < v.n_witnesses; ++i) {
    const Witness& w = v.witnesses[i];
    if (w.kind == WitnessKind::piece && w.element == element_ && w.sigma == side_) {
      witness_ = w;
      witness_.kappa = witness_.kappa1 = 0.0;
      measuring_ = true;
    }
  }
}

// The visit's minimum on the span, from the points the search stepped and the values and bounds it formed
// there (Sample::Memo); the scan, and every event, is the same whether the depth is measured or not.
void VisitDepthObserver::on_interval(const ScanIntervalView& v) {
  if (!measuring_ || failed_) return;
  try {
    v.locator.lower_minimum(witness_, v.lo, v.hi, eps_, min_);
  } catch (const NumericalError&) {
    failed_ = true;
  }
}

void VisitDepthObserver::on_event(const EventView& v) {
  if (v.element != element_ || v.friction || !v.recorded) return;
  if (v.from == 0) {
    if (side_ != 0 && !failed_ && std::isfinite(min_.value)) v.recorded->visit_extreme_rad = min_.value;
    side_ = 0;
  }
  if (v.to == 0) {
    side_ = v.from;
    min_ = Extremum{};
    failed_ = false;
  }
}

}  // namespace clunk
