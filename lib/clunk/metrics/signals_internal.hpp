// Internal to the clunk library (not installed): the overloads of signals.hpp that take the caller's event
// locator (solver/event_locator.hpp, itself internal: it holds a GSL solver) and its cache of state rows, with
// which the library's own analyses (the map, the impact metrics, the studies) share one scan's step factors and
// rows across every search of a solution. The public overloads make their own.
#pragma once

#include "clunk/metrics/signals.hpp"

namespace clunk {
class EventLocator;
}

namespace clunk {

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

/// One scan interval of an analysis of `sol` on a segment of decomposition `p`, at time t_s: counted against
/// analysis_scan_budget(sol), shared by every search made with `loc` on `sol` (EventLocator::scan_budget).
/// NumericalError when none is left, naming the fastest mode and the cap (exit 3 on the command line).
void charge_analysis_scan(EventLocator& loc, const Solution& sol, const SpectralPropagator& p, double t_s);

/// first_extremum with the caller's locator: its step factors, cached by step length and eigenvalues, then serve
/// every search of a solution (the scan steps its points by products, EventLocator::step).
std::optional<double> first_extremum(const Solution& sol, const Quantity& q, double t0_s, double t1_s, int from_sign,
                                     int* found_sign, EventLocator& loc);
/// The same with the caller's cache of state rows too (the searches of one solution's metrics share it).
std::optional<double> first_extremum(const Solution& sol, const Quantity& q, double t0_s, double t1_s, int from_sign,
                                     int* found_sign, EventLocator& loc, StateRowCache& rows);

/// certified_minimum with the caller's locator (as first_extremum).
double certified_minimum(const Solution& sol, const Quantity& q, double sign, double t0_s, double t1_s, double eps,
                         EventLocator& loc);
/// certified_minimum_at with the caller's locator.
CertifiedMinimum certified_minimum_at(const Solution& sol, const Quantity& q, double sign, double t0_s, double t1_s,
                                      double eps, EventLocator& loc);

}  // namespace clunk
