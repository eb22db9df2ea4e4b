// Clearance crossings against closed forms: free flight, contact half-periods, double crossings inside one
// scan interval, grazing touches, coincident events.
#include <doctest/doctest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>

#include "clunk/solver/event_locator.hpp"
#include "clunk/solver/simulate.hpp"
#include "helpers.hpp"

using namespace clunk;
using test::given;
using test::oscillator;
using test::span;

TEST_CASE("one-DOF oscillator with clearance: every crossing time in closed form to 1e-12 s") {
  // Mass J on a contact spring k with clearance delta, undamped; starts mid-gap with speed v.
  // Free flight over half the gap takes (delta/2)/v, a contact lasts pi/w, a full gap crossing delta/v.
  const double J = 0.01, k = 4.0e4, delta = 2e-3, v = 0.7;
  const double w = std::sqrt(k / J);
  const auto m = oscillator(J, k, 0.0, delta);
  for (double scan : {0.0, 1e-2, 1.0}) {
    const Solution sol = simulate(m, Excitation({}, 1), given({0.0}, {v}), span(0.05, scan));
    REQUIRE(sol.events().size() >= 10);
    double t = 0.5 * delta / v;
    std::int8_t side = 1;
    for (std::size_t i = 0; i < 10; i += 2) {
      CAPTURE(scan);
      CAPTURE(i);
      CHECK(std::abs(sol.events()[i].t_s - t) < 1e-12);
      CHECK(sol.events()[i].to == side);
      t += std::numbers::pi / w;
      CHECK(std::abs(sol.events()[i + 1].t_s - t) < 1e-12);
      CHECK(sol.events()[i + 1].to == 0);
      t += delta / v;
      side = static_cast<std::int8_t>(-side);
    }
  }
}

TEST_CASE("damped contact: exit after pi/w_d with the velocity reduced by exp(-zeta w pi / w_d)") {
  const double J = 0.02, k = 5.0e4, c = 3.0, delta = 1e-3, v = 0.5;
  const auto m = oscillator(J, k, c, delta, /*damper_in_gap=*/false);
  const double w = std::sqrt(k / J), zeta = c / (2 * std::sqrt(k * J)), wd = w * std::sqrt(1 - zeta * zeta);
  const Solution sol = simulate(m, Excitation({}, 1), given({0.0}, {v}), span(0.01));
  REQUIRE(sol.events().size() >= 3);
  const double t1 = 0.5 * delta / v, t2 = t1 + std::numbers::pi / wd;
  CHECK(std::abs(sol.events()[0].t_s - t1) < 1e-12);
  CHECK(std::abs(sol.events()[1].t_s - t2) < 1e-12);
  const double v2 = -v * std::exp(-zeta * w * std::numbers::pi / wd);
  CHECK(sol.state(t2).omega_rad_s(0) == doctest::Approx(v2).epsilon(1e-10));
  // Undamped gap: crosses to -delta/2 in delta/|v2|.
  CHECK(std::abs(sol.events()[2].t_s - (t2 + delta / std::abs(v2))) < 1e-11);
}

TEST_CASE("free flight under a constant torque: the crossing is the root of a quadratic") {
  const double J = 0.05, k = 1e5, delta = 4e-3, v = -0.3, T = 2.0;  // decelerates, turns, reaches +delta/2
  const auto m = oscillator(J, k, 0.0, delta);
  const double a = T / J;
  // psi(t) = v t + a t^2/2 = delta/2  ->  t = (-v + sqrt(v^2 + 2 a delta/2))/a
  const double t1 = (-v + std::sqrt(v * v + a * delta)) / a;
  const Solution sol = simulate(m, Excitation::constant(0, 1, T), given({0.0}, {v}), span(0.1));
  REQUIRE(!sol.events().empty());
  CHECK(std::abs(sol.events()[0].t_s - t1) < 1e-12);
  CHECK(sol.events()[0].to == 1);
}

TEST_CASE("double crossing inside one scan interval is found, and a near miss is not an impact") {
  // Constant torque -1 on J = 1 from psi = 0 at speed v: the peak is v^2/2 against delta/2 = 0.5.
  const double delta = 1.0, k = 1e4;
  const auto m = oscillator(1.0, k, 0.0, delta);
  const Excitation push = Excitation::constant(0, 1, -1.0);
  for (double scan : {0.0, 0.5, 5.0}) {
    CAPTURE(scan);
    {  // overshoot by 2e-9 rad: in and out of contact within microseconds
      const double v = std::sqrt(1.0 + 4e-9);
      const Solution sol = simulate(m, push, given({0.0}, {v}), span(1.5, scan));
      REQUIRE(sol.events().size() == 2);
      const double t_in = v - std::sqrt(v * v - 1.0);  // root of v t - t^2/2 = 1/2
      CHECK(std::abs(sol.events()[0].t_s - t_in) < 1e-12);
      CHECK(sol.events()[0].to == 1);
      CHECK(sol.events()[1].to == 0);
      CHECK(sol.events()[1].t_s - sol.events()[0].t_s < 1e-3);
    }
    {  // falls short by 2e-9 rad: no event
      const double v = std::sqrt(1.0 - 4e-9);
      const Solution sol = simulate(m, push, given({0.0}, {v}), span(1.5, scan));
      CHECK(sol.events().empty());
    }
  }
}

