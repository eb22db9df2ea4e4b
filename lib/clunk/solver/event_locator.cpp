#include "clunk/solver/event_locator.hpp"

#include <gsl/gsl_errno.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "clunk/errors.hpp"

namespace clunk {

double taylor_lower_bound(double w0, double d0, double w1, double d1, double M2, double h) {
  const auto q0 = [&](double x) { return w0 + d0 * x - 0.5 * M2 * x * x; };
  const auto q1 = [&](double x) { return w1 - d1 * (h - x) - 0.5 * M2 * (h - x) * (h - x); };
  // q0 - q1 is affine in x, so the two bounds cross at most once; each is concave, so on each piece the
  // larger one attains its minimum at an end of the piece.
  const double D0 = q0(0.0) - q1(0.0), Dh = q0(h) - q1(h);
  if ((D0 >= 0.0) == (Dh >= 0.0)) {
    return D0 >= 0.0 ? std::min(q0(0.0), q0(h)) : std::min(q1(0.0), q1(h));
  }
  const double xs = h * D0 / (D0 - Dh);
  const double left = D0 >= 0.0 ? std::min(q0(0.0), q0(xs)) : std::min(q1(0.0), q1(xs));
  const double right = D0 >= 0.0 ? std::min(q1(xs), q1(h)) : std::min(q0(xs), q0(h));
  return std::min(left, right);
}

namespace {
// The smallest value on [0, s] of q(x) = w + d x + c x^2/2 - M x^3/6 (M >= 0): at an end, or at the local
// minimum, the smaller root of q'(x) = d + c x - M x^2/2 (q' is negative outside its roots, positive between).
double cubic_minimum(double w, double d, double c, double M, double s) {
  const auto q = [&](double x) { return w + x * (d + x * (0.5 * c - x * (M / 6.0))); };
  double lo = std::min(w, q(s));
  double x1 = std::numeric_limits<double>::quiet_NaN();
  if (M > 0.0) {
    const double disc = c * c + 2.0 * M * d;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      x1 = c > 0.0 ? -2.0 * d / (c + sq) : (c - sq) / M;
    }
  } else if (c > 0.0) {
    x1 = -d / c;
  }
  if (x1 > 0.0 && x1 < s) lo = std::min(lo, q(x1));
  return lo;
}
}  // namespace

double cubic_lower_bound(double w0, double d0, double c0, double w1, double d1, double c1, double M3, double h) {
  // Each half from its own end: w(x) >= q0(x) on [0, h/2] and w(h - y) >= q1(y) on [0, h/2].
  const double s = 0.5 * h;
  return std::min(cubic_minimum(w0, d0, c0, M3, s), cubic_minimum(w1, -d1, c1, M3, h - s));
}

std::pair<double, double> rate_bounds(double d0, double c0, double d1, double c1, double M3, double h) {
  // On [0, h/2], w'(x) lies within d0 + c0 x -+ M3 x^2/2; on [h/2, h], w'(h - y) within d1 - c1 y -+ M3 y^2/2.
  // The lower polynomials are concave and the upper ones convex, so each is extreme at an end of its half.
  const double s = 0.5 * h, r = 0.5 * M3 * s * s;
  const double a = d0 + c0 * s, b = d1 - c1 * s;
  return {std::min({d0, a - r, d1, b - r}), std::max({d0, a + r, d1, b + r})};
}

double fast_lower_bound(const RowKernel& f, double sigma, const ModalPoint& a, const ModalPoint& b, double h,
                        double min_rate_h, EndValues at_a, EndValues at_b) {
  SpectralPropagator::FastSplit fs;
  if (!SpectralPropagator::fast_split(f, a, b, h, min_rate_h, fs)) return -std::numeric_limits<double>::infinity();
  const double qa = at_a.w - sigma * fs.fast[0], qda = at_a.d - sigma * fs.fast[1], qca = at_a.c - sigma * fs.fast[2];
  const double qb = at_b.w - sigma * fs.fast[3], qdb = at_b.d - sigma * fs.fast[4], qcb = at_b.c - sigma * fs.fast[5];
  const double slow = std::max(taylor_lower_bound(qa, qda, qb, qdb, fs.M2, h), cubic_lower_bound(qa, qda, qca, qb, qdb, qcb, fs.M3, h));
  return slow - fs.amplitude - fs.rounding;
}

