// The BDF cross-check against the exact solver (the reference), and the paper's convergence study.
#include <doctest/doctest.h>

#include <cmath>

#include "clunk/errors.hpp"
#include "clunk/solution/compare.hpp"
#include "clunk/solver/bdf.hpp"
#include "clunk/studies/convergence.hpp"
#include "helpers.hpp"

using namespace clunk;

namespace {
Solution exact_paper() {
  const Scene sc = paper_scene();
  SimulationOptions o;
  o.t_end_s = 0.5;
  return simulate(sc.model, sc.excitation, sc.initial_state(), o);
}
}  // namespace

TEST_CASE("BDF at a tight tolerance reproduces the exact solver (both event modes)") {
  const Scene sc = paper_scene();
  const Solution ex = exact_paper();
  for (BdfEvents mode : {BdfEvents::step_over, BdfEvents::located}) {
    CAPTURE(static_cast<int>(mode));
    BdfOptions b;
    b.rtol = 1e-9;
    b.events = mode;
    const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), 0.0, 0.5, b);
    const EventComparison c = compare_events(ex.events(), bd.events());
    CHECK(c.same_sequence());
    CHECK(c.max_time_error_s < 5e-8);
    double dtheta = 0.0;
    for (double t = 0.0; t <= 0.5; t += 1e-3)
      dtheta = std::max(dtheta, (ex.state(t).theta_rad - bd.state(t).theta_rad).cwiseAbs().maxCoeff());
    CHECK(dtheta < 5e-9);
  }
}

TEST_CASE("BDF with located events converges to the exact solution as the tolerance tightens") {
  const Scene sc = paper_scene();
  const Solution ex = exact_paper();
  std::vector<double> err;
  for (double rtol : {1e-5, 1e-7, 1e-9}) {
    BdfOptions b;
    b.rtol = rtol;
    b.events = BdfEvents::located;
    const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), 0.0, 0.2, b);
    double e = 0.0;
    for (double t = 0.0; t <= 0.2; t += 1e-3) e = std::max(e, (ex.state(t).theta_rad - bd.state(t).theta_rad).cwiseAbs().maxCoeff());
    err.push_back(e);
  }
  CHECK(err[1] < 0.2 * err[0]);
  CHECK(err[2] < 0.2 * err[1]);
}

TEST_CASE("BDF on the one-DOF clearance oscillator: crossing times approach the closed form") {
  const double J = 0.01, k = 4.0e4, delta = 2e-3, v = 0.7;
  const auto m = test::oscillator(J, k, 0.0, delta);
  BdfOptions b;
  b.rtol = 1e-10;
  b.events = BdfEvents::located;
  b.hmax_s = 1e-4;
  const BdfSolution bd = simulate_bdf(m, Excitation({}, 1), test::given({0.0}, {v}), 0.0, 0.01, b);
  REQUIRE(bd.events().size() >= 2);
  CHECK(std::abs(bd.events()[0].t_s - 0.5 * delta / v) < 1e-9);
  CHECK(std::abs(bd.events()[1].t_s - (0.5 * delta / v + std::acos(-1.0) / std::sqrt(k / J))) < 1e-7);
}

TEST_CASE("bad BDF options are refused") {
  const Scene sc = paper_scene();
  BdfOptions b;
  b.rtol = 0.0;
  CHECK_THROWS_WITH_AS(simulate_bdf(sc.model, sc.excitation, sc.initial_state(), 0.0, 0.1, b),
                       "options: bdf: rtol = 0. Violated constraint: 0 < rtol < 1", InputError);
  b.rtol = 1e-3;
  b.hmax_s = -1.0;
  CHECK_THROWS_AS(simulate_bdf(sc.model, sc.excitation, sc.initial_state(), 0.0, 0.1, b), InputError);
}

TEST_CASE("convergence study at M(5,9): the paper's Tables 1-2 lie within 1.3 % of the exact peak") {
  const ConvergenceResult r = run_convergence(paper_scene());
  // The Fig. 5c-d window of the paper holds the exact peak: {0.069715 < t < 0.069805}.
  CHECK(r.exact_peak_time_s > 0.069715);
  CHECK(r.exact_peak_time_s < 0.069805);
  for (double v : kPaperTable1) CHECK(std::abs(v / r.exact_peak_rad_s2 - 1.0) < 0.003);
  for (double v : kPaperTable2) CHECK(std::abs(v / r.exact_peak_rad_s2 - 1.0) < 0.013);
  // The BDF converges to the exact value only as hmax goes to 0 (Study II), to 0.01 % at 1.25e-6 s.
  CHECK(std::abs(r.study2.rows.back().true_error_percent) < 0.01);
  CHECK(std::abs(r.study2.rows.front().true_error_percent) > 1.0);
}

TEST_CASE("the BDF's stored steps are capped by max_stored_bytes") {
  const Scene sc = paper_scene();
  BdfOptions b;
  CHECK(b.max_stored_bytes == std::size_t{1} << 30);
  CHECK(BdfOptions::bytes_per_step(5) == sizeof(double) + 2 * (sizeof(Eigen::VectorXd) + 10 * sizeof(double) + 16));
  b.max_stored_bytes = 1000 * BdfOptions::bytes_per_step(5);
  CHECK(b.step_cap(5) == 1000);
  // 0.1 s at hmax 4e-5 needs at least 2500 steps.
  CHECK_THROWS_WITH_AS(simulate_bdf(sc.model, sc.excitation, sc.initial_state(), 0.0, 0.1, b),
                       doctest::Contains("BDF stored steps would exceed max_stored_bytes"), NumericalError);
  b.max_stored_bytes = 10;
  std::string err;
  CHECK(!b.IsValid(&err));
  CHECK(err.find("max_stored_bytes = 10") == 0);
}
