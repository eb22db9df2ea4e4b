// The spectral propagator against an independent method: the matrix exponential of the augmented
// (Van Loan) system, by Eigen's scaling-and-squaring Pade (unsupported/MatrixFunctions).
#include <doctest/doctest.h>

#include "clunk/model/state_space.hpp"
#include "clunk/model/spectral_propagator.hpp"
#include "clunk/solver/event_locator.hpp"
#include "helpers.hpp"
#include "van_loan.hpp"

using namespace clunk;
using clunk::test::van_loan;

namespace {

// The fast split of a kernel (SpectralPropagator::fast_split, fast_lower_bound) against the whole state on
// 401 points of [tau0, tau0 + h]: the fast part is sum over the fast modes' coordinates j (pairs taken
// apart) of Re(r_j c_j'' / lambda_j^2), since c_j'' = G e^{lambda tau} for a mode that drives no rigid
// coordinate; its values and slopes at the ends are the split's, its modulus stays below the amplitude, and
// the rest g = f - fast has |g''| <= M2 and |g'''| <= M3. fast_lower_bound lies below sigma f (for sigma =
// +-1) everywhere. Returns how many of these intervals, with an offset that puts fast_lower_bound just above
// zero, the Taylor bounds alone (taylor_lower_bound, cubic_lower_bound) leave undecided.
int check_fast_split(const SpectralPropagator& p, const ModalCoeffs& k, const Eigen::RowVectorXcd& r, const RowKernel& f,
                     double tau0, double h, double min_rate_h) {
  ModalPoint pa, pb;
  p.exponentials(k, tau0, pa);
  p.exponentials(k, tau0 + h, pb);
  SpectralPropagator::FastSplit fs;
  if (!SpectralPropagator::fast_split(f, pa, pb, h, min_rate_h, fs)) return 0;
  // The fast modes' coordinates, from the kernel's terms (one per evaluated mode, in modal order).
  const int m0 = p.n_rigid() + p.n_free();
  std::vector<int> fast;
  for (int q = 0, e = 0; q < p.n_modal(); ++q) {
    if (p.conjugate_of(q) < q) continue;  // the second of a pair: with its first
    if (f.terms[static_cast<std::size_t>(e)].abs_lambda * h > min_rate_h) {
      fast.push_back(m0 + q);
      if (p.conjugate_of(q) != q) fast.push_back(m0 + q + 1);
    }
    ++e;
  }
  REQUIRE(!fast.empty());
  struct Point {
    double f, d, c, fast[3], g2, g3, scale, s2, s3;  // s2, s3: the moduli of the terms g2, g3 sum
  };
  const auto at = [&](double tau) {
    Eigen::VectorXcd c, cd, cdd, c3;
    p.evaluate(k, tau, c, cd);
    p.second_derivative(k, cd, cdd);
    p.next_derivative(cdd, c3);
    Point v{real_dot(r, c), real_dot(r, cd), real_dot(r, cdd), {0.0, 0.0, 0.0}, real_dot(r, cdd), real_dot(r, c3), 0.0,
            r.cwiseAbs().dot(cdd.cwiseAbs()), r.cwiseAbs().dot(c3.cwiseAbs())};
    for (int j : fast) {
      const std::complex<double> l = p.eigenvalues()(j - m0), y = r(j) * cdd(j);
      v.fast[0] += (y / (l * l)).real();
      v.fast[1] += (y / l).real();
      v.fast[2] += y.real();
      v.g2 -= y.real();
      v.g3 -= (r(j) * c3(j)).real();
      v.scale += std::abs(y) / std::norm(l) * (1.0 + std::abs(l) * h) * (1.0 + std::abs(l) * h);
    }
    return v;
  };
  const Point A = at(tau0), B = at(tau0 + h);
  CHECK(std::abs(fs.fast[0] - A.fast[0]) <= 1e-12 * A.scale);
  CHECK(std::abs(fs.fast[1] - A.fast[1]) <= 1e-12 * A.scale / h);
  CHECK(std::abs(fs.fast[2] - A.fast[2]) <= 1e-12 * A.scale / (h * h));
  CHECK(std::abs(fs.fast[3] - B.fast[0]) <= 1e-12 * B.scale);
  CHECK(std::abs(fs.fast[4] - B.fast[1]) <= 1e-12 * B.scale / h);
  CHECK(std::abs(fs.fast[5] - B.fast[2]) <= 1e-12 * B.scale / (h * h));
  double lowest[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  // Each check to the rounding of the whole-state sums it reads (1e-12 of their terms' moduli).
  double scale = 0.0;
  bool fast_within = true, g2_within = true, g3_within = true;
  for (int i = 0; i <= 400; ++i) {
    const Point v = at(tau0 + h * i / 400.0);
    lowest[0] = std::min(lowest[0], v.f);
    lowest[1] = std::min(lowest[1], -v.f);
    fast_within = fast_within && std::abs(v.fast[0]) <= fs.amplitude + 1e-12 * v.scale;
    g2_within = g2_within && std::abs(v.g2) <= fs.M2 + 1e-12 * v.s2;
    g3_within = g3_within && std::abs(v.g3) <= fs.M3 + 1e-12 * v.s3;
    scale = std::max(scale, v.scale + std::abs(v.f));
  }
  CHECK(fast_within);
  CHECK(g2_within);
  CHECK(g3_within);
  int undecided = 0;
  for (int side = 0; side < 2; ++side) {
    const double sigma = side == 0 ? 1.0 : -1.0;
    const EndValues ea{sigma * A.f, sigma * A.d, sigma * A.c}, eb{sigma * B.f, sigma * B.d, sigma * B.c};
    const double lb = fast_lower_bound(f, sigma, pa, pb, h, min_rate_h, ea, eb);
    CHECK(lb <= lowest[side] + 1e-12 * scale);
    // An offset (the witness's kappa) that lifts the bound to 1e-9 of its scale above zero.
    const double kappa = -lb + 1e-9 * scale;
    double M2 = 0.0, M3 = 0.0;
    SpectralPropagator::derivative_bounds(f, pa, h, M2, M3);
    const bool decided_plain = taylor_lower_bound(ea.w + kappa, ea.d, eb.w + kappa, eb.d, M2, h) > 0.0 ||
                               cubic_lower_bound(ea.w + kappa, ea.d, ea.c, eb.w + kappa, eb.d, eb.c, M3, h) > 0.0;
    CHECK(lowest[side] + kappa > 0.0);
    if (!decided_plain) ++undecided;
  }
  return undecided;
}

// The witness kernel against the whole closed form it folds: for functionals of every kind
// (a twist, a speed, a mix of all coordinates) its f, f' and f'' agree with Re(r c), Re(r c'), Re(r c'') of
// evaluate() and second_derivative(); and its bounds M2, M3 on [tau, tau + h] are never below the second
// and third derivatives (the third from next_derivative) at 201 points of the interval, nor above the
// bounds formed from the whole state there. The fast split checked on intervals short and long (returns how
// many of them it alone decides, check_fast_split).
int check_kernel(const Model& m, const SpectralPropagator& p, const ModalCoeffs& k) {
  int decided_by_split = 0;
  const int n = m.n_inertias();
  std::vector<Eigen::RowVectorXd> gs;
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(2 * n);
  g(0) = 1.0;
  g(n - 1) = -1.0;
  gs.push_back(g);  // a twist across the whole chain
  g.setZero();
  g(2 * n - 1) = p.w0();
  gs.push_back(g);  // the speed of the last inertia
  for (int i = 0; i < 2 * n; ++i) g(i) = 0.3 + 0.1 * i * (i % 2 ? -1.0 : 1.0);
  gs.push_back(g);  // every coordinate
  for (const Eigen::RowVectorXd& gi : gs) {
    const Eigen::RowVectorXcd r = p.functional(gi);
    RowKernel f;
    p.row_kernel(r, k, f);
    for (double tau : {0.0, 1e-6, 3e-4, 4e-3, 0.03}) {
      Eigen::VectorXcd c, cd, cdd;
      p.evaluate(k, tau, c, cd);
      p.second_derivative(k, cd, cdd);
      ModalPoint pt;
      p.exponentials(k, tau, pt);
      const KernelValues v = SpectralPropagator::kernel_values(f, pt);
      const auto scale = [&](const Eigen::VectorXcd& x) { return (r.cwiseAbs().transpose().cwiseProduct(x.cwiseAbs())).sum(); };
      CAPTURE(tau);
      CAPTURE(m.describe(p.config()));
      CHECK(std::abs(v.f - real_dot(r, c)) <= 1e-12 * scale(c));
      CHECK(std::abs(v.d - real_dot(r, cd)) <= 1e-12 * scale(cd));
      CHECK(std::abs(v.c - real_dot(r, cdd)) <= 1e-12 * scale(cdd));
    }
    // A point stepped by h (products with e^{lambda h}, as the event scan steps) is the point computed
    // afresh, to rounding: every mode's exponentials, and the kernel's f, f', f'' there.
    for (const std::pair<double, double>& start : {std::pair{0.0, 1e-4}, std::pair{2.5e-3, 7e-4}, std::pair{0.01, 3e-3}}) {
      const double tau0 = start.first, h = start.second;
      ModalPoint from, factors, to, fresh;
      p.exponentials(k, tau0, from);
      p.step_factors(h, factors);
      double tau = tau0;
      for (int i = 1; i <= EventLocator::kMaxSteps; ++i) {
        tau += h;
        p.step(k, from, factors, tau, to);
        p.exponentials(k, tau, fresh);
        CAPTURE(tau);
        CAPTURE(m.describe(p.config()));
        CHECK(to.steps == i);
        REQUIRE(to.modes.size() == fresh.modes.size());
        for (std::size_t e = 0; e < to.modes.size(); ++e) {
          const ModalPoint::Mode& a = to.modes[e];
          const ModalPoint::Mode& b = fresh.modes[e];
          const double mag = std::abs(b.ez) + std::abs(b.em1);
          CHECK(std::abs(a.ez - b.ez) <= 1e-13 * std::abs(b.ez));
          CHECK(std::abs(a.em1 - b.em1) <= 1e-13 * mag);
          CHECK(std::abs(a.ex - b.ex) <= 1e-13 * b.ex);
          CHECK(std::abs(a.p2 - b.p2) <= 1e-12 * (std::abs(b.p2) + 1e-300));
          CHECK(std::abs(a.p3 - b.p3) <= 1e-12 * (std::abs(b.p3) + 1e-300));
        }
        const KernelValues vs = SpectralPropagator::kernel_values(f, to), vf = SpectralPropagator::kernel_values(f, fresh);
        Eigen::VectorXcd c, cd, cdd;
        p.evaluate(k, tau, c, cd);
        p.second_derivative(k, cd, cdd);
        const auto scale = [&](const Eigen::VectorXcd& x) { return (r.cwiseAbs().transpose().cwiseProduct(x.cwiseAbs())).sum(); };
        CHECK(std::abs(vs.f - vf.f) <= 1e-13 * scale(c));
        CHECK(std::abs(vs.d - vf.d) <= 1e-13 * scale(cd));
        CHECK(std::abs(vs.c - vf.c) <= 1e-13 * scale(cdd));
        std::swap(from, to);
      }
    }
    for (const std::pair<double, double>& span : {std::pair{0.0, 2e-4}, std::pair{1e-3, 1e-3}, std::pair{0.01, 0.02}}) {
      const double tau0 = span.first, h = span.second;  // named copies: CAPTURE cannot take a structured binding (clang 14)
      ModalPoint pt;
      p.exponentials(k, tau0, pt);
      double M2 = 0.0, M3 = 0.0;
      SpectralPropagator::derivative_bounds(f, pt, h, M2, M3);
      double max2 = 0.0, max3 = 0.0;
      for (int i = 0; i <= 200; ++i) {
        Eigen::VectorXcd c, cd, cdd, c3;
        p.evaluate(k, tau0 + h * i / 200.0, c, cd);
        p.second_derivative(k, cd, cdd);
        p.next_derivative(cdd, c3);
        max2 = std::max(max2, std::abs(real_dot(r, cdd)));
        max3 = std::max(max3, std::abs(real_dot(r, c3)));
      }
      CAPTURE(tau0);
      CAPTURE(h);
      CHECK(max2 <= M2);
      CHECK(max3 <= M3);
      // Never looser than the bound from the whole state (a conjugate pair taken together, not apart).
      Eigen::VectorXcd c, cd, cdd;
      p.evaluate(k, tau0, c, cd);
      p.second_derivative(k, cd, cdd);
      double M2s = 0.0, M3s = 0.0;
      p.derivative_bounds(r, k, cdd, h, M2s, M3s);
      CHECK(M2 <= M2s * (1.0 + 1e-9));
      CHECK(M3 <= M3s * (1.0 + 1e-9));
    }
    for (const std::pair<double, double>& span : {std::pair{0.0, 2e-4}, std::pair{1e-3, 1e-3}, std::pair{0.0, 5e-3}, std::pair{0.01, 0.02}})
      for (const double min_rate_h : {0.0, 3.0}) {
        const double tau0 = span.first, h = span.second;
        CAPTURE(tau0);
        CAPTURE(h);
        CAPTURE(min_rate_h);
        CAPTURE(m.describe(p.config()));
        decided_by_split += check_fast_split(p, k, r, f, tau0, h, min_rate_h);
      }
  }
  return decided_by_split;
}

// A segment's coefficients from a physical state (rad, rad/s), a torque (N m) and its slope (N m/s).
ModalCoeffs coefficients(const Model& m, const SpectralPropagator& p, const Configuration& config,
                         const Eigen::VectorXd& torque, const Eigen::VectorXd& slope, const Eigen::VectorXd& x0_phys) {
  const Eigen::VectorXd Jinv = m.J().cwiseInverse();
  Eigen::VectorXd x0 = x0_phys;
  x0.tail(m.n_inertias()) /= p.w0();
  return {p.project_state(x0), p.project_accel(Jinv.cwiseProduct(torque + m.offsets(config))),
          p.project_accel(Jinv.cwiseProduct(slope))};
}

// Returns check_kernel's count.
int check_configuration(const Model& m, const Configuration& config, const Eigen::VectorXd& torque,
                        const Eigen::VectorXd& slope, const Eigen::VectorXd& x0_phys) {
  const double w0 = velocity_scale(m);
  const SpectralPropagator p(m, config, w0);
  const int n = m.n_inertias();
  const Eigen::VectorXd Jinv = m.J().cwiseInverse();
  Eigen::VectorXd x0 = x0_phys;
  x0.tail(n) /= w0;
  const ModalCoeffs k = coefficients(m, p, config, torque, slope, x0_phys);
  Eigen::VectorXd b0 = Eigen::VectorXd::Zero(2 * n), b1 = Eigen::VectorXd::Zero(2 * n);
  b0.tail(n) = Jinv.cwiseProduct(torque + m.offsets(config)) / w0;
  b1.tail(n) = Jinv.cwiseProduct(slope) / w0;
  const int decided_by_split = check_kernel(m, p, k);
  const Eigen::MatrixXd A = state_matrix(m, config, w0);
  for (double tau : {0.0, 1e-6, 3e-4, 4e-3, 0.03}) {
    Eigen::VectorXcd c, cd;
    p.evaluate(k, tau, c, cd);
    const Eigen::VectorXd x = p.reconstruct(c);
    const Eigen::VectorXd ref = van_loan(A, b0, b1, x0, tau);
    CAPTURE(tau);
    CAPTURE(m.describe(config));
    CHECK((x - ref).norm() <= 1e-10 * (ref.norm() + x0.norm()));
    // The derivative is the right-hand side of the ODE at that state.
    const Eigen::VectorXd xdot = p.reconstruct(cd);
    const Eigen::VectorXd rhs = A * ref + b0 + tau * b1;
    CHECK((xdot - rhs).norm() <= 1e-9 * (rhs.norm() + 1.0));
  }
  return decided_by_split;
}

}  // namespace

TEST_CASE("propagator = Van Loan exponential in every contact state of the paper model") {
  const Scene sc = paper_scene();
  const Model& m = *sc.model;
  Eigen::VectorXd x0(10);
  x0 << 0.013, 0.011, 0.0104, 0.0098, 0.0093, 1.2, -0.4, 2.5, 0.3, -0.8;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(5), s = Eigen::VectorXd::Zero(5);
  u(0) = 60.0;
  s(0) = -1600.0;
  int decided_by_split = 0;
  for (int st : {1, 0, -1}) {
    Configuration c = m.all_contact();
    c.state[1] = static_cast<std::int8_t>(st);
    decided_by_split += check_configuration(m, c, u, s, x0);
  }
  // Over the longer intervals the fast split decides what the Taylor bounds alone cannot.
  MESSAGE("intervals the fast split alone decides: ", decided_by_split);
  CHECK(decided_by_split > 0);
}

TEST_CASE("propagator handles the defective free-free case (no damper across the open gap)") {
  // J1-J2 floating with no damper acting across k23's gap: a Jordan block of the zero eigenvalue.
  Scene sc = paper_scene();
  std::vector<Element> els = sc.model->elements();
  els[1].damper_in_gap = false;
  const Model m(sc.model->inertias(), els);
  Configuration c = m.all_contact();
  c.state[1] = 0;
  const SpectralPropagator p(m, c, velocity_scale(m));
  CHECK(p.n_rigid() == 1);
  CHECK(p.n_free() == 1);
  Eigen::VectorXd x0(10);
  x0 << 0.0, 0.001, -0.0002, 0.0, 0.0, 3.0, 2.0, -1.0, 0.5, 0.0;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(5), s = Eigen::VectorXd::Zero(5);
  u(0) = -40.0;
  s(0) = 900.0;
  check_configuration(m, c, u, s, x0);
}

TEST_CASE("propagator: a near-defective gap state (tiny damper across the open clearance) stays exact") {
  // c23 = 1e-6 (1e-5 of the paper's): eigenvalues 0 and about -4e-6 s^-1 nearly coincide; the slow mode
  // becomes a refined triangular block with the rigid mode (kappa coupling, phi3 integral under the ramp).
  // The plain eigenvectors would give a condition number near 1e10.
  Scene sc = paper_scene();
  std::vector<Element> els = sc.model->elements();
  els[1].c_N_m_s_per_rad = 1e-6;
  const Model m(sc.model->inertias(), els);
  Configuration c = m.all_contact();
  c.state[1] = 0;
  const SpectralPropagator p(m, c, velocity_scale(m));
  CHECK(p.condition() < 1e3);
  Eigen::VectorXd x0(10);
  x0 << 0.01, 0.009, 0.0004, 0.0003, 0.0002, 0.8, 0.5, -0.3, 0.1, 0.05;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(5), s = Eigen::VectorXd::Zero(5);
  u(0) = 30.0;
  s(0) = -900.0;
  check_configuration(m, c, u, s, x0);
}

TEST_CASE("propagator: two floating groups, one damped to ground and one not") {
  // a-b joined by a spring, floating with no damper to anything; c tied to ground only by a damper.
  const Model m({{"a", 0.1}, {"b", 0.2}, {"c", 0.05}},
                {{"kab", 0, 1, 5000.0, 0.4, 0.0}, {"cc", 2, kGround, 0.0, 0.7, 0.0}});
  const SpectralPropagator p(m, m.all_contact(), velocity_scale(m));
  CHECK(p.n_rigid() == 2);  // {a, b} and {c} have no spring to ground
  CHECK(p.n_free() == 1);   // {a, b} has no damper to ground either
  Eigen::VectorXd x0(6);
  x0 << 0.1, -0.2, 0.3, 1.0, 2.0, -3.0;
  Eigen::VectorXd u(3), s(3);
  u << 1.0, -2.0, 0.5;
  s << 10.0, 0.0, -4.0;
  check_configuration(m, m.all_contact(), u, s, x0);
}

TEST_CASE("e^z - 1 and phi2 are accurate near 0 and through the series/closed-form switch") {
  for (double r : {1e-12, 1e-6, 0.199999, 0.200001, 0.3, 0.499999, 0.500001, 4.0, 30.0}) {
    for (std::complex<double> dir : {std::complex<double>(1, 0), std::complex<double>(-0.6, 0.8), std::complex<double>(0, -1),
                                     std::complex<double>(-1, 0)}) {
      const std::complex<double> z = r * dir;
      std::complex<double> ez, em1;
      exp_expm1(z, ez, em1);
      const std::complex<double> p2 = phi2(z, em1);
      // Reference in long double: the power series where it cannot cancel (|z| < 1), exp beyond.
      const std::complex<long double> zl(z.real(), z.imag());
      const std::complex<long double> ezl = std::exp(zl);
      std::complex<long double> e1 = ezl - 1.0L, p2l = (ezl - 1.0L - zl) / (zl * zl);
      if (r < 1.0) {
        std::complex<long double> s1 = 0, s2 = 0, term = 1;
        for (int k = 0; k < 40; ++k) {
          s1 += term;
          s2 += term / static_cast<long double>(k + 2);
          term = term * zl / static_cast<long double>(k + 2);
        }
        e1 = zl * s1;
        p2l = s2;
      }
      const std::complex<double> ref_em1(static_cast<double>(e1.real()), static_cast<double>(e1.imag()));
      const std::complex<double> ref_ez(static_cast<double>(ezl.real()), static_cast<double>(ezl.imag()));
      const std::complex<double> ref_p2(static_cast<double>(p2l.real()), static_cast<double>(p2l.imag()));
      CAPTURE(z);
      CHECK(std::abs(em1 - ref_em1) <= 4e-16 * std::abs(ref_em1));
      CHECK(std::abs(ez - ref_ez) <= 4e-16 * std::abs(ref_ez));
      CHECK(std::abs(p2 - ref_p2) <= 1e-14 * std::abs(ref_p2));
    }
  }
}

TEST_CASE("EventLocator: each root is refined to the resolution of double, not to the event tolerance") {
  // A twist of the paper model across its open clearance (five modes) watched against levels it reaches at
  // chosen times. At the root returned, the witness must be zero to its rounding (a few eps of the twist's
  // size), not to what 1e-13 s of its motion would move it. Refined only to a bracket of the 1e-13 s event
  // tolerance, Brent returned the bracket's upper end, up to 1e-13 s past the crossing, by an amount that
  // depended on its path (doc/design.md, "Root precision").
  const Scene sc = paper_scene();
  const Model& m = *sc.model;
  Eigen::VectorXd x0(10);
  x0 << 0.013, 0.011, 0.0104, 0.0098, 0.0093, 1.2, -0.4, 2.5, 0.3, -0.8;
  Configuration config = m.all_contact();
  config.state[1] = 0;
  const SpectralPropagator p(m, config, velocity_scale(m));
  Eigen::VectorXd u = Eigen::VectorXd::Zero(5), slope = Eigen::VectorXd::Zero(5);
  u(0) = 60.0;
  slope(0) = -1600.0;
  const ModalCoeffs k = coefficients(m, p, config, u, slope, x0);
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(10);
  g(1) = 1.0;
  g(2) = -1.0;  // theta_2 - theta_3, the twist of k23
  // Bound at t = 0 and at t = 0.25 s: the bracket is two ulps of the absolute time (kRootRel |t|), so a
  // segment that starts later has its roots refined to that coarser resolution, and no finer.
  for (const double origin : {0.0, 0.25}) {
    EventLocator loc;
    loc.bind(&p, &k, 1e-13, origin);
    Witness w;
    w.p = p.functional(g);
    loc.prepare(w);
    Sample s0 = loc.sample(0.0), s;
    const double psi0 = loc.value_at(w, s0);  // sigma = 1, kappa = 0: psi(0)
    const double eps = std::numeric_limits<double>::epsilon();
    int roots = 0;
    double worst = 0.0, worst_ulps = 0.0;
    for (int i = 1; i <= 40; ++i) {
      const double target = 6e-4 * i;
      loc.point(target, s);
      w.sigma = 1.0;
      w.kappa = 0.0;
      const double level = loc.value_at(w, s);  // psi(target): a level the twist passes then
      w.sigma = psi0 > level ? 1.0 : -1.0;      // so that w(0) > 0
      w.kappa = -w.sigma * level;
      const std::optional<double> r = loc.find_first(w, s0, loc.sample(1.25 * target));
      REQUIRE(r.has_value());  // w(target) = 0 to rounding: a root by 1.25 target at the latest
      ++roots;
      loc.point(*r, s);
      const double at = loc.value_at(w, s), rate = std::abs(loc.rate_at(w, s));
      // What may be left at the root: the witness's rounding (eps of the twist's size, its level and the
      // modal sum's terms of the same size) and its motion over the bracket, two ulps of the absolute time.
      const double scale = std::max(std::abs(level), std::abs(psi0));
      const double allowed = 64.0 * eps * scale + rate * EventLocator::kRootRel * (origin + *r);
      CAPTURE(origin);
      CAPTURE(target);
      CAPTURE(*r);
      CHECK(at <= 0.0);
      CHECK(std::abs(at) <= allowed);
      worst = std::max(worst, std::abs(at) / allowed);
      worst_ulps = std::max(worst_ulps, std::abs(at) / (eps * scale));
    }
    MESSAGE("origin " << origin << " s, " << roots << " roots: |w| at the root up to " << worst_ulps
                      << " eps of the twist, " << worst << " of what is allowed");
    CHECK(roots == 40);
  }
}
