#include "clunk/util/brent.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <memory>

#include "clunk/errors.hpp"

namespace clunk {

namespace {
struct FnContext {
  const std::function<double(double)>* f;
};
double call(double x, void* p) { return (*static_cast<FnContext*>(p)->f)(x); }
int sgn(double v) { return v > 0.0 ? 1 : v < 0.0 ? -1 : 0; }
}  // namespace

double brent_root(const std::function<double(double)>& f, double lo, double hi, double tol) {
  gsl_set_error_handler_off();
  const double flo = f(lo), fhi = f(hi);
  if (flo == 0.0) return lo;
  if (fhi == 0.0) return hi;
  if (sgn(flo) == sgn(fhi)) throw NumericalError("root bracket does not straddle zero");
  std::unique_ptr<gsl_root_fsolver, void (*)(gsl_root_fsolver*)> s(gsl_root_fsolver_alloc(gsl_root_fsolver_brent),
                                                                   gsl_root_fsolver_free);
  FnContext ctx{&f};
  gsl_function F{&call, &ctx};
  if (gsl_root_fsolver_set(s.get(), &F, lo, hi) != GSL_SUCCESS) throw NumericalError("Brent set-up failed");
  for (int it = 0; it < 200; ++it) {
    if (gsl_root_fsolver_iterate(s.get()) != GSL_SUCCESS) throw NumericalError("Brent iteration failed");
    lo = gsl_root_fsolver_x_lower(s.get());
    hi = gsl_root_fsolver_x_upper(s.get());
    if (gsl_root_test_interval(lo, hi, tol, 0.0) == GSL_SUCCESS) break;
  }
  return gsl_root_fsolver_root(s.get());
}

}  // namespace clunk