EventLocator::EventLocator() {
  static std::once_flag once;  // GSL's default handler aborts; clunk checks every return code instead.
  std::call_once(once, [] { gsl_set_error_handler_off(); });
  solver_ = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  if (!solver_) throw NumericalError("cannot allocate GSL root solver");
}

EventLocator::~EventLocator() { gsl_root_fsolver_free(solver_); }

void EventLocator::bind(const SpectralPropagator* prop, const ModalCoeffs* coeffs, double tol, double t_origin_s) {
  prop_ = prop;
  coeffs_ = coeffs;
  tol_ = tol;
  root_floor_s_ = kRootRel * std::abs(t_origin_s) + std::numeric_limits<double>::min();
  bound_at_ = ++counter_;
  bound_factors_size_ = 0;
  root_tau_ = std::numeric_limits<double>::quiet_NaN();  // a root point belongs to the segment it was found on
}

const ModalPoint& EventLocator::factors(double h) {
  for (std::size_t k = 0; k < bound_factors_size_; ++k) {
    const BoundFactors& b = bound_factors_[k];
    if (b.h == h && factors_[b.index].generation == b.generation) return factors_[b.index].f;
  }
  const Eigen::VectorXcd& lambda = prop_->eigenvalues();
  std::size_t i = 0;
  while (i < factors_.size() && !(factors_[i].h == h && factors_[i].lambda.size() == lambda.size() && factors_[i].lambda == lambda))
    ++i;
  if (i == factors_.size()) {
    constexpr std::size_t kCached = 32;  // once full, round robin
    if (factors_.size() < kCached) factors_.emplace_back();
    else i = factors_next_++ % kCached;
    Factors& e = factors_[i];
    e.h = h;
    e.lambda = lambda;
    e.generation = ++counter_;
    prop_->step_factors(h, e.f);
  }
  // Remembered for this binding (the scan and its bisections ask for two or three lengths a segment).
  const std::size_t k = bound_factors_size_ < bound_factors_.size() ? bound_factors_size_++ : bound_factors_next_++ % bound_factors_.size();
  bound_factors_[k] = {h, i, factors_[i].generation};
  return factors_[i].f;
}

double EventLocator::split(const Sample& a, const Sample& b, double h_nominal, Sample& m) {
  // An interval of nominal length H (a scan step, b = fl(a + H), or a half of one) is halved at
  // fl(a + H/2), stepped from a with the factors of H/2: cached once for the configuration, as the scan's
  // step lengths are H0 2^k and their halves recur. Any other interval (clipped at a segment's end) has
  // its midpoint computed. Returns the nominal length of the halves (NaN: none).
  const double hm = 0.5 * h_nominal, tm = a.tau + hm;
  if (a.pt.steps < kMaxSteps && a.pt.tau == a.tau && tm > a.tau && tm < b.tau) {
    const ModalPoint& f = factors(hm);
    ++evaluations_;
    m.tau = tm;
    m.memo_size = 0;
    m.step_h = hm;
    prop_->step(*coeffs_, a.pt, f, tm, m.pt);
    return hm;
  }
  point(a.tau + 0.5 * (b.tau - a.tau), m);
  return std::numeric_limits<double>::quiet_NaN();
}

double EventLocator::nominal(const Sample& a, const Sample& b) {
  return b.step_h > 0.0 && a.tau + b.step_h == b.tau ? b.step_h : std::numeric_limits<double>::quiet_NaN();
}

