// The stability matrix's scenes: the exact solver's result asserted in each (conservation law for all,
// closed forms where they exist, a tight BDF where they do not).
#include <doctest/doctest.h>

#include <cmath>

#include "clunk/simulation.hpp"
#include "clunk/solution/compare.hpp"
#include "clunk/solver/bdf.hpp"
#include "clunk/studies/stability.hpp"
#include "helpers.hpp"

using namespace clunk;

namespace {
const StabilityScene& scene(const std::string& name) {
  static const std::vector<StabilityScene> all = stability_scenes();
  for (const StabilityScene& s : all)
    if (s.name == name) return s;
  throw std::runtime_error("no scene " + name);
}
Solution run(const StabilityScene& s) { return simulate(s.scene); }
}  // namespace

TEST_CASE("every stability scene: the exact solution conserves energy to 1e-9") {
  for (const StabilityScene& s : stability_scenes()) {
    CAPTURE(s.name);
    const Solution sol = run(s);
    const EnergyBalance b = energy_balance(sol);
    const double scale = std::max({std::abs(b.work_in_J), b.dissipated_J, b.kinetic_begin_J + b.potential_begin_J});
    CHECK(std::abs(b.residual_J()) <= 1e-9 * scale);
  }
}

TEST_CASE("stability scenes with closed forms") {
  CHECK(run(scene("near-grazing")).events().empty());
  const Solution g = run(scene("grazing"));
  REQUIRE(g.events().size() == 2);
  CHECK(std::abs(g.events()[0].t_s - 1.0) < 1e-6);
  CHECK(run(scene("shallow-impact")).events().size() == 2);
  CHECK(run(scene("no-clearance")).events().empty());
  const Solution c = run(scene("corner-crossing"));
  REQUIRE(!c.events().empty());
  CHECK(std::abs(c.events()[0].t_s - 1e-3) < 1e-12);
  const Solution sim = run(scene("simultaneous"));
  REQUIRE(sim.events().size() >= 2);
  CHECK(sim.events()[0].t_s == sim.events()[1].t_s);
  // Free-free: the mass-weighted angle of J1-J2 follows the ramp's double integral.
  const Solution ff = run(scene("free-free"));
  CHECK(ff.events().empty());
  const State s = ff.state(0.2);
  const double mean = (0.2 * s.theta_rad(0) + 0.05 * s.theta_rad(1)) / 0.25;
  CHECK(mean == doctest::Approx((2.0 * 0.04 / 2 + 30.0 * 0.008 / 6) / 0.25).epsilon(1e-12));
}

TEST_CASE("coulomb-stick: the closed-form turns, the final stick, and a tight located BDF with the same events") {
  // J = 0.01 kg m^2, k = 1000 N m/rad, T_f = 1 N m from rest at 0.0105 rad (tests/test_friction.cpp):
  // stick -> slip- at 0, a merged slip -> slip turn every pi sqrt(J/k), and slip- -> stick at the fifth.
  const StabilityScene& s = scene("coulomb-stick");
  const Solution ex = run(s);
  REQUIRE(ex.events().size() == 6);
  const double half = std::acos(-1.0) * std::sqrt(0.01 / 1000.0);
  for (std::size_t i = 1; i < 6; ++i) CHECK(std::abs(ex.events()[i].t_s - static_cast<double>(i) * half) < 1e-12);
  CHECK(ex.events().back().to == kStick);
  CHECK(std::abs(ex.state(s.scene.t_end_s).theta_rad(0) + 0.0005) < 1e-12);
  BdfOptions b;
  b.rtol = 1e-10;
  b.events = BdfEvents::located;
  const BdfSolution bd = simulate_bdf(s.scene.model, s.scene.excitation, s.scene.initial_state(), s.scene.t_begin_s, s.scene.t_end_s, b);
  const EventComparison c = compare_events(ex.events(), bd.events());
  CHECK(c.same_sequence());
  CHECK(c.max_time_error_s < 1e-9);  // the bound of tests/test_friction_bdf.cpp
}

TEST_CASE("tiny clearance: the exact solver resolves delta = 1e-7 rad and stays O(delta) from the linear system") {
  const Solution tiny = run(scene("tiny-clearance"));
  const Solution lin = run(scene("no-clearance"));
  CHECK(tiny.events().size() >= 2);
  // At an event psi is within tol_t |psi_dot| (1e-13 s x < 1 rad/s) of the boundary, plus the rounding of
  // theta ~ 1e-2 rad through a basis of condition ~1e5 (~2e-13): 1e-12, i.e. 1e-5 of this clearance.
  for (const Event& e : tiny.events()) CHECK(std::abs(std::abs(tiny.twist(1, e.t_s)) - 0.5e-7) < 1e-12);
  double worst = 0.0;
  for (double t = 0.0; t <= 0.5; t += 1e-3) worst = std::max(worst, (tiny.state(t).theta_rad - lin.state(t).theta_rad).cwiseAbs().maxCoeff());
  CHECK(worst < 1e-6);
}

TEST_CASE("stiff and soft contact: a tight BDF with located events finds the same event sequence") {
  // The stiff-contact rattle (4401 contact changes in 0.3 s) amplifies any difference, so the comparison
  // covers its first 0.1 s (about 200 changes); the soft one is compared over the whole run.
  for (const auto& run_case : {std::pair<const char*, double>{"stiff-contact", 0.1}, {"soft-contact", 0.5}}) {
    // Plain variables, not a structured binding: clang 14 cannot capture one in CAPTURE's lambda.
    const char* const name = run_case.first;
    const double t_end = run_case.second;
    CAPTURE(name);
    StabilityScene s = scene(name);
    s.scene.t_end_s = t_end;
    const Solution ex = run(s);
    BdfOptions b;
    b.rtol = 1e-10;
    b.hmax_s = 1e-5;
    b.events = BdfEvents::located;
    const BdfSolution bd = simulate_bdf(s.scene.model, s.scene.excitation, s.scene.initial_state(), s.scene.t_begin_s, s.scene.t_end_s, b);
    const EventComparison c = compare_events(ex.events(), bd.events());
    CHECK(c.reference > 5);
    CHECK(c.same_sequence());
    CHECK(c.max_time_error_s < 1e-7);
  }
}
