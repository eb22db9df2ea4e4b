// The paper's scene (Section 3.3): static twist, events c-d-e, the rattle of Fig. 3, energy balance, and
// the delta -> 0 limit.
#include <doctest/doctest.h>

#include <cmath>

#include "clunk/solver/simulate.hpp"
#include "helpers.hpp"

using namespace clunk;

TEST_CASE("static initial twist (eq 9-10) is an equilibrium in contact") {
  const Scene sc = paper_scene();
  const Model& m = *sc.model;
  const InitialState init = sc.initial_state();
  REQUIRE(init.config);
  CHECK(init.config->state[1] == 1);
  // psi23 = Tm/k23 + delta/2; every shaft carries Tm (a chain with the torque at J1).
  CHECK(m.twist(1, init.theta_rad) == doctest::Approx(80.0 / 323000.0 + 0.0005).epsilon(1e-12));
  CHECK(m.twist(0, init.theta_rad) == doctest::Approx(80.0 / 7180.0).epsilon(1e-12));
  CHECK(init.theta_rad(4) == doctest::Approx(80.0 / 1400.0).epsilon(1e-12));
  // J theta'' = T - K theta + f = 0
  const Eigen::VectorXd r = sc.excitation.torque(0.0) + m.offsets(*init.config) - m.stiffness(*init.config) * init.theta_rad;
  CHECK(r.cwiseAbs().maxCoeff() < 1e-9);
  // Stationary until the ramp starts at ta = 0.025 s.
  const Solution sol = test::run_scene(sc);
  CHECK((sol.state(0.02).theta_rad - init.theta_rad).cwiseAbs().maxCoeff() < 1e-13);
}

TEST_CASE("sample simulation M3,5: points c, d, e of Section 3.3 and the rattle of Fig. 3") {
  const Scene sc = paper_scene();
  const Solution sol = test::run_scene(sc);
  const auto& ev = sol.events();
  REQUIRE(ev.size() >= 4);
  // c: first entry into the gap from the positive side, near the end of the ramp (tb = 0.075 s).
  CHECK(ev[0].from == 1);
  CHECK(ev[0].to == 0);
  CHECK(ev[0].t_s == doctest::Approx(0.075).epsilon(0.002));
  // d: primary impact on the negative side near 0.079 s (the whole clearance crossed).
  CHECK(ev[1].from == 0);
  CHECK(ev[1].to == -1);
  CHECK(ev[1].t_s == doctest::Approx(0.079).epsilon(0.005));
  // e: rebound into the gap and a secondary impact on the same side near 0.083 s.
  CHECK(ev[2].to == 0);
  CHECK(ev[3].to == -1);
  CHECK(ev[3].t_s == doctest::Approx(0.083).epsilon(0.005));
  // Fig. 3: repeated double-sided impacts after the ramp (T_e = 0 for t >= tb): contacts alternate sides.
  int side_changes = 0;
  std::int8_t last = -1;
  for (const Event& e : ev)
    if (e.to != 0 && e.t_s > 0.075) {
      if (e.to != last) ++side_changes;
      last = e.to;
    }
  CHECK(side_changes >= 6);
  // ... and the gap width is respected at every event.
  for (const Event& e : ev) CHECK(std::abs(std::abs(sol.twist(1, e.t_s)) - 0.0005) < 1e-12);
}

TEST_CASE("energy balance over a run with many impacts: work in = kinetic + potential + dissipated") {
  const Scene sc = paper_scene();
  const Solution sol = test::run_scene(sc);
  REQUIRE(sol.events().size() > 40);
  const EnergyBalance b = energy_balance(sol);
  const double scale = std::max({std::abs(b.work_in_J), b.dissipated_J, b.potential_begin_J});
  CAPTURE(b.work_in_J);
  CAPTURE(b.dissipated_J);
  CHECK(b.dissipated_J > 0.0);
  CHECK(std::abs(b.residual_J()) <= 1e-9 * scale);
}

TEST_CASE("delta -> 0 reproduces the linear system, with an error linear in delta") {
  const Scene lin = test::paper_with_delta23(0.0);
  const Solution ref = test::run_scene(lin);
  CHECK(ref.events().empty());
  std::vector<double> ratio;
  for (double delta : {1e-5, 1e-6, 1e-7, 1e-8}) {
    const Scene sc = test::paper_with_delta23(delta);
    const Solution sol = test::run_scene(sc);
    CHECK(!sol.events().empty());
    double worst = 0.0;
    for (double t = 0.0; t <= 0.5; t += 1e-3)
      worst = std::max(worst, (sol.state(t).theta_rad - ref.state(t).theta_rad).cwiseAbs().maxCoeff());
    ratio.push_back(worst / delta);
  }
  // First-order convergence: max |theta - theta_linear| / delta tends to a constant.
  for (std::size_t i = 1; i < ratio.size(); ++i) {
    CAPTURE(i);
    CHECK(ratio[i] == doctest::Approx(ratio.back()).epsilon(0.05));
  }
}
