// Certified location of clearance crossings within one segment.
//
// A witness is w(tau) = sigma * psi_e(tau) + kappa for one nonlinear element e (or a friction element's
// twist rate, or its torque against the friction limit plus an affine function of time, which leaves the
// bounds on the second and third derivatives unchanged), signed so that w >= 0 while the current contact
// state holds (Drake-style witness with direction "positive then negative"). The event
// is the first tau in (tau_a, tau_b] with w(tau) <= 0 (eq 5: |psi| >= delta/2 is contact, so an exact
// tangential touch of the boundary is a contact).
//
// Completeness argument. psi_e on a segment is an exact exponential polynomial, and the propagator gives
// rigorous bounds M2 >= |w''| and M3 >= |w'''| on any interval. On [a, b]:
//  1. If the two-sided Taylor lower bound max(w(a) + w'(a) x - M2 x^2/2, w(b) - w'(b)(h-x) - M2 (h-x)^2/2)
//     is positive on the interval, w has no root there.
//  2. Else, if w' is certified of one sign ((w'(a) + w'(b) -+ M2 h)/2 bounds it), w is monotone: increasing,
//     no root (w(a) > 0); decreasing, a root iff w(b) <= 0, and it is unique.
//  3. Else, if w'' is certified of one sign ((w''(a) + w''(b) -+ M3 h)/2 bounds it), w is convex or concave
//     and has at most two roots: concave -> a root iff w(b) <= 0 (unique); convex -> if w' changes sign its
//     minimum is sought by Brent on w', and a root exists iff w(min) <= 0; the search stops once that sign is
//     decided (convex_minimum). This decides double crossings inside one interval and grazing touches
//     (w' = 0 at the touch) exactly.
//  4. Else the interval is halved, left half first, so the first root is the one found.
// Every value, slope and bound here is read from the witness's kernel (SpectralPropagator::RowKernel: one
// coefficient per modal exponential, prepared once per segment) at points that hold only the exponentials;
// the whole state is formed only where a caller asks for it (sample()).
// Roots are refined with GSL's Brent bracketer on the kernel to the event-time tolerance. The recursion
// stops at a depth guard (interval below 1e-3 of the tolerance); a tangency that never certifies there is
// counted. Bounds that overflow, or a search that would need more than max_subdivisions intervals, are
// numerical trouble (NumericalError), never an endless bisection.
#pragma once

#include <gsl/gsl_roots.h>

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <vector>

#include "clunk/model/spectral_propagator.hpp"

namespace clunk {

/// What a witness watches.
enum class WitnessKind : std::int8_t {
  piece,      ///< a breakpoint of the spring characteristic: w = sigma psi + kappa (rad)
  slip_end,   ///< a slipping friction element's twist rate: w = sigma psi_dot (rad/s); its new state is decided
              ///< when it fires (stick, or slip the other way), by the torque that sticking would need
  breakaway,  ///< a stuck friction element's torque against its limit: w = T_f -+ lambda (N m), `to` slip+-
};

struct Witness {
  int element = 0;
  double sigma = 1.0;  ///< +1 or -1
  double kappa = 0.0;  ///< constant offset (rad, rad/s or N m by kind)
  double kappa1 = 0.0;  ///< its rate per second of segment time (the external torque's slope in a breakaway)
  std::int8_t to = 0;  ///< state entered when the witness fires (for slip_end: decided then)
  int boundary = 1;    ///< which breakpoint it watches (index among the element's breakpoints; -1 for friction)
  WitnessKind kind = WitnessKind::piece;
  Eigen::RowVectorXcd p;  ///< the watched quantity is Re(p c) (+ the affine part for a breakaway)
  /// Re(p c(tau)) in closed form on the segment it was prepared for (EventLocator::prepare); sigma and the
  /// kappas stay outside it, so they may change after preparation, p may not.
  RowKernel kernel;
  const void* kernel_locator = nullptr;
  std::uint64_t kernel_id = 0;  ///< the preparation (unique within its locator; copies share it)
};

/// The exact state of a segment at one local time, in modal coordinates.
/// The modal exponentials there (all a prepared witness needs: EventLocator::point) and, from
/// EventLocator::sample only, the whole state c, c', c''.
struct Sample {
  double tau = 0.0;
  ModalPoint pt;
  Eigen::VectorXcd c, cdot, cddot;
  /// The kernel values of the last few witnesses read here (by kernel_id): a scan point is the right end
  /// of one interval and the left end of the next. Cleared when the point is recomputed.
  struct Memo {
    std::uint64_t id;
    KernelValues v;
    /// The kernel's derivative bounds on [tau, tau + bounds_h] (SpectralPropagator::derivative_bounds: they
    /// depend only on the kernel, this point and h), once an interval starting here has formed them; NaN
    /// until then. Witnesses that share a kernel (the two boundaries of one element) share them too.
    double bounds_h, M2, M3;
  };
  mutable std::array<Memo, 4> memo{};
  mutable int memo_size = 0;
  /// The step h that gave this point (EventLocator::step), 0 if it was computed afresh.
  double step_h = 0.0;
};

/// A value of a witness and the local time where it is taken.
struct Extremum {
  double tau = 0.0;
  double value = std::numeric_limits<double>::infinity();
};

/// A witness's w, w' and w'' at an end of an interval.
struct EndValues {
  double w, d, c;
};

class EventLocator {
 public:
  EventLocator();
  ~EventLocator();
  EventLocator(const EventLocator&) = delete;
  EventLocator& operator=(const EventLocator&) = delete;