void EventLocator::step(const Sample& a, double h, double tb, Sample& b) {
  if (a.pt.steps >= kMaxSteps || tb != a.tau + h || a.pt.tau != a.tau) {
    point(tb, b);
    return;
  }
  ++evaluations_;
  b.tau = tb;
  b.memo_size = 0;
  b.step_h = h;
  prop_->step(*coeffs_, a.pt, factors(h), tb, b.pt);
}

Sample& EventLocator::midpoint(int depth) {
  const auto d = static_cast<std::size_t>(depth);
  while (pool_.size() <= d) pool_.emplace_back();  // a deque: the shallower depths' samples stay in place
  return pool_[d];
}

void EventLocator::prepare(Witness& w) {
  prop_->row_kernel(w.p, *coeffs_, w.kernel);
  w.kernel_locator = this;
  w.kernel_id = ++counter_;
}

void EventLocator::check_prepared(const Witness& w) const {
  if (w.kernel_locator != this || w.kernel_id <= bound_at_)
    throw std::logic_error("EventLocator: witness not prepared for the bound segment");
}

void EventLocator::share_kernel(const Witness& from, Witness& w) const {
  check_prepared(from);
  if (w.p != from.p) throw std::logic_error("EventLocator::share_kernel: the witnesses watch different rows");
  w.kernel = from.kernel;
  w.kernel_locator = from.kernel_locator;
  w.kernel_id = from.kernel_id;
}

Sample::Memo& EventLocator::memo(const Witness& w, const Sample& s) const {
  for (int i = 0; i < s.memo_size; ++i)
    if (s.memo[static_cast<std::size_t>(i)].id == w.kernel_id) return s.memo[static_cast<std::size_t>(i)];
  // Full: the first entry makes room (a scan reads one or two kernels a point).
  const int slot = s.memo_size < static_cast<int>(s.memo.size()) ? s.memo_size++ : 0;
  Sample::Memo& m = s.memo[static_cast<std::size_t>(slot)];
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m = {w.kernel_id, SpectralPropagator::kernel_values(w.kernel, s.pt), nan, nan, nan};
  return m;
}

double EventLocator::value_at(const Witness& w, const Sample& s) const {
  return w.sigma * kernel_values(w, s).f + w.kappa + w.kappa1 * s.tau;
}
double EventLocator::rate_at(const Witness& w, const Sample& s) const { return w.sigma * kernel_values(w, s).d + w.kappa1; }

Sample EventLocator::sample(double tau) const {
  Sample s;
  sample(tau, s);
  return s;
}

void EventLocator::sample(double tau, Sample& s) const {
  ++evaluations_;
  s.tau = tau;
  s.memo_size = 0;
  s.step_h = 0.0;
  prop_->exponentials(*coeffs_, tau, s.pt);
  prop_->evaluate(*coeffs_, s.pt, s.c, s.cdot);
  prop_->second_derivative(*coeffs_, s.cdot, s.cddot);
}

void EventLocator::point(double tau, Sample& s) const {
  ++evaluations_;
  s.tau = tau;
  s.memo_size = 0;
  s.step_h = 0.0;
  prop_->exponentials(*coeffs_, tau, s.pt);
}