TEST_CASE("a near touch decided by the minimum's sign: entered by a margin of 1e-9 to 1e-14 rad, or missed by it") {
  // J = 1 under T = -t from psi = 0 at speed 1/2: psi = t/2 - t^3/6 peaks at 1/3 at t = 1. With delta/2 = 1/3 - m
  // the gap is entered just before t = 1; with delta/2 = 1/3 + m it never is. The search locates the minimum
  // of the convex witness delta/2 - psi by Brent on its (quadratic, so not one-step) derivative and stops as
  // soon as the minimum's sign is decided (EventLocator::convex_minimum): it must decide both ways correctly
  // down to margins a hundred times the witness's rounding.
  const double eps = std::numeric_limits<double>::epsilon();
  const Excitation push = Excitation::ramp(0, 1, 0.0, -10.0, 0.0, 10.0);
  for (const double margin : {1e-9, 1e-12, 1e-14}) {
    for (const double scan : {0.0, 0.3, 5.0}) {
      CAPTURE(margin);
      CAPTURE(scan);
      {
        const double delta = 2.0 * (1.0 / 3.0 - margin);
        const auto model = oscillator(1.0, 1e4, 0.0, delta);
        const Solution sol = simulate(model, push, given({0.0}, {0.5}), span(2.0, scan));
        REQUIRE(sol.events().size() >= 1);
        CHECK(sol.events()[0].to == 1);
        // The entry: t/2 - t^3/6 = delta/2 by Newton in long double from below t = 1 (psi rises there).
        const long double L = 0.5L * delta;
        long double t = 1.0L - std::sqrt(2.0L * (1.0L / 3.0L - L));
        for (int it = 0; it < 60; ++it) t -= (t / 2 - t * t * t / 6 - L) / (0.5L - t * t / 2);
        const double slope = 0.5 - 0.5 * static_cast<double>(t * t);
        // psi's rounding (a few ulps of 1/3) over its slope at the crossing
        CHECK(std::abs(sol.events()[0].t_s - static_cast<double>(t)) <= 4.0 * eps / slope);
      }
      {
        const auto model = oscillator(1.0, 1e4, 0.0, 2.0 * (1.0 / 3.0 + margin));
        const Solution sol = simulate(model, push, given({0.0}, {0.5}), span(2.0, scan));
        CHECK(sol.events().empty());
      }
    }
  }
}

TEST_CASE("the search's bounds from w'' and |w'''| hold for exponential sums, and decide touches the bound on |w''| cannot") {
  // w(x) = Re sum a_k e^{l_k x} + w0 on [0, h]: w, w', w'' in closed form at the ends, and
  // |w'''| <= sum |a_k| |l_k|^3 max(1, e^{Re l_k h}). The lower bound of w must lie below w, and w' within
  // the rate bounds, at every point of a fine grid (to the rounding of the sums).
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int decided_by_cubic = 0, trials_near = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::complex<double> a[3], l[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = {u(rng), u(rng)};
      l[k] = {0.5 * u(rng), 6.0 * u(rng)};
    }
    const double h = 0.05 + 0.95 * (1.0 + u(rng));
    const auto part = [&](double x, int order) {
      std::complex<double> s = 0.0;
      for (int k = 0; k < 3; ++k) s += a[k] * std::pow(l[k], order) * std::exp(l[k] * x);
      return s.real();
    };
    double M3 = 0.0, M2 = 0.0, scale = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double grow = std::max(1.0, std::exp(l[k].real() * h));
      M3 += std::abs(a[k]) * std::pow(std::abs(l[k]), 3) * grow;
      M2 += std::abs(a[k]) * std::pow(std::abs(l[k]), 2) * grow;
      scale += std::abs(a[k]) * grow;
    }
    // An offset that puts the minimum just above or below zero, or well above it.
    constexpr int kGrid = 4000;
    double lowest = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= kGrid; ++i) lowest = std::min(lowest, part(h * i / kGrid, 0));
    const double w0 = -lowest + (trial % 3 == 0 ? 0.3 : 1e-3) * scale * u(rng);
    const double tol = 1e-12 * scale * (1.0 + M3);
    const double lb = cubic_lower_bound(w0 + part(0, 0), part(0, 1), part(0, 2), w0 + part(h, 0), part(h, 1), part(h, 2), M3, h);
    const auto [rlo, rhi] = rate_bounds(part(0, 1), part(0, 2), part(h, 1), part(h, 2), M3, h);
    bool below = true, within = true;
    double wmin = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= kGrid; ++i) {
      const double x = h * i / kGrid, wx = w0 + part(x, 0), dx = part(x, 1);
      wmin = std::min(wmin, wx);
      below = below && lb <= wx + tol;
      within = within && rlo <= dx + tol && dx <= rhi + tol;
    }
    CAPTURE(trial);
    CHECK(below);
    CHECK(within);
    if (wmin > 0.0 && wmin < 0.05 * scale) {
      ++trials_near;
      const double quad = taylor_lower_bound(w0 + part(0, 0), part(0, 1), w0 + part(h, 0), part(h, 1), M2, h);
      if (lb > 0.0 && !(quad > 0.0)) ++decided_by_cubic;
    }
  }
  // The cubic bound is the sharper one on short intervals: it decides many near touches alone.
  MESSAGE("near touches: ", trials_near, ", decided by the cubic bound alone: ", decided_by_cubic);
  REQUIRE(trials_near > 100);
  CHECK(decided_by_cubic > trials_near / 10);

  // Attained: w = (x - 0.3)^2 + 1e-9 on [0, 1] (w''' = 0) has the lower bound 1e-9 to rounding, where the
  // bound from |w''| <= 2 alone is negative; with the offset negative the bound is too. w' = 2 (x - 0.3)
  // spans [-0.6, 1.4] exactly.
  for (const double off : {1e-9, -1e-9}) {
    const auto w = [&](double x) { return (x - 0.3) * (x - 0.3) + off; };
    const double lb = cubic_lower_bound(w(0), -0.6, 2.0, w(1), 1.4, 2.0, 0.0, 1.0);
    CHECK(std::abs(lb - off) <= 1e-15);
    CHECK(taylor_lower_bound(w(0), -0.6, w(1), 1.4, 2.0, 1.0) < -0.1);
    const auto [rlo, rhi] = rate_bounds(-0.6, 2.0, 1.4, 2.0, 0.0, 1.0);
    CHECK(rlo == doctest::Approx(-0.6).epsilon(1e-15));
    CHECK(rhi == doctest::Approx(1.4).epsilon(1e-15));
  }
}

