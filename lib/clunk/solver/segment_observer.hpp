// SegmentObserver: what a run of the exact solver shows of itself as it goes, for analyses that ride on
// its scan instead of searching the result again (the gap-depth measurement of the impact analysis,
// SimulationOptions::visit_depth_element), and for those that need the run's linear pieces and its
// switchings: a state-transition matrix across a segment is its propagator's exponential over the
// segment's duration, and a change of configuration at an event is where a saltation matrix applies.
//
// The solver calls, for each segment in time order:
//   on_segment_start  once the changes of its start instant are made, before its scan;
//   on_interval       for each span of the scan that holds no crossing, in order, the last one ending at the
//                     segment's end (at the crossing that ends it, or at its breakpoint or the end time);
//   on_segment_end    once its end state is known and checked;
// and on_event for each change of an element's state, as it is made: at a segment's start instant (before
// that segment's on_segment_start) or at the crossing that ends a segment (after its on_segment_end).
//
// The views and all they point to are valid during the call only. An observer must not change the run:
// it may read through the locator (its own searches on the bound segment, whose work the solver keeps out
// of its summary's counters) and annotate the recorded event; a NumericalError it throws stops the run.
// Observers are not owned by the solver (SimulationOptions::observers) and see one run at a time.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>

#include "clunk/model/model.hpp"
#include "clunk/solution/solution.hpp"

namespace clunk {

// The event search's own types (solver/event_locator.hpp, private to the library): an observer built
// outside the library receives them as opaque references.
class EventLocator;
struct Witness;
struct Sample;

/// A segment as it starts.
struct SegmentStartView {
  /// t_begin_s, the propagator (its configuration; Model::key gives its key), the modal coefficients of the
  /// start state and the affine input u0 + u1 (t - t_begin). t_end_s is not yet known.
  const Segment& segment;
  const Configuration& config;
  const Eigen::VectorXd& x;  ///< (theta, theta_dot) at t_begin_s (rad, rad/s)
  double t_stop_s;           ///< where it ends unless a crossing comes first: the next breakpoint or the end time
  /// The segment's witnesses (one per boundary each element can cross), as the scan reads them.
  const Witness* witnesses;
  std::size_t n_witnesses;
  EventLocator& locator;  ///< bound to this segment
};

/// A span [lo.tau, hi.tau] of segment time (from the segment's start) that holds no crossing.
struct ScanIntervalView {
  const Sample& lo;
  const Sample& hi;
  EventLocator& locator;
};

/// A segment as it ends (segment.t_end_s set).
struct SegmentEndView {
  const Segment& segment;
  const Eigen::VectorXd& x;  ///< (theta, theta_dot) at t_end_s
  bool at_crossing;          ///< true: a crossing ends it (on_event follows); false: a breakpoint or the end time
};

/// One change of one element's state.
struct EventView {
  double t_s;
  int element;
  bool friction;         ///< what changed: a friction state, or (false) a contact state
  int boundary;          ///< the boundary that fired (the element's breakpoint index; < 0 for friction)
  std::int8_t from, to;  ///< the element's state before and after (a contact or a friction state)
  const Configuration& before;
  const Configuration& after;  ///< with this change made (and those made before it at this instant)
  const Eigen::VectorXd& x;    ///< (theta, theta_dot) at t_s: continuous across the change
  /// The Solution's event that records it, which the observer may annotate; null where the change undoes,
  /// or merges into, one made before it at the same instant (a friction element that sticks and breaks away
  /// again). Friction changes at one instant may be merged further once the instant is resolved: the
  /// configuration of the next on_segment_start is the outcome.
  Event* recorded;
};

class SegmentObserver {
 public:
  virtual ~SegmentObserver() = default;
  virtual void on_segment_start(const SegmentStartView&) {}
  virtual void on_interval(const ScanIntervalView&) {}
  virtual void on_segment_end(const SegmentEndView&) {}
  virtual void on_event(const EventView&) {}
};

}  // namespace clunk
