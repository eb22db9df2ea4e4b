// Modal analysis against the paper's frequencies and hand-derived closed forms.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "clunk/model/modal.hpp"
#include "clunk/scene/scene.hpp"
#include "helpers.hpp"

using namespace clunk;

TEST_CASE("paper model, all in contact: undamped frequencies of Section 2.3") {
  const Scene sc = paper_scene();
  const ModalAnalysis m = analyse_modes(*sc.model, sc.model->all_contact());
  REQUIRE(m.undamped.size() == 5);
  // The paper tuned to 10, 50, 250, 1000 and 1250 Hz; Fig. 2's printed parameters give these values
  // (independently computed to the digits shown).
  const double ref[] = {10.016, 50.059, 250.17, 1000.53, 1249.50};
  const double tol[] = {5e-4, 5e-4, 5e-3, 5e-3, 5e-3};
  for (int r = 0; r < 5; ++r) CHECK(std::abs(m.undamped[static_cast<std::size_t>(r)].f_Hz - ref[r]) < tol[r]);
}

TEST_CASE("paper model: damping ratios that the printed damping coefficients give") {
  const Scene sc = paper_scene();
  const ModalAnalysis m = analyse_modes(*sc.model, sc.model->all_contact());
  REQUIRE(m.damped.size() == 5);
  const double ref[] = {6.06, 3.05, 2.00, 2.20, 2.65};  // percent, to the digits shown
  for (int r = 0; r < 5; ++r) {
    CHECK(m.damped[static_cast<std::size_t>(r)].oscillatory);
    CHECK(std::abs(100.0 * m.damped[static_cast<std::size_t>(r)].zeta - ref[r]) < 0.006);
  }
}

TEST_CASE("paper model with k23 open: a rigid-body mode and the four-DOF remainder") {
  const Scene sc = paper_scene();
  Configuration open = sc.model->all_contact();
  open.state[1] = 0;
  const ModalAnalysis m = analyse_modes(*sc.model, open);
  CHECK(m.undamped[0].f_Hz == 0.0);
  // J1-J2 alone (free-free): omega^2 = k12 (1/J1 + 1/J2).
  const double w12 = std::sqrt(7180.0 * (1.0 / 0.2 + 1.0 / 0.05));
  bool found = false;
  for (const UndampedMode& u : m.undamped) found = found || std::abs(u.omega_rad_s - w12) < 1e-9 * w12;
  CHECK(found);
}

TEST_CASE("two-DOF chain: frequencies against the closed form of det(K - w^2 J) = 0") {
  const double J1 = 0.3, J2 = 0.07, k1 = 2500.0, k12 = 9100.0;
  const Model m({{"a", J1}, {"b", J2}}, {{"k1", 0, kGround, k1, 0.0, 0.0}, {"k12", 0, 1, k12, 0.0, 0.0}});
  // J1 J2 w^4 - (J1 k12 + J2 (k1 + k12)) w^2 + k1 k12 = 0
  const double a = J1 * J2, b = -(J1 * k12 + J2 * (k1 + k12)), c = k1 * k12;
  const double disc = std::sqrt(b * b - 4 * a * c);
  const double w1 = std::sqrt((-b - disc) / (2 * a)), w2 = std::sqrt((-b + disc) / (2 * a));
  const ModalAnalysis r = analyse_modes(m, m.all_contact());
  CHECK(r.undamped[0].omega_rad_s == doctest::Approx(w1).epsilon(1e-12));
  CHECK(r.undamped[1].omega_rad_s == doctest::Approx(w2).epsilon(1e-12));
  // Mode shape ratio phi_b/phi_a = (k1 + k12 - w^2 J1)/k12.
  const double ratio = (k1 + k12 - w1 * w1 * J1) / k12;
  CHECK(r.undamped[0].shape(1) / r.undamped[0].shape(0) == doctest::Approx(ratio).epsilon(1e-10));
}

TEST_CASE("one-DOF damped oscillator: lambda = -zeta w +- i w sqrt(1 - zeta^2)") {
  const double J = 0.02, k = 800.0, c = 0.3;
  const auto m = test::oscillator(J, k, c, 0.0);
  const ModalAnalysis r = analyse_modes(*m, m->all_contact());
  const double w = std::sqrt(k / J), zeta = c / (2 * std::sqrt(k * J));
  REQUIRE(r.damped.size() == 1);
  CHECK(r.damped[0].f_n_Hz == doctest::Approx(w / (2 * std::numbers::pi)).epsilon(1e-12));
  CHECK(r.damped[0].zeta == doctest::Approx(zeta).epsilon(1e-12));
  CHECK(r.damped[0].f_d_Hz == doctest::Approx(w * std::sqrt(1 - zeta * zeta) / (2 * std::numbers::pi)).epsilon(1e-12));
}