  /// Binds the segment (propagator and coefficients). tol_s is the event-time tolerance of the boundary
  /// decisions (SimulationOptions::event_time_tol_s). t_origin_s is the segment's start in absolute time: each
  /// root is refined to the resolution of double there, a bracket of 2 eps |t_origin + tau| (kRootRel).
  void bind(const SpectralPropagator* prop, const ModalCoeffs* coeffs, double tol_s, double t_origin_s);
  /// Roots are refined to a bracket of kRootRel |t| (two ulps or so of the absolute time t), not to the
  /// event tolerance: the root then does not depend on the path Brent takes. Stopped at a 1e-13 s bracket
  /// it did, and the metrics with it, by up to 4e-7 relative between Brent and bisection on the 45-case
  /// map, against 2.4e-10 at this precision (doc/design.md, "Root precision"). Finer than the absolute
  /// time resolves would be lost when the event time t_origin + tau is formed. GSL's Brent keeps a bracket
  /// and shrinks it down to eps |tau|, which passes this test.
  static constexpr double kRootRel = 2.0 * std::numeric_limits<double>::epsilon();
  Sample sample(double tau) const;
  /// The same into s, reusing its storage (no allocation once s has the segment's size).
  void sample(double tau, Sample& s) const;
  /// Only the modal exponentials at tau (s.c, s.cdot, s.cddot are left as they were): enough for the
  /// prepared witnesses' values (value_at, find_first, lower_minimum), at a fraction of the cost.
  void point(double tau, Sample& s) const;
  /// The point b at tb = fl(a.tau + h) (a: a point of the bound segment): a's exponentials stepped by h
  /// (SpectralPropagator::step, the factors cached by h and eigenvalues across segments), computed afresh
  /// every kMaxSteps steps and wherever tb is not fl(a.tau + h) (a clipped interval). A scan at a steady
  /// interval then costs products, not transcendentals, each point within kMaxSteps products' rounding of
  /// point(tb).
  void step(const Sample& a, double h, double tb, Sample& b);
  static constexpr int kMaxSteps = 8;
  /// Computes w's kernel for the bound segment; required before find_first, lower_minimum and value_at,
  /// and again after each bind or change of w.p.
  void prepare(Witness& w);
  /// Gives w the kernel of `from`, prepared for the bound segment, instead of computing it again: for a
  /// witness of the same row p (an element's other boundary). The two then share their values at each point
  /// and their bounds on each interval (Sample::Memo), and each keeps its own sigma and kappas.
  void share_kernel(const Witness& from, Witness& w) const;
  /// w, w' and w'' from the whole state of a sample (sample(), not point()).
  static double value(const Witness& w, const Sample& s) { return w.sigma * real_dot(w.p, s.c) + w.kappa + w.kappa1 * s.tau; }
  static double rate(const Witness& w, const Sample& s) { return w.sigma * real_dot(w.p, s.cdot) + w.kappa1; }
  static double curvature(const Witness& w, const Sample& s) { return w.sigma * real_dot(w.p, s.cddot); }
  /// w and w' from a prepared witness's kernel (any sample or point of the bound segment).
  double value_at(const Witness& w, const Sample& s) const;
  double rate_at(const Witness& w, const Sample& s) const;

  /// First root of w in (a.tau, b.tau]; requires w(a) > 0 (the solver shifts a witness that starts on its
  /// boundary by its rounding scale, see simulate.hpp). Throws NumericalError if the derivative bounds are
  /// not finite or the search would need more than `max_subdivisions` intervals (it can then never certify).
  std::optional<double> find_first(const Witness& w, const Sample& a, const Sample& b);