namespace {
struct BrentContext {
  const Witness* w;
  const SpectralPropagator* prop;
  const ModalCoeffs* coeffs;
  // A minimum search (EventLocator::convex_minimum): the function is w', and each point reads w as well.
  bool minimum;
  ModalPoint* pt;  // the locator's scratch: evaluated in place, no allocation per iteration
  // A root search keeps its last point where w <= 0 (EventLocator::root_point); null for a minimum search.
  ModalPoint* far_pt = nullptr;
  double* far_tau = nullptr;
  // The bracket's ends and the kernel's values there, known from the search (gsl_root_fsolver_set would
  // compute both again).
  double lo, hi, flo, fhi;
  // For a minimum search, the last point's time, w and w' (tau is NaN until a point is evaluated).
  double last_tau = std::numeric_limits<double>::quiet_NaN(), last_f = 0.0, last_d = 0.0, last_c = 0.0;
};

// w (or w' for a minimum search) from the prepared witness's kernel: the point's exponentials and one sum over
// the modes (three for a minimum search).
double kernel_fn(BrentContext& ctx, double tau) {
  if (tau == ctx.lo) return ctx.flo;
  if (tau == ctx.hi) return ctx.fhi;
  const Witness& w = *ctx.w;
  ctx.prop->exponentials(*ctx.coeffs, tau, *ctx.pt);
  const ModalPoint& pt = *ctx.pt;
  if (ctx.minimum) {
    const KernelValues v = SpectralPropagator::kernel_values(w.kernel, pt);
    ctx.last_tau = tau;
    ctx.last_f = w.sigma * v.f + w.kappa + w.kappa1 * tau;
    ctx.last_d = w.sigma * v.d + w.kappa1;
    ctx.last_c = w.sigma * v.c;
    return ctx.last_d;
  }
  const double f = w.sigma * SpectralPropagator::kernel_value(w.kernel, pt) + w.kappa + w.kappa1 * tau;
  if (ctx.far_pt && f <= 0.0) {
    *ctx.far_pt = pt;
    *ctx.far_tau = tau;
  }
  return f;
}

double brent_fn(double tau, void* params) { return kernel_fn(*static_cast<BrentContext*>(params), tau); }
}  // namespace

double EventLocator::brent_fn_value(const Witness& w, double tau) {
  ++evaluations_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  BrentContext ctx{&w, prop_, coeffs_, false, &scratch_, nullptr, nullptr, nan, nan, nan, nan};
  return kernel_fn(ctx, tau);
}

namespace {
// GSL's Brent on ctx's function from ctx's bracket, until the bracket closes to kRootRel |t| (floor_s: that at
// the segment's start) or settled(lower, upper) holds. Returns the upper end: the far side of a crossing, so
// that the new state is entered.
template <class Settled>
double run_brent(gsl_root_fsolver* solver, BrentContext& ctx, double floor_s, std::size_t& iterations,
                 std::size_t& evaluations, const Settled& settled) {
  gsl_function F{&brent_fn, &ctx};
  if (gsl_root_fsolver_set(solver, &F, ctx.lo, ctx.hi) != GSL_SUCCESS)
    throw NumericalError("Brent bracket does not straddle zero");
  double b = ctx.hi;
  for (int it = 0; it < 200; ++it) {
    ++iterations;
    ++evaluations;
    if (gsl_root_fsolver_iterate(solver) != GSL_SUCCESS) throw NumericalError("Brent iteration failed");
    const double a = gsl_root_fsolver_x_lower(solver);
    b = gsl_root_fsolver_x_upper(solver);
    if (settled(a, b) || gsl_root_test_interval(a, b, floor_s, EventLocator::kRootRel) == GSL_SUCCESS) break;
  }
  return b;
}
}  // namespace