TEST_CASE("grazing touch: psi reaches delta/2 tangentially and leaves at once") {
  // psi = t - t^2/2 peaks at exactly 1/2 = delta/2 at t = 1 (exact in binary arithmetic).
  const auto m = oscillator(1.0, 1e4, 0.0, 1.0);
  for (double scan : {0.0, 0.3, 5.0}) {
    CAPTURE(scan);
    const Solution sol = simulate(m, Excitation::constant(0, 1, -1.0), given({0.0}, {1.0}), span(2.0, scan));
    REQUIRE(sol.events().size() == 2);
    CHECK(sol.events()[0].to == 1);
    CHECK(sol.events()[1].to == 0);
    CHECK(std::abs(sol.events()[0].t_s - 1.0) < 1e-6);  // a double root: located to ~sqrt(eps) in value
    CHECK(sol.events()[1].t_s - sol.events()[0].t_s <= 1e-9);
    CHECK(sol.state(2.0).theta_rad(0) == doctest::Approx(0.0).epsilon(1e-9));  // 2 - 4/2
  }
}

TEST_CASE("two clearances switching at the same instant") {
  // Two identical independent bodies, each with a clearance to ground, identical motion.
  const Model m({{"a", 0.01}, {"b", 0.01}},
                {{"ka", 0, kGround, 4e4, 0.0, 2e-3}, {"kb", 1, kGround, 4e4, 0.0, 2e-3}});
  const Solution sol = simulate(m, Excitation({}, 2), given({0.0, 0.0}, {0.7, 0.7}), span(0.02));
  REQUIRE(sol.events().size() >= 8);
  for (std::size_t i = 0; i + 1 < 8; i += 2) {
    CHECK(sol.events()[i].t_s == sol.events()[i + 1].t_s);
    CHECK(sol.events()[i].element != sol.events()[i + 1].element);
    CHECK(sol.events()[i].to == sol.events()[i + 1].to);
  }
  CHECK(std::abs(sol.events()[0].t_s - 1e-3 / 0.7) < 1e-12);
}

TEST_CASE("a crossing that coincides with an excitation breakpoint") {
  // Free flight at v reaches delta/2 at t1 = 0.5e-3/0.5 = 1e-3 s exactly where a torque step begins.
  const double J = 0.01, k = 4e4, delta = 1e-3, v = 0.5, t1 = 1e-3;
  const auto m = oscillator(J, k, 0.0, delta);
  const Excitation kick({TorqueChannel{0, {{t1, 0.0}, {t1, 3.0}}}}, 1);
  const Solution sol = simulate(m, kick, given({0.0}, {v}), span(0.02));
  REQUIRE(!sol.events().empty());
  CHECK(std::abs(sol.events()[0].t_s - t1) < 1e-12);
  CHECK(sol.events()[0].to == 1);
  // In contact under constant torque T: psi - d/2 = (T/k)(1 - cos w s) + (v/w) sin w s.
  const double w = std::sqrt(k / J), s = 2e-4;
  const double expect = 0.5 * delta + (3.0 / k) * (1 - std::cos(w * s)) + (v / w) * std::sin(w * s);
  CHECK(sol.state(t1 + s).theta_rad(0) == doctest::Approx(expect).epsilon(1e-11));
}