  /// The smallest value of w on [a.tau, b.tau], by the same certificate as find_first: an interval whose
  /// Taylor lower bound is not below the best value found minus eps (w's unit) is excluded, an interval on
  /// which w is certified convex has its minimum located by Brent on w', and any other is halved. `best`
  /// holds the smallest value so far (start it at +infinity or at a value already known) and its time;
  /// the result is within eps of the true minimum. Throws NumericalError as find_first does.
  void lower_minimum(const Witness& w, const Sample& a, const Sample& b, double eps, Extremum& best);

  /// Storage for a caller's witnesses and samples from search to search (the metrics' searches, one at a
  /// time: no allocation once sized). i < 2.
  Witness& scratch_witness(int i) { return scratch_witnesses_[static_cast<std::size_t>(i)]; }
  Sample& scratch_sample(int i) { return scratch_samples_[static_cast<std::size_t>(i)]; }

  /// The scan intervals left to the searches made with this locator on one result (the analyses' share of
  /// its run's work cap: clunk/metrics/signals.hpp, charge_analysis_scan). `owner` names the result; for a
  /// new one the count starts afresh at `initial`.
  std::size_t& scan_budget(const void* owner, std::size_t initial) {
    if (owner != budget_owner_) budget_owner_ = owner, budget_left_ = initial;
    return budget_left_;
  }

  /// Interval budget of one find_first: a tangency costs about 2 x 60 intervals, a certified interval 1.
  static constexpr int max_subdivisions = 20000;

  std::size_t evaluations() const { return evaluations_; }
  std::size_t root_iterations() const { return root_iterations_; }
  std::size_t unresolved() const { return unresolved_; }
  /// Whether the last find_first excluded a root (lower_minimum: a lower value) on the whole interval at
  /// once (no subdivision).
  bool last_excluded_at_once() const { return excluded_at_once_; }
  /// The exponentials at the root the last root search returned, tau_s, if that search evaluated them there
  /// (the last point on the root's far side: the root cuts' or Brent's); else null. The solver ends a segment
  /// on them instead of computing them again.
  const ModalPoint* root_point(double tau_s) const { return root_tau_ == tau_s ? &root_pt_ : nullptr; }

 private:
  /// h_nominal: the interval's nominal length (a scan step or a half of one), NaN if it has none (split).
  std::optional<double> recurse(const Witness& w, const Sample& a, const Sample& b, int depth, double h_nominal);
  void minimum_recurse(const Witness& w, const Sample& a, const Sample& b, int depth, double h_nominal, double eps,
                       Extremum& best);
  /// Values, slopes and derivative bounds of w on [a, b], checked finite and charged to the interval budget.
  struct Interval {
    double h, wa, wb, da, db, M2, M3, c2;  ///< c2: w''(a) + w''(b)
    double ca, cb;                         ///< w''(a), w''(b)
  };
  Interval interval(const Witness& w, const Sample& a, const Sample& b);
  /// fast_lower_bound (below) of w on the interval v = [a, b], with the modes of |lambda| h > kFastRateH as
  /// its fast ones.
  double fast_lower_bound(const Witness& w, const Sample& a, const Sample& b, const Interval& v) const;
  /// A mode's amplitude bound |u| e^{Re z} is below its share of the Taylor bounds' remainder (|u| |lambda|^2
  /// h^2/8, |u| |lambda|^3 h^3/48 on a half) from about |lambda| h = 3 on; the map's instructions are
  /// fewest there (2, 2.5, 3, 3.5, 6: 139.0, 138.8, 138.3, 138.5, 140.5 M).
  static constexpr double kFastRateH = 3.0;
  /// An end of a bracket: its time and the kernel's w there (w' for a derivative search).
  struct End {
    double tau, f;
  };
  /// The root of w between the ends, by Brent on the kernel; dlo, dhi: w' at the ends (NaN: unknown); M3
  /// bounds |w'''| on the bracket.
  double brent(const Witness& w, const End& lo, const End& hi, double dlo, double dhi, double M3);
  /// w at tau from its kernel (into the scratch point).
  double brent_fn_value(const Witness& w, double tau);
  /// The minimum of a convex w between ends where w' < 0 (lo) and w' > 0 (hi), by Brent on w', each point
  /// reading w as well. value_tol < 0: stopped as soon as the sign of the minimum is decided (w < 0 at a
  /// point, or w(x) - |w'(x)| (bracket width) > 0, a lower bound of the minimum by convexity); value_tol
  /// >= 0: as soon as that bound is within value_tol of w(x). Else to the root precision (kRootRel).
  struct Minimum {
    double tau, value;
  };
  /// clo, chi: w'' at the ends (for the cuts before Brent, as in brent()); M3 bounds |w'''| on the bracket.
  Minimum convex_minimum(const Witness& w, const End& lo, const End& hi, double clo, double chi, double M3,
                         double value_tol);

