// Scalar quantities of an exact solution, their derivatives, and the search for their extrema and
// integrals. Everything here evaluates the exact segments: peaks are roots of the exact derivative
// (Brent-refined), integrals are adaptive Gauss-Kronrod quadrature on each segment.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "clunk/solution/solution.hpp"
#include "clunk/util/brent.hpp"  // brent_root, declared here before it moved to util

namespace clunk {
class EventLocator;
}

namespace clunk {

struct Quantity {
  enum class Kind { omega, alpha, twist, element_torque };
  Kind kind = Kind::alpha;
  int index = 0;  ///< inertia (omega, alpha) or element (twist, element_torque)
};

/// A quantity (or its time derivative) on one segment as rows on the modal coordinates:
/// value(t) = Re(r0 c(t) + r1 c'(t) + r2 c''(t)) + constant. O(n) per evaluation, no allocation.
class SegmentScalar {
 public:
  SegmentScalar(const Solution& sol, const Quantity& q, std::size_t seg, bool derivative);
  double operator()(double t_s) const;
  /// The same function as one row on c alone: value(t) = Re(p c(tau)) + k0 + k1 tau, tau = t - the
  /// segment's start (SpectralPropagator::derivative_row applied to r1 once and to r2 twice): the form of
  /// a witness of the event search.
  void state_row(Eigen::RowVectorXcd& p, double& k0, double& k1) const;
  /// SegmentScalar(sol, q, seg, derivative).state_row(p, k0, k1), without forming the SegmentScalar where
  /// the row is the decomposition's own (a clearance's twist): the same bits.
  static void state_row(const Solution& sol, const Quantity& q, std::size_t seg, bool derivative, Eigen::RowVectorXcd& p,
                        double& k0, double& k1);

 private:
  friend class StateRowCache;
  /// Whether q's row is a clearance's twist, which the decomposition keeps (SpectralPropagator::twist_functional).
  static bool is_kept_twist(const Model& m, const Quantity& q, bool derivative) {
    return q.kind == Quantity::Kind::twist && !derivative && m.element(q.index).has_clearance();
  }
  const Segment* seg_;
  Eigen::RowVectorXcd r0_, r1_, r2_;
  double constant_ = 0.0;
  bool need1_ = false, need2_ = false;  ///< the rows on c', c'' are not zero
  mutable Eigen::VectorXcd c_, cd_, cdd_;
};

/// SegmentScalar::state_row with its configuration's part kept: p, and the rows whose products with the
/// segment's input give k0 and k1, formed once per decomposition, quantity and order (the segments after
/// the impacts of one run share a few configurations). The same bits as state_row. It holds the
/// decompositions it has seen (so that none is freed, and its address reused, while it is cached).
class StateRowCache {
 public:
  void state_row(const Solution& sol, const Quantity& q, std::size_t seg, bool derivative, Eigen::RowVectorXcd& p,
                 double& k0, double& k1);
  /// q at t_s (the right limit at a segment boundary, as Solution::state): Re(p c(tau)) + k0 + k1 tau by
  /// its row, without the whole state. The element torque is that of q's piece, without friction.
  double value(const Solution& sol, const Quantity& q, double t_s);

 private:
  struct Entry {
    std::shared_ptr<const SpectralPropagator> prop;
    Quantity q;
    bool derivative = false;
    bool kept = false;  ///< a clearance's twist: the decomposition's row, no constants
    Eigen::RowVectorXcd p, r1, r2, d2;  ///< d2: derivative_row(r2)'s row
    double constant = 0.0;
    bool need1 = false, need2 = false;
  };
  std::vector<Entry> entries_;
  Eigen::RowVectorXcd p_;        ///< value's scratch
  Eigen::VectorXcd c_, cd_;
  ModalPoint pt_;  ///< value's exponentials
};

/// The work cap of the analyses of a solution (the searches below, the impact analysis, the studies' scans):
/// the scan intervals its run left of its cap, SolverSummary::max_scan_intervals - scan_intervals. A scene
/// whose fastest mode is far above its other dynamics (a tiny inertia) makes the solver's doubling interval
/// cheap but an analysis's quarter-period scan long: it stops there instead of running without end.
std::size_t analysis_scan_budget(const Solution& sol);
/// One scan interval of an analysis of `sol` on a segment of decomposition `p`, at time t_s: counted against
/// analysis_scan_budget(sol), shared by every search made with `loc` on `sol` (EventLocator::scan_budget).
/// NumericalError when none is left, naming the fastest mode and the cap (exit 3 on the command line).
void charge_analysis_scan(EventLocator& loc, const Solution& sol, const SpectralPropagator& p, double t_s);

/// First t in (t0, t1] where the derivative of q changes sign from `from_sign` to -from_sign (+1: a
/// maximum, -1: a minimum, 0: either). The derivative is a witness of the event search (SegmentScalar::
/// state_row) and its sign changes are found by the same certificate (EventLocator::find_first: no sign
/// change can hide between samples), refined by Brent to 1e-13 s; a sign change across a segment boundary
/// is an extremum at the boundary. The returned sign (of the derivative before the extremum) is in
/// *found_sign if given.
std::optional<double> first_extremum(const Solution& sol, const Quantity& q, double t0_s, double t1_s, int from_sign,
                                     int* found_sign = nullptr);
/// The same with the caller's locator: its step factors, cached by step length and eigenvalues, then serve
/// every search of a solution (the scan steps its points by products, EventLocator::step).
std::optional<double> first_extremum(const Solution& sol, const Quantity& q, double t0_s, double t1_s, int from_sign,
                                     int* found_sign, EventLocator& loc);
/// The same with the caller's cache of state rows too (the searches of one solution's metrics share it).
std::optional<double> first_extremum(const Solution& sol, const Quantity& q, double t0_s, double t1_s, int from_sign,
                                     int* found_sign, EventLocator& loc, StateRowCache& rows);

/// The smallest value of sign * q over [t0, t1] (any quantity: each segment's is a witness by
/// SegmentScalar::state_row), certified within eps (q's unit) by the event search's own exclusion (EventLocator::lower_minimum): each
/// segment is cut at a quarter period of its fastest mode, intervals whose Taylor lower bound cannot beat
/// the best value are excluded, and an interior minimum is located by Brent on the derivative.
double certified_minimum(const Solution& sol, const Quantity& q, double sign, double t0_s, double t1_s, double eps);
/// The same with the caller's locator (as first_extremum).
double certified_minimum(const Solution& sol, const Quantity& q, double sign, double t0_s, double t1_s, double eps,
                         EventLocator& loc);

/// Integral of g(t) over [t0, t1] by adaptive Gauss-Kronrod (GSL qag, 61 points) on every segment piece
/// and at the extra break times given; relative accuracy epsrel.
double integrate_on_segments(const Solution& sol, const std::function<double(std::size_t, double)>& g, double t0_s,
                             double t1_s, const std::vector<double>& breaks, double epsrel = 1e-12);

}  // namespace clunk
