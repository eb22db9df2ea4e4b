// The exact event-driven solver: simulate(model, excitation, initial state, options) -> Solution.
//
// Within a contact configuration and one affine piece of the excitation the motion is the closed form of
// SpectralPropagator; the solver only has to find where that closed form stops being valid. Segments end
// at excitation breakpoints and at clearance crossings, which EventLocator finds with a certified scan (no
// crossing missed, double crossings and grazing touches included) and GSL's Brent refinement. At a crossing
// the contact state of that element switches; the state (theta, theta_dot) is carried over exactly.
// Simultaneous crossings, and crossings that coincide with a breakpoint, are resolved at the start of the
// next segment: every witness that is within the event-time tolerance of zero and heading out fires at the
// same instant (repeatedly, up to max_events_per_instant, after which the run stops with an event-storm
// error). A witness that is on its boundary at a segment start (to the event-time tolerance) is decided by
// its first derivative that is not rounding noise: heading out, it fires; heading in or resting (every
// derivative zero, e.g. at rest on a boundary with no load), the state holds, and that witness is shifted by
// its own rounding scale for the segment so that noise about the boundary never reads as a crossing.
// Segments end exactly at excitation breakpoints, and each segment's torque is the affine piece chosen by
// the breakpoint it starts from (not by re-evaluating the excitation at a rounded time).
#pragma once

#include <list>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "clunk/model/excitation.hpp"
#include "clunk/model/initial_state.hpp"
#include "clunk/model/model.hpp"
#include "clunk/solution/solution.hpp"
#include "clunk/model/spectral_propagator.hpp"
#include "clunk/solver/segment_observer.hpp"

namespace clunk {

class EventLocator;  // private to the library (solver/event_locator.hpp, not installed)

struct SimulationOptions {
  double t_begin_s = 0.0;
  double t_end_s = 0.5;
  /// Event-time tolerance of the boundary decisions: a witness that a segment starts within this time of
  /// its boundary (at its rate) counts as on it, and the search gives up on intervals 1000 times shorter.
  /// Each crossing time itself is refined to the resolution of double (a bracket of 2 eps |t|, t the
  /// absolute time), whatever this is set to.
  double event_time_tol_s = 1e-13;
  /// Scan interval; 0 = a quarter period of the fastest mode of each configuration. Only speed depends
  /// on it: the scan is certified for any interval.
  double scan_step_s = 0.0;
  /// Event-storm caps (NumericalError): contact changes in the run, counting those a friction element
  /// merges or undoes at the instant it made them (slip+ -> stick -> slip- is one event of two changes);
  /// and changes at one instant, counting the segments that end where they began.
  std::size_t max_events = 1000000;
  int max_events_per_instant = 16;
  /// Work cap: scan intervals in the whole run. A run that needs more stops with a NumericalError when
  /// the cap is reached (a very stiff or very light model whose witnesses certify only near its fastest
  /// period); with a fixed scan_step, a segment that would exceed it is refused before the work.
  std::size_t max_scan_intervals = 20000000;
  /// Bound (bytes, SpectralPropagator::memory_bytes each) of the workspace's cache of spectral
  /// decompositions, one per configuration visited. When a new decomposition would pass it, the least
  /// recently used ones are evicted; the run goes on. A decomposition that alone exceeds it is not computed:
  /// the run stops with a NumericalError naming the model size. Results do not depend on the bound (a
  /// configuration decomposed again gives bit-identical numbers), only the time does. Segments of a Solution
  /// hold their decompositions (shared), so an evicted one that a Solution still uses stays alive, and is
  /// taken back from there rather than computed twice: the bound limits what a workspace keeps across runs,
  /// not what one Solution needs (SolverSummary::solution_decomposition_bytes). Default 256 MiB.
  std::size_t max_decomposition_bytes = std::size_t{256} << 20;
  /// A clearance element whose gap visits the scan measures as it goes (Event::visit_extreme_rad: the
  /// depth of each visit, which the impact analysis needs for a visit that returns to its side), from the
  /// points and bounds the event search forms anyway; -1 (the default): none, at no cost. Nothing else of
  /// the Solution depends on it: its segments, events and summary (whose counters count the event search's
  /// work alone) are the same, bit for bit, but for the summary's wall time.
  /// Measured by an observer of the run that the solver adds before `observers` (VisitDepthObserver).
  int visit_depth_element = -1;
  /// Observers of the run (segment_observer.hpp), called in this order; not owned, null entries skipped.
  /// They see the run, they do not change it: the Solution is the same with or without them, but for what
  /// they annotate in its events.
  std::vector<SegmentObserver*> observers;