  const SpectralPropagator* prop_ = nullptr;
  const ModalCoeffs* coeffs_ = nullptr;
  double tol_ = 1e-13;
  double root_floor_s_ = 0.0;  ///< kRootRel |t_origin| (+ the smallest normal, so never 0)
  gsl_root_fsolver* solver_ = nullptr;
  mutable std::size_t evaluations_ = 0;
  std::size_t root_iterations_ = 0;
  std::size_t unresolved_ = 0;
  bool excluded_at_once_ = false;
  int subdivisions_left_ = 0;
  const void* budget_owner_ = nullptr;  ///< scan_budget's result
  std::size_t budget_left_ = 0;
  /// Midpoint samples of the recursions, one per depth (reused: no allocation in the search).
  std::deque<Sample> pool_;  ///< grown to the deepest recursion seen
  Sample& midpoint(int depth);
  void check_prepared(const Witness& w) const;
  /// Counts binds and preparations: a witness's kernel is valid while its id is above the last bind's.
  std::uint64_t counter_ = 0, bound_at_ = 0;
  /// w's kernel values at s, from s's memo or computed (and remembered).
  const KernelValues& kernel_values(const Witness& w, const Sample& s) const { return memo(w, s).v; }
  /// s's memo entry of w's kernel, its values computed if it had none.
  Sample::Memo& memo(const Witness& w, const Sample& s) const;
  ModalPoint scratch_;  ///< Brent's evaluations, in place
  std::array<Witness, 2> scratch_witnesses_;
  std::array<Sample, 2> scratch_samples_;
  ModalPoint scratch_next_, short_factors_;  ///< the root cuts' short steps (brent())
  ModalPoint root_pt_;  ///< the last point of a root search on the far side (w <= 0), at root_tau_
  double root_tau_ = std::numeric_limits<double>::quiet_NaN();
  /// Step factors by step length and eigenvalues (they depend on nothing else, so a configuration's serve all
  /// its segments: a scan's interval takes a few values, from the same quarter period on).
  struct Factors {
    double h;
    Eigen::VectorXcd lambda;
    ModalPoint f;
    std::uint64_t generation = 0;  ///< from counter_, new each time the entry is (re)filled
  };
  std::vector<Factors> factors_;
  std::size_t factors_next_ = 0;
  /// The entries found since the last bind, by h: found again without comparing eigenvalues (valid while
  /// the entry's generation is the one recorded).
  struct BoundFactors {
    double h;
    std::size_t index;
    std::uint64_t generation;
  };
  std::array<BoundFactors, 4> bound_factors_{};
  std::size_t bound_factors_size_ = 0, bound_factors_next_ = 0;
  const ModalPoint& factors(double h);
  /// A point m inside (a.tau, b.tau) to halve the interval at: stepped from a by half the interval's nominal
  /// length h_nominal where it has one, else its midpoint computed. Returns the halves' nominal length.
  double split(const Sample& a, const Sample& b, double h_nominal, Sample& m);
  /// The nominal length of [a, b]: the step that gave b, if b = fl(a + it); else NaN.
  static double nominal(const Sample& a, const Sample& b);
  static constexpr int kMaxDepth = 60;
};

/// Lower bound of w on [0, h] from values and slopes at both ends and |w''| <= M2.
double taylor_lower_bound(double w0, double d0, double w1, double d1, double M2, double h);
/// The same from values, slopes and second derivatives at both ends and |w'''| <= M3 (each half of [0, h]
/// bounded from its own end by its quadratic Taylor polynomial less M3 x^3/6).
double cubic_lower_bound(double w0, double d0, double c0, double w1, double d1, double c1, double M3, double h);
/// Bounds {lo, hi} of w' on [0, h] from slopes and second derivatives at both ends and |w'''| <= M3.
std::pair<double, double> rate_bounds(double d0, double c0, double d1, double c1, double M3, double h);
/// A lower bound of w = sigma f + (an affine function of tau) on [a.tau, a.tau + h] (b at its end, w's values
/// at the ends given): f's fast modes (SpectralPropagator::fast_split: |lambda| h > min_rate_h, driving no
/// rigid coordinate) bounded by their amplitude, the rest g = w - sigma (their part) by the larger of
/// taylor_lower_bound and cubic_lower_bound with g's own derivative bounds, less the rounding of g's values.
/// Over an interval of several periods of a mode whose curvature is large and amplitude small, the Taylor
/// bounds pay its |w''| h^2/8, this its amplitude. -inf if f has no such mode.
double fast_lower_bound(const RowKernel& f, double sigma, const ModalPoint& a, const ModalPoint& b, double h_s,
                        double min_rate_h, EndValues at_a, EndValues at_b);

}  // namespace clunk