namespace {
// Newton on the cubic Hermite interpolant of values f0 > 0, f1 <= 0 and slopes d0, d1 (per unit of the
// interval) at 0 and 1, from t: its root in (0, 1), or NaN if the iteration leaves it or the cubic does not
// fall there.
double hermite_newton(double f0, double f1, double d0, double d1, double t) {
  for (int it = 0; it < 8; ++it) {
    const double t2 = t * t, t3 = t2 * t;
    const double p = (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * d0 + (3 * t2 - 2 * t3) * f1 + (t3 - t2) * d1;
    const double dp = (6 * t2 - 6 * t) * (f0 - f1) + (3 * t2 - 4 * t + 1) * d0 + (3 * t2 - 2 * t) * d1;
    if (!(dp < 0.0)) return std::numeric_limits<double>::quiet_NaN();
    const double step = p / dp;
    t -= step;
    if (!(t > 0.0 && t < 1.0)) return std::numeric_limits<double>::quiet_NaN();
    if (std::abs(step) <= 1e-12 * t) break;
  }
  return t;
}
// Its root: from the secant's, or else from the end where it is not positive (a witness that starts rising
// from near zero, concave, crosses late: Newton from the start runs uphill).
double hermite_root(double f0, double f1, double d0, double d1) {
  const double t = hermite_newton(f0, f1, d0, d1, f0 / (f0 - f1));
  return std::isfinite(t) ? t : hermite_newton(f0, f1, d0, d1, 1.0);
}
}  // namespace

double EventLocator::brent(const Witness& w, const End& lo, const End& hi, double dlo, double dhi, double M3) {
  BrentContext ctx{&w, prop_, coeffs_, false, &scratch_, &root_pt_, &root_tau_, lo.tau, hi.tau, lo.f, hi.f};
  root_tau_ = std::numeric_limits<double>::quiet_NaN();
  // Before Brent, the bracket is cut close around the root (doc/design.md, "Root cuts"): at the
  // root of the ends' cubic Hermite interpolant (x1), then on both sides of the estimate xn = x1 + step +
  // bend, where step = -w/w' is the Newton step from x1 and bend = -w'' step^2 / (2 w') its error to second
  // order (w, w', w'' from the one kernel evaluation at x1), at a quarter of the root tolerance plus 1e-4
  // |bend| from it.
  // Each point only narrows the bracket (its sign decides the side), so the certificate is the one Brent
  // gives: a sign change across a bracket of kRootRel |t|. When the cut bracket already passes that test,
  // nothing is left for Brent to do; when a cut misses (the root beyond a side), Brent starts from what the
  // cuts left.
  const double h = hi.tau - lo.tau;
  const double t1 = std::isfinite(dlo) && std::isfinite(dhi) ? hermite_root(lo.f, hi.f, dlo * h, dhi * h)
                                                             : std::numeric_limits<double>::quiet_NaN();
  const double x1 = lo.tau + t1 * h;
  if (std::isfinite(t1) && x1 > ctx.lo && x1 < ctx.hi) {
    // w, w', w'' at x: the bracket's end on its side (f > 0: the lower). After the first cut each point is
    // close to the last one: its exponentials are the last point's times those of the short step between
    // them, by the exponential's series (no transcendentals), a rounding or two more per point.
    bool have_last = false;
    const auto cut = [&](double x) {
      ++evaluations_;
      ++root_iterations_;
      if (have_last && scratch_.steps < kMaxSteps && prop_->short_step_factors(x - scratch_.tau, short_factors_)) {
        prop_->step(*coeffs_, scratch_, short_factors_, x, scratch_next_);
        std::swap(scratch_, scratch_next_);
      } else {
        prop_->exponentials(*coeffs_, x, scratch_);
      }
      have_last = true;
      const KernelValues v = SpectralPropagator::kernel_values(w.kernel, scratch_);
      const KernelValues r{w.sigma * v.f + w.kappa + w.kappa1 * x, w.sigma * v.d + w.kappa1, w.sigma * v.c};
      if (!std::isfinite(r.f)) throw NumericalError("event search: the witness is not finite inside its bracket (overflow)");
      if (r.f > 0.0) {
        ctx.lo = x;
        ctx.flo = r.f;
      } else {
        ctx.hi = x;
        ctx.fhi = r.f;
        root_pt_ = scratch_;
        root_tau_ = x;
      }
      return r;
    };
    // From the last point x (values k), up to three rounds: the far side of the estimate first; if the
    // root lies beyond it, the next round starts there (its step is then tiny), else the near side closes.
    double x = x1;
    KernelValues k = cut(x1);
    for (int round = 0; round < 3; ++round) {
      const double step = -k.f / k.d;
      if (k.f == 0.0 || !std::isfinite(step)) break;
      const double bend = -0.5 * k.c * step * step / k.d;  // the Newton step's own error, to second order
      const double xn = x + step + bend;
      const double margin = 1e-4 * std::abs(bend) + 0.25 * (kRootRel * std::abs(xn) + root_floor_s_);
      const double far = xn + std::copysign(margin, step), near = xn - std::copysign(margin, step);
      if (!(far > ctx.lo && far < ctx.hi)) break;
      const KernelValues kf = cut(far);
      if ((kf.f > 0.0) != (k.f > 0.0)) {
        if (near > ctx.lo && near < ctx.hi) {
          // The near side from x's Taylor polynomial: w(near) >= T(s) - M3 |s|^3 / 6 with s = near - x. Where
          // that is positive, near is on x's (positive) side without an evaluation; else it is evaluated.
          const double s = near - x;
          const double lower = k.f + s * (k.d + 0.5 * s * k.c) - M3 * std::abs(s * s * s) / 6.0;
          if (k.f > 0.0 && lower > 0.0) {
            ctx.lo = near;
            ctx.flo = lower;
          } else {
            cut(near);
          }
        }
        break;
      }
      x = far;
      k = kf;
    }
    if (gsl_root_test_interval(ctx.lo, ctx.hi, root_floor_s_, kRootRel) == GSL_SUCCESS) return ctx.hi;
  }
  return run_brent(solver_, ctx, root_floor_s_, root_iterations_, evaluations_, [](double, double) { return false; });
}

EventLocator::Minimum EventLocator::convex_minimum(const Witness& w, const End& lo, const End& hi, double clo, double chi,
                                                   double M3, double value_tol) {
  BrentContext ctx{&w, prop_, coeffs_, true, &scratch_, nullptr, nullptr, lo.tau, hi.tau, lo.f, hi.f};
  // w is convex on the bracket, which holds w's minimum t*: at any x in it w(x) - w(t*) <= w'(x) (x - t*),
  // at most |w'(x)| (upper - lower); and where w'' >= mu > 0 on the bracket (mu >= w''(x) - M3 (upper -
  // lower)), w(x) - w(t*) <= w'(x)^2 / (2 mu), far smaller near the minimum. The search is settled at a point
  // x of the bracket [lower, upper] once that excess decides what is asked (see convex_minimum in the header).
  const auto settled = [&](double x_f, double x_d, double x_c, double lower, double upper) {
    double excess = std::abs(x_d) * (upper - lower);
    if (const double mu = x_c - M3 * (upper - lower); mu > 0.0) excess = std::min(excess, x_d * x_d / (2.0 * mu));
    return value_tol < 0.0 ? x_f < 0.0 || x_f - excess > 0.0 : excess <= value_tol;
  };
  // Cuts before Brent, as for a root (brent()): at the root of the cubic Hermite interpolant of w' from its
  // values and w'' at the ends, then at the Newton step on w' from there; each narrows the bracket by the
  // sign of w' and is tested at once.
  const double h = hi.tau - lo.tau;
  double x = std::isfinite(clo) && std::isfinite(chi) ? hermite_root(-lo.f, -hi.f, -clo * h, -chi * h)
                                                      : std::numeric_limits<double>::quiet_NaN();
  x = lo.tau + x * h;
  for (int cut = 0; cut < 2 && std::isfinite(x) && x > ctx.lo && x < ctx.hi; ++cut) {
    ++evaluations_;
    ++root_iterations_;
    prop_->exponentials(*coeffs_, x, scratch_);
    const KernelValues v = SpectralPropagator::kernel_values(w.kernel, scratch_);
    const double f = w.sigma * v.f + w.kappa + w.kappa1 * x, d = w.sigma * v.d + w.kappa1, c = w.sigma * v.c;
    if (!std::isfinite(f) || !std::isfinite(d)) throw NumericalError("event search: the witness is not finite inside its bracket (overflow)");
    if (d < 0.0) {
      ctx.lo = x;
      ctx.flo = d;
    } else {
      ctx.hi = x;
      ctx.fhi = d;
    }
    if (settled(f, d, c, ctx.lo, ctx.hi)) return {x, f};
    if (d == 0.0) return {x, f};  // the minimum itself
    x -= d / c;
  }
  bool early = false;
  const double b = run_brent(solver_, ctx, root_floor_s_, root_iterations_, evaluations_, [&](double lower, double upper) {
    // Brent's last point is its estimate, inside the bracket.
    if (!(ctx.last_tau >= lower && ctx.last_tau <= upper)) return false;
    early = settled(ctx.last_f, ctx.last_d, ctx.last_c, lower, upper);
    return early;
  });
  if (early) return {ctx.last_tau, ctx.last_f};
  return {b, brent_fn_value(w, b)};
}

std::optional<double> EventLocator::find_first(const Witness& w, const Sample& a, const Sample& b) {
  check_prepared(w);
  excluded_at_once_ = false;
  subdivisions_left_ = max_subdivisions;
  return recurse(w, a, b, 0, nominal(a, b));
}

EventLocator::Interval EventLocator::interval(const Witness& w, const Sample& a, const Sample& b) {
  Sample::Memo& ma = memo(w, a);  // a's entry: its values, and its bounds if an interval of length h had them
  const KernelValues& ka = ma.v;
  const KernelValues& kb = kernel_values(w, b);
  const double s = w.sigma;
  Interval v{b.tau - a.tau, s * ka.f + w.kappa + w.kappa1 * a.tau, s * kb.f + w.kappa + w.kappa1 * b.tau,
             s * ka.d + w.kappa1, s * kb.d + w.kappa1, 0.0, 0.0, s * ka.c + s * kb.c, s * ka.c, s * kb.c};
  if (ma.bounds_h == v.h) {
    v.M2 = ma.M2;
    v.M3 = ma.M3;
  } else {
    SpectralPropagator::derivative_bounds(w.kernel, a.pt, v.h, v.M2, v.M3);
    ma.bounds_h = v.h;
    ma.M2 = v.M2;
    ma.M3 = v.M3;
  }
  if (!std::isfinite(v.wa) || !std::isfinite(v.wb) || !std::isfinite(v.da) || !std::isfinite(v.db) || !std::isfinite(v.M2) ||
      !std::isfinite(v.M3))
    throw NumericalError("event search: the witness or its derivative bounds are not finite (overflow)");
  if (--subdivisions_left_ < 0)
    throw NumericalError("event search: no certificate after " + std::to_string(max_subdivisions) +
                         " intervals (the witness stays within rounding of its boundary)");
  return v;
}

double EventLocator::fast_lower_bound(const Witness& w, const Sample& a, const Sample& b, const Interval& v) const {
  return clunk::fast_lower_bound(w.kernel, w.sigma, a.pt, b.pt, v.h, kFastRateH, {v.wa, v.da, v.ca}, {v.wb, v.db, v.cb});
}

std::optional<double> EventLocator::recurse(const Witness& w, const Sample& a, const Sample& b, int depth, double h_nominal) {
  const Interval v = interval(w, a, b);
  const auto [h, wa, wb, da, db, M2, M3, c2, ca, cb] = v;
  if (wb > 0.0 && (taylor_lower_bound(wa, da, wb, db, M2, h) > 0.0 || cubic_lower_bound(wa, da, ca, wb, db, cb, M3, h) > 0.0)) {
    excluded_at_once_ = depth == 0;
    return std::nullopt;
  }
  // The same with the fast modes taken by their amplitude (fast_lower_bound), formed only where the plain
  // bounds have not decided.
  if (wb > 0.0 && fast_lower_bound(w, a, b, v) > 0.0) {
    excluded_at_once_ = depth == 0;
    return std::nullopt;
  }

  // Monotone (w' bounded by (w'(a) + w'(b) -+ M2 h)/2 as w'' is above, or on each half by its end's
  // quadratic Taylor polynomial -+ M3 x^2/2, rate_bounds): increasing from w(a) > 0, no root; decreasing, a
  // root iff w(b) <= 0, and only one.
  const End A{a.tau, wa}, B{b.tau, wb};
  const auto [rate_lo, rate_hi] = rate_bounds(da, ca, db, cb, M3, h);
  if (0.5 * (da + db - M2 * h) > 0.0 || rate_lo > 0.0) {
    excluded_at_once_ = depth == 0;
    return std::nullopt;
  }
  if (0.5 * (da + db + M2 * h) < 0.0 || rate_hi < 0.0)
    return wb > 0.0 ? std::nullopt : std::optional<double>(brent(w, A, B, da, db, M3));
  const bool concave = 0.5 * (c2 + M3 * h) <= 0.0;
  const bool convex = 0.5 * (c2 - M3 * h) >= 0.0;
  if (concave) return wb > 0.0 ? std::nullopt : std::optional<double>(brent(w, A, B, da, db, M3));
  if (convex) {
    if (da >= 0.0) return std::nullopt;
    if (db <= 0.0) return wb <= 0.0 ? std::optional<double>(brent(w, A, B, da, db, M3)) : std::nullopt;
    // w's minimum; settled as soon as w is negative there (the root is then the one before it) or the
    // minimum is certified positive.
    const Minimum mn = convex_minimum(w, {a.tau, da}, {b.tau, db}, ca, cb, M3, -1.0);
    if (mn.value > 0.0) return std::nullopt;
    return brent(w, A, {mn.tau, mn.value}, da, 0.0, M3);
  }

  if (depth >= kMaxDepth || h <= 1e-3 * tol_) {
    if (wb <= 0.0) return b.tau;
    ++unresolved_;
    return std::nullopt;
  }
  Sample& m = midpoint(depth);
  const double half = split(a, b, h_nominal, m);
  if (auto r = recurse(w, a, m, depth + 1, half)) return r;
  return recurse(w, m, b, depth + 1, half);
}

void EventLocator::lower_minimum(const Witness& w, const Sample& a, const Sample& b, double eps, Extremum& best) {
  check_prepared(w);
  subdivisions_left_ = max_subdivisions;
  excluded_at_once_ = false;
  for (const Sample* s : {&a, &b}) {
    const double v = value_at(w, *s);
    if (v < best.value) best = {s->tau, v};
  }
  minimum_recurse(w, a, b, 0, nominal(a, b), eps, best);
}

void EventLocator::minimum_recurse(const Witness& w, const Sample& a, const Sample& b, int depth, double h_nominal, double eps,
                                   Extremum& best) {
  const Interval v = interval(w, a, b);
  const auto [h, wa, wb, da, db, M2, M3, c2, ca, cb] = v;
  if (taylor_lower_bound(wa, da, wb, db, M2, h) >= best.value - eps ||
      cubic_lower_bound(wa, da, ca, wb, db, cb, M3, h) >= best.value - eps) {
    excluded_at_once_ = depth == 0;
    return;
  }
  // Monotone (w' of one sign, bounded as in recurse) or concave: the minimum is at an end, already counted.
  if (0.5 * (da + db - M2 * h) >= 0.0 || 0.5 * (da + db + M2 * h) <= 0.0) return;
  if (0.5 * (c2 + M3 * h) <= 0.0) return;
  if (0.5 * (c2 - M3 * h) >= 0.0) {        // convex: an interior minimum only where w' turns from - to +
    if (da >= 0.0 || db <= 0.0) return;
    // Located to within a thousandth of eps of the minimum's value.
    const Minimum mn = convex_minimum(w, {a.tau, da}, {b.tau, db}, ca, cb, M3, 1e-3 * eps);
    if (mn.value < best.value) best = {mn.tau, mn.value};
    return;
  }
  // Before the interval is halved: the bound with the fast modes taken by their amplitude.
  if (fast_lower_bound(w, a, b, v) >= best.value - eps) return;
  if (depth >= kMaxDepth || h <= 1e-3 * tol_) {
    ++unresolved_;
    return;
  }
  Sample& m = midpoint(depth);
  const double half = split(a, b, h_nominal, m);
  const double vm = value_at(w, m);
  if (vm < best.value) best = {m.tau, vm};
  minimum_recurse(w, a, m, depth + 1, half, eps, best);
  minimum_recurse(w, m, b, depth + 1, half, eps, best);
}

}  // namespace clunk
