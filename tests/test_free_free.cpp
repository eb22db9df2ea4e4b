// Free-free bodies (the singular, defective state matrix) against exact polynomials.
#include <doctest/doctest.h>

#include <cmath>

#include "clunk/solver/simulate.hpp"
#include "helpers.hpp"

using namespace clunk;
using test::given;
using test::span;

TEST_CASE("a free body under constant and ramp torque follows the exact polynomial") {
  const double J = 0.25, T0 = 3.0, slope = -40.0, th0 = 0.1, om0 = -2.0;
  const Model m({{"J", J}}, {});
  const Excitation ramp({TorqueChannel{0, {{0.0, T0}, {1.0, T0 + slope}}}}, 1);
  const Solution sol = simulate(m, ramp, given({th0}, {om0}), span(1.5));
  for (double t : {0.0, 0.3, 0.77, 1.0, 1.2, 1.5}) {
    // theta = th0 + om0 t + T0 t^2/(2J) + slope t^3/(6J) until t = 1, then constant torque T0 + slope.
    const double tr = std::min(t, 1.0), s = t - tr;
    const double th1 = th0 + om0 * tr + T0 * tr * tr / (2 * J) + slope * tr * tr * tr / (6 * J);
    const double om1 = om0 + T0 * tr / J + slope * tr * tr / (2 * J);
    const double th = th1 + om1 * s + (T0 + slope) * s * s / (2 * J);
    const double om = om1 + (T0 + slope) * s / J;
    CAPTURE(t);
    CHECK(sol.state(t).theta_rad(0) == doctest::Approx(th).epsilon(1e-13));
    CHECK(sol.state(t).omega_rad_s(0) == doctest::Approx(om).epsilon(1e-13));
    CHECK(sol.state(t).alpha_rad_s2(0) == doctest::Approx((t < 1.0 ? T0 + slope * t : T0 + slope) / J).epsilon(1e-13));
  }
}

TEST_CASE("sub-system in the gap, no damper across it: rigid acceleration under a ramp (Jordan block)") {
  // Two bodies joined by a spring (group A) and a clearance element to a grounded body; the gap is wide,
  // so A moves as a rigid body: theta_mean'' = T(t)/(J1 + J2).
  const Model m({{"J1", 0.2}, {"J2", 0.05}, {"J3", 0.008}},
                {{"k12", 0, 1, 7180.0, 0.15, 0.0}, {"k23", 1, 2, 3.23e5, 0.1, 1.0, false}, {"k3", 2, kGround, 1e4, 1.0, 0.0}});
  const double T0 = 2.0, slope = 30.0;
  const Excitation ramp({TorqueChannel{0, {{0.0, T0}, {0.2, T0 + 0.2 * slope}}}}, 3);
  // Start in rigid motion consistent with the torque: internal twist T0 J2/(J1+J2)/k12, theta_1 - theta_2.
  const double Jt = 0.25;
  InitialState init = given({0.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
  const Solution sol = simulate(m, ramp, init, span(0.2));
  CHECK(sol.events().empty());
  for (double t : {0.05, 0.1, 0.2}) {
    const State s = sol.state(t);
    const double mean = (0.2 * s.theta_rad(0) + 0.05 * s.theta_rad(1)) / Jt;  // mass-weighted angle
    const double expect = (T0 * t * t / 2 + slope * t * t * t / 6) / Jt;
    CAPTURE(t);
    CHECK(mean == doctest::Approx(expect).epsilon(1e-12));
    CHECK(std::abs(s.theta_rad(2)) < 1e-15);
  }
}
