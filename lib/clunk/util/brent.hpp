// The one Brent root helper of the library (GSL's bracketing Brent), used by the metrics and by the BDF's
// located events. The event locator keeps its own persistent GSL solver for speed (one allocation per run).
#pragma once

#include <functional>

namespace clunk {

/// Root of f on [lo, hi] (f(lo), f(hi) of opposite signs or zero) by GSL's Brent to tol_s. Throws
/// NumericalError if the bracket does not straddle zero or GSL fails.
double brent_root(const std::function<double(double)>& f, double lo, double hi, double tol_s = 1e-13);

}  // namespace clunk