  /// Ceres-style check; the message names the option, its value and the violated constraint.
  bool IsValid(std::string* error) const;
};

/// Per-run (or per-thread) buffers: the cache of spectral decompositions per configuration and the root
/// solver. A map of many runs over one model reuses one workspace per thread.
///
/// The cache is least-recently-used, bounded by bytes. Evicted decompositions that are still in use (by a
/// Solution's segments) are remembered weakly: a lookup of one of them takes it back into the cache (a hit)
/// instead of decomposing the configuration again, so eviction never duplicates a live decomposition.
class Workspace {
 public:
  /// `eigensolver`: that of every decomposition (SpectralPropagator::Eigensolver; automatic: LAPACK for
  /// large models when available), for cross-checks of one against the other.
  explicit Workspace(const Model& model,
                     SpectralPropagator::Eigensolver eigensolver = SpectralPropagator::Eigensolver::automatic);
  ~Workspace();
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;
  /// The decomposition of `config`, cached. When it is computed and the cache would pass `max_bytes`
  /// (SimulationOptions::max_decomposition_bytes), the least recently used entries are evicted first. Throws
  /// NumericalError if one decomposition alone exceeds `max_bytes`.
  std::shared_ptr<const SpectralPropagator> propagator(const Configuration& config,
                                                       std::size_t max_bytes = std::size_t{256} << 20);
  EventLocator& locator() { return *locator_; }
  double w0() const { return w0_; }
  /// Decompositions computed (cache misses), lookups answered without one (hits), entries evicted.
  std::size_t decompositions() const { return decompositions_; }
  std::size_t hits() const { return hits_; }
  std::size_t evictions() const { return evictions_; }
  /// Memory held by the cached decompositions (bytes, SpectralPropagator::memory_bytes).
  std::size_t decomposition_bytes() const { return bytes_; }
  /// Largest decomposition_bytes() since the last reset_peak().
  std::size_t peak_decomposition_bytes() const { return peak_bytes_; }
  void reset_peak() { peak_bytes_ = bytes_; }
  const Model& model() const { return *model_; }
  /// Takes back the storage of a finished Solution's segments (their vectors), which the next runs on this
  /// workspace fill instead of allocating their own: for a caller that discards each result before the
  /// next run, as a map does. The segments' decompositions are released at once (the cache's accounting is
  /// unchanged), and at most about 16 MB of segments are kept. The Solution is left without segments: it
  /// may only be destroyed or assigned to.
  void recycle(Solution&& solution);
  /// A segment for a run to fill: a recycled one (its vectors keep their storage), or a new one.
  Segment spare_segment();

 private:
  struct Entry {
    std::uint64_t key;
    std::shared_ptr<const SpectralPropagator> propagator;
  };
  void insert(std::uint64_t key, std::shared_ptr<const SpectralPropagator> p, std::size_t max_bytes);

  const Model* model_;
  SpectralPropagator::Eigensolver eigensolver_;
  double w0_;
  std::size_t each_;  ///< SpectralPropagator::memory_bytes of this model
  std::list<Entry> lru_;  ///< most recently used first
  std::unordered_map<std::uint64_t, std::list<Entry>::iterator> index_;
  std::unordered_map<std::uint64_t, std::weak_ptr<const SpectralPropagator>> evicted_;
  std::unique_ptr<EventLocator> locator_;
  std::vector<Segment> spare_;  ///< recycled segments' storage (recycle)
  std::size_t decompositions_ = 0, hits_ = 0, evictions_ = 0;
  std::size_t bytes_ = 0, peak_bytes_ = 0;
};

/// Runs the exact solver. Throws InputError for invalid options or initial state, NumericalError for an
/// event storm, an ill-conditioned decomposition or a non-finite state. `workspace`, when given, must be
/// built from the same model.
Solution simulate(std::shared_ptr<const Model> model, const Excitation& excitation, const InitialState& initial,
                  const SimulationOptions& options, Workspace* workspace = nullptr);
Solution simulate(const Model& model, const Excitation& excitation, const InitialState& initial,
                  const SimulationOptions& options, Workspace* workspace = nullptr);

}  // namespace clunk
