// Scalar quantities of an exact solution, their derivatives, and the search for their extrema and
// integrals. Everything here evaluates the exact segments: peaks are roots of the exact derivative
// (Brent-refined), integrals are adaptive Gauss-Kronrod quadrature on each segment.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "clunk/solution/solution.hpp"

namespace clunk {

struct Quantity {
  /// element_torque is the spring and damper torque (no friction part); slipping_torque is the whole torque
  /// of an element that slips or has no friction (+-T_f added; SegmentScalar refuses a segment where it is
  /// stuck: that torque is a constraint torque); jerk is d alpha / dt (SegmentScalar refuses `derivative`).
  enum class Kind { omega, alpha, twist, element_torque, jerk, slipping_torque };
  Kind kind = Kind::alpha;
  int index = 0;  ///< inertia (omega, alpha, jerk) or element (twist, element_torque, slipping_torque)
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

/// The work cap of the analyses of a solution (the searches below, the impact analysis, the studies' scans):
/// the scan intervals its run left of its cap, SolverSummary::max_scan_intervals - scan_intervals. A scene
/// whose fastest mode is far above its other dynamics (a tiny inertia) makes the solver's doubling interval
/// cheap but an analysis's quarter-period scan long: it stops there instead of running without end.
std::size_t analysis_scan_budget(const Solution& sol);

/// First t in (t0, t1] where the derivative of q changes sign from `from_sign` to -from_sign (+1: a
/// maximum, -1: a minimum, 0: either). The derivative is a witness of the event search (SegmentScalar::
/// state_row) and its sign changes are found by the same certificate (EventLocator::find_first: no sign
/// change can hide between samples), refined by Brent to 1e-13 s; a sign change across a segment boundary
/// is an extremum at the boundary. The returned sign (of the derivative before the extremum) is in
/// *found_sign if given.
std::optional<double> first_extremum(const Solution& sol, const Quantity& q, double t0_s, double t1_s, int from_sign,
                                     int* found_sign = nullptr);

/// The smallest value of sign * q over [t0, t1] (any quantity: each segment's is a witness by
/// SegmentScalar::state_row), certified within eps (q's unit) by the event search's own exclusion (EventLocator::lower_minimum): each
/// segment is cut at a quarter period of its fastest mode, intervals whose Taylor lower bound cannot beat
/// the best value are excluded, and an interior minimum is located by Brent on the derivative.
double certified_minimum(const Solution& sol, const Quantity& q, double sign, double t0_s, double t1_s, double eps);

/// A certified minimum and the time where that value is taken (an evaluated point of the search).
struct CertifiedMinimum {
  double value = 0.0;  ///< of sign * q, as certified_minimum
  double t_s = 0.0;
};
/// certified_minimum with the time of the value it returns (the same value, bit for bit).
CertifiedMinimum certified_minimum_at(const Solution& sol, const Quantity& q, double sign, double t0_s, double t1_s,
                                      double eps);

/// Integral of g(t) over [t0, t1] by adaptive Gauss-Kronrod (GSL qag, 61 points) on every segment piece
/// and at the extra break times given; relative accuracy epsrel.
double integrate_on_segments(const Solution& sol, const std::function<double(std::size_t, double)>& g, double t0_s,
                             double t1_s, const std::vector<double>& breaks, double epsrel = 1e-12);

}  // namespace clunk
