// Real drivelines: gear ratios and general twists, multi-piece spring curves, the static state
// of any piecewise-linear model, and the driveline scene. Every expected value is independent of the code
// under test: closed forms, the same system reflected through its ratios by hand, the clearance element
// the curve must reproduce, a BDF integration, and the energy balance.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "clunk/clunk.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/model/state_space.hpp"
#include "helpers.hpp"

using namespace clunk;
using test::vec;

namespace {

Scene driveline_scene() { return load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml"); }

std::string error_of(const std::string& text) {
  try {
    (void)parse_scene(text, "d.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Element plain(const char* name, int a, int b, double k, double c, double delta = 0.0, double ratio = 1.0) {
  Element e = test::friction_element(name, a, b, k, c, 0.0);
  e.clearance_rad = delta;
  e.ratio = ratio;
  return e;
}

double max_event_time_error(const std::vector<Event>& a, const std::vector<Event>& b) {
  REQUIRE(a.size() == b.size());
  double err = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].element == b[i].element);
    CHECK(a[i].from == b[i].from);
    CHECK(a[i].to == b[i].to);
    err = std::max(err, std::abs(a[i].t_s - b[i].t_s));
  }
  return err;
}

}  // namespace

TEST_CASE("a geared pair: omega^2 = k (1/J1 + n^2/J2); grounded, the 2x2 closed form") {
  const double J1 = 0.2, J2 = 0.05, k = 7180.0, n = 3.7;
  const Model free({{"a", J1}, {"b", J2}}, {plain("mesh", 0, 1, k, 0.0, 0.0, n)});
  const ModalAnalysis m = analyse_modes(free, free.all_contact());
  REQUIRE(m.undamped.size() == 2);
  CHECK(m.undamped[0].omega_rad_s == 0.0);
  // The rigid mode turns the pair with the mesh: theta_b = theta_a / n.
  CHECK(m.undamped[0].shape(1) / m.undamped[0].shape(0) == doctest::Approx(1.0 / n).epsilon(1e-14));
  const double w2 = k * (1.0 / J1 + n * n / J2);
  CHECK(m.undamped[1].omega_rad_s == doctest::Approx(std::sqrt(w2)).epsilon(1e-12));

  // b held to ground by k2: K = [[k, -n k], [-n k, n^2 k + k2]]; det(K - w^2 J) = 0.
  const double k2 = 1400.0;
  const Model held({{"a", J1}, {"b", J2}}, {plain("mesh", 0, 1, k, 0.0, 0.0, n), plain("k2", 1, kGround, k2, 0.0)});
  const ModalAnalysis h = analyse_modes(held, held.all_contact());
  const double tr = k / J1 + (n * n * k + k2) / J2, det = k * k2 / (J1 * J2);
  const double lo = 0.5 * (tr - std::sqrt(tr * tr - 4.0 * det)), hi = 0.5 * (tr + std::sqrt(tr * tr - 4.0 * det));
  CHECK(h.undamped[0].omega_rad_s == doctest::Approx(std::sqrt(lo)).epsilon(1e-10));
  CHECK(h.undamped[1].omega_rad_s == doctest::Approx(std::sqrt(hi)).epsilon(1e-12));
  // Damped: the same pair with c on the mesh has lambda^2 J + lambda C + K singular at every eigenvalue.
  const Model damped({{"a", J1}, {"b", J2}}, {plain("mesh", 0, 1, k, 0.4, 0.0, n), plain("k2", 1, kGround, k2, 0.2)});
  const ModalAnalysis d = analyse_modes(damped, damped.all_contact());
  const Eigen::MatrixXd K = damped.stiffness(damped.all_contact()), C = damped.damping(damped.all_contact());
  CHECK(K(0, 1) == -n * k);
  CHECK(C(1, 1) == n * n * 0.4 + 0.2);
  for (const DampedMode& dm : d.damped) {
    const Eigen::MatrixXcd P = dm.lambda * dm.lambda * damped.J().asDiagonal().toDenseMatrix().cast<std::complex<double>>() +
                               dm.lambda * C.cast<std::complex<double>>() + K.cast<std::complex<double>>();
    CHECK(std::abs(P.determinant()) <= 1e-9 * std::abs(K.determinant()));
  }
}

TEST_CASE("free play in a geared chain equals the chain reflected through its ratio by hand") {
  // J1 --(ratio n, lash delta, k, c)-- J2 --k2-- ground, a tip-out on J1. Reflected onto the J1 side,
  // phi2 = n theta2: J2/n^2, k2/n^2, c2/n^2, and a plain element with the same k, c and delta.
  const double n = 3.7, J1 = 0.2, J2 = 0.9, k = 3.2e5, c = 0.3, delta = 0.002, k2 = 2.0e4, c2 = 4.0;
  const auto geared = std::make_shared<const Model>(std::vector<Inertia>{{"J1", J1}, {"J2", J2}},
                                                    std::vector<Element>{plain("mesh", 0, 1, k, c, delta, n), plain("k2", 1, kGround, k2, c2)});
  const auto reflected = std::make_shared<const Model>(
      std::vector<Inertia>{{"J1", J1}, {"J2", J2 / (n * n)}},
      std::vector<Element>{plain("mesh", 0, 1, k, c, delta), plain("k2", 1, kGround, k2 / (n * n), c2 / (n * n))});
  const Excitation ex = Excitation::ramp(0, 2, 80.0, -110.0, 0.01, 0.03);
  const InitialState sg = static_initial_state(*geared, ex, 0.0), sr = static_initial_state(*reflected, ex, 0.0);
  CHECK(sg.theta_rad(0) == doctest::Approx(sr.theta_rad(0)).epsilon(1e-13));
  CHECK(n * sg.theta_rad(1) == doctest::Approx(sr.theta_rad(1)).epsilon(1e-13));
  // Over the first 0.12 s (48 events): a rattle amplifies any rounding difference by about e every 15
  // impacts (the two runs start 1e-15 apart and part by 4e-10 s at 0.3 s, 160 events later).
  const Solution a = simulate(geared, ex, sg, test::span(0.12));
  const Solution b = simulate(reflected, ex, sr, test::span(0.12));
  REQUIRE(a.events().size() >= 40);
  CHECK(max_event_time_error(a.events(), b.events()) < 1e-12);
  for (double t : {0.02, 0.05, 0.1, 0.12}) {
    CHECK(a.state(t).theta_rad(0) == doctest::Approx(b.state(t).theta_rad(0)).epsilon(1e-10));
    CHECK(n * a.state(t).theta_rad(1) == doctest::Approx(b.state(t).theta_rad(1)).epsilon(1e-10));
  }
}

TEST_CASE("one inertia on a two-piece spring released from rest: the event times of the piecewise cosine") {
  // T = k1 psi below psi1, k1 psi1 + k2 (psi - psi1) above; no damping. From rest at psi0 > psi1 the stiff
  // piece swings about psi_e2 = psi1 - k1 psi1 / k2 and reaches psi1 at t1; the soft piece, about 0 with
  // amplitude A1 and phase phi (A1 cos phi = psi1, A1 sin phi = psi1_dot / w1), returns after 2 (pi + phi)/w1.
  const double J = 0.05, k1 = 500.0, k2 = 8000.0, psi1 = 0.1, psi0 = 0.25;
  Element el;
  el.name = "stage";
  el.a = 0;
  el.b = kGround;
  el.curve = SpringCurve{{psi1 - 1.0, psi1, psi1 + 1.0}, {k1 * (psi1 - 1.0), k1 * psi1, k1 * psi1 + k2}, {}};
  const auto m = std::make_shared<const Model>(std::vector<Inertia>{{"J", J}}, std::vector<Element>{el});
  const Excitation none({}, 1);
  const Solution sol = simulate(m, none, test::given({psi0}, {0.0}), test::span(0.5));
  const double w1 = std::sqrt(k1 / J), w2 = std::sqrt(k2 / J), pe = psi1 - k1 * psi1 / k2;
  const double t1 = std::acos((psi1 - pe) / (psi0 - pe)) / w2;
  const double v1 = -(psi0 - pe) * w2 * std::sin(w2 * t1);
  const double phi = std::atan2(v1 / w1, psi1);
  const double t2 = t1 + 2.0 * (std::numbers::pi + phi) / w1;
  REQUIRE(sol.events().size() >= 2);
  CHECK(sol.events()[0].from == 1);
  CHECK(sol.events()[0].to == 0);
  CHECK(sol.events()[0].t_s == doctest::Approx(t1).epsilon(1e-12));
  CHECK(std::abs(sol.events()[0].t_s - t1) < 1e-12);
  CHECK(std::abs(sol.events()[1].t_s - t2) < 1e-12);
  // Undamped: periodic, period 2 t1 + (t2 - t1), the energy exactly kept.
  const double period = 2.0 * t1 + (t2 - t1);
  REQUIRE(sol.events().size() >= 4);
  CHECK(std::abs(sol.events()[2].t_s - (t1 + period)) < 1e-11);
  const EnergyBalance b = energy_balance(sol);
  CHECK(std::abs(b.residual_J()) <= 1e-9 * b.potential_begin_J);
  CHECK(b.potential_begin_J == doctest::Approx(0.5 * k1 * psi1 * psi1 + k1 * psi1 * (psi0 - psi1) +
                                               0.5 * k2 * (psi0 - psi1) * (psi0 - psi1)).epsilon(1e-14));
}

TEST_CASE("a clearance written as a curve gives bit-identical events and states") {
  // delta = 2^-10: the points -delta/2 - 1 and delta/2 + 1 and their differences are exact, so the curve's
  // end slopes are exactly k and every piece is the clearance element's own.
  std::string text(paper_scene_text());
  const auto replace = [&](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  };
  replace("clearance = 0.001", "clearance = 0.0009765625");
  const Scene clearance = parse_scene(text, "c.toml");
  replace("k = 323000.0\nc = 0.1\nclearance = 0.0009765625",
          "curve = { twist = [-1.00048828125, -0.00048828125, 0.00048828125, 1.00048828125], "
          "torque = [-323000.0, 0.0, 0.0, 323000.0] }\nc = 0.1");
  const Scene curve = parse_scene(text, "c.toml");
  REQUIRE(curve.model->element(1).curve);
  REQUIRE(curve.model->pieces(1)[2].slope_N_m_per_rad == 323000.0);
  const Solution a = test::run_scene(clearance), b = test::run_scene(curve);
  REQUIRE(a.events().size() > 40);
  REQUIRE(a.events().size() == b.events().size());
  for (std::size_t i = 0; i < a.events().size(); ++i) {
    CHECK(a.events()[i].t_s == b.events()[i].t_s);
    CHECK(a.events()[i].to == b.events()[i].to);
  }
  for (double t : {0.05, 0.2, 0.5}) {
    CHECK(a.state(t).theta_rad == b.state(t).theta_rad);
    CHECK(a.state(t).omega_rad_s == b.state(t).omega_rad_s);
  }
  CHECK(energy_balance(a).residual_J() == energy_balance(b).residual_J());
}

TEST_CASE("the driveline scene: ratios, a differential, a hard-stop curve; energy balance and the BDF agree") {
  const Scene sc = driveline_scene();
  const Model& m = *sc.model;
  CHECK_FALSE(m.plain());
  CHECK(m.nonlinear_elements().size() == 4);  // damper curve, gearbox, final drive, diff
  // The static start is the equilibrium of its pieces: residual torque at rounding, the damper on its drive
  // stage (150 N m: 15 + 1000 (psi - 0.05) -> psi = 0.185), every lash loaded on its + side.
  const InitialState x0 = sc.initial_state();
  REQUIRE(x0.config);
  const Configuration& c0 = *x0.config;
  const Eigen::VectorXd r = m.stiffness(c0) * x0.theta_rad - m.offsets(c0) - sc.excitation.torque(0.0);
  // (at the rounding of K theta itself: stiff meshes at angles of 17 rad)
  const double kt = (m.stiffness(c0).cwiseAbs() * x0.theta_rad.cwiseAbs()).maxCoeff();
  CHECK(r.cwiseAbs().maxCoeff() <= 64.0 * std::numeric_limits<double>::epsilon() * kt);
  const int damper = *m.find_element("damper");
  CHECK(m.twist(damper, x0.theta_rad) == doctest::Approx(0.185).epsilon(1e-12));
  CHECK(c0.state[static_cast<std::size_t>(damper)] == 1);
  for (const char* e : {"gearbox", "final_drive", "diff"}) CHECK(c0.state[static_cast<std::size_t>(*m.find_element(e))] == 1);
  // The wheel torques: 150 N m through 3.5 and 3.9, split equally by the open differential.
  const double wheel = 0.5 * 150.0 * 3.5 * 3.9;
  CHECK(m.element_torque(*m.find_element("halfshaft_L"), 1, x0.theta_rad, x0.omega_rad_s) == doctest::Approx(wheel).epsilon(1e-12));
  CHECK(m.element_torque(*m.find_element("halfshaft_R"), 1, x0.theta_rad, x0.omega_rad_s) == doctest::Approx(wheel).epsilon(1e-12));

  const Solution sol = simulate(sc);
  REQUIRE(sol.events().size() > 10);
  const EnergyBalance b = energy_balance(sol);
  const double scale = std::max({std::abs(b.work_in_J), b.dissipated_J, b.potential_begin_J});
  CHECK(std::abs(b.residual_J()) <= 1e-9 * scale);

  BdfOptions o;
  o.rtol = 1e-11;
  o.atol = 1e-13;
  o.hmax_s = 1e-4;
  o.events = BdfEvents::located;
  const BdfSolution bdf = simulate_bdf(sc.model, sc.excitation, x0, sc.t_begin_s, sc.t_end_s, o);
  const TrajectoryComparison cmp = compare_trajectories(sol, bdf, 2000.0);
  CHECK(cmp.events.same_sequence());
  CHECK(cmp.events.max_time_error_s < 1e-6);
  CHECK(cmp.max_theta_error_rad < 1e-6);
}

TEST_CASE("an open differential: K is k g g^T, and with free wheels the free spin is a rigid mode") {
  // Carrier c, side gears L and R: psi = theta_c - (theta_L + theta_R)/2. Without anything holding the
  // wheels, the null space is the whole turning together and L against R with the carrier still.
  const double k = 9e5;
  Element diff;
  diff.name = "diff";
  diff.k_N_m_per_rad = k;
  diff.twist = {{0, 1.0}, {1, -0.5}, {2, -0.5}};
  const Model m({{"c", 0.08}, {"L", 0.004}, {"R", 0.004}}, {diff});
  const Eigen::MatrixXd K = m.stiffness(m.all_contact());
  const Eigen::Vector3d g(1.0, -0.5, -0.5);
  CHECK((K - k * g * g.transpose()).cwiseAbs().maxCoeff() == 0.0);
  const Eigen::MatrixXd R = floating_groups(m, m.all_contact(), false);
  REQUIRE(R.cols() == 2);
  CHECK((g.transpose() * R).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((R.transpose() * R - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() < 1e-15);
  const ModalAnalysis ma = analyse_modes(m, m.all_contact());
  CHECK(ma.undamped[0].omega_rad_s == 0.0);
  CHECK(ma.undamped[1].omega_rad_s == 0.0);
  // The one elastic mode: omega^2 = k g^T J^-1 g.
  CHECK(ma.undamped[2].omega_rad_s == doctest::Approx(std::sqrt(k * (1.0 / 0.08 + 0.25 / 0.004 + 0.25 / 0.004))).epsilon(1e-12));
  // The free spin survives a simulation: L against R at 1 rad/s stays exact, the carrier never moves.
  const auto mp = std::make_shared<const Model>(m);
  const Solution sol = simulate(mp, Excitation({}, 3), test::given({0.0, 0.0, 0.0}, {0.0, 1.0, -1.0}), test::span(1.0));
  CHECK(sol.state(1.0).theta_rad(1) == doctest::Approx(1.0).epsilon(1e-13));
  CHECK(std::abs(sol.state(1.0).theta_rad(0)) < 1e-13);
}

TEST_CASE("the general static search reproduces eq 9-10 on the paper scenes") {
  for (const Scene& sc : {paper_scene(), two_clearances_scene()}) {
    const InitialState rule = sc.initial_state();
    const InitialState general = static_equilibrium(*sc.model, sc.excitation.torque(sc.t_begin_s));
    REQUIRE(general.config);
    CHECK(*general.config == *rule.config);
    CHECK((general.theta_rad - rule.theta_rad).cwiseAbs().maxCoeff() <= 1e-13 * rule.theta_rad.cwiseAbs().maxCoeff());
  }
}

TEST_CASE("a two-stage clutch damper (linear spring in parallel with a lash spring) has a static start") {
  // Today's rule refused it (the lash spring is no bridge). Under T the pair is in its second stage when
  // T > k1 delta/2: psi = (T + k2 delta/2) / (k1 + k2).
  const double k1 = 300.0, k2 = 1200.0, delta = 0.1, T = 90.0;
  const std::string text = R"(
[[inertia]]
name = "engine"
J = 0.25
[[inertia]]
name = "hub"
J = 0.01
[[element]]
name = "damper1"
from = "engine"
to = "hub"
k = 300.0
[[element]]
name = "damper2"
from = "engine"
to = "hub"
k = 1200.0
clearance = 0.1
[[element]]
name = "shaft"
from = "hub"
to = "ground"
k = 5000.0
[excitation]
type = "ramp"
inertia = "engine"
Tm = 90.0
dTm = -90.0
ta = 0.01
tb = 0.02
)";
  const Scene sc = parse_scene(text, "two-stage.toml");
  const InitialState x0 = sc.initial_state();
  const double psi = (T + k2 * delta / 2.0) / (k1 + k2);
  CHECK(sc.model->twist(0, x0.theta_rad) == doctest::Approx(psi).epsilon(1e-13));
  CHECK(x0.theta_rad(1) == doctest::Approx(T / 5000.0).epsilon(1e-13));
  CHECK((*x0.config).state[1] == 1);
  // The same under a small load stays in the first stage: psi = T / k1 < delta / 2.
  const Scene small = with_parameters(sc, {{"excitation.0.Tm", 6.0}});
  CHECK(small.model->twist(0, small.initial_state().theta_rad) == doctest::Approx(6.0 / k1).epsilon(1e-13));
  CHECK((*small.initial_state().config).state[1] == 0);
}

TEST_CASE("a static start that is not unique, or does not exist, is refused with the group named") {
  // Gear ratio (so the general search runs) and a lash with no load: J1 floats in the gap.
  const std::string base = R"(
[[inertia]]
name = "J1"
J = 0.2
[[inertia]]
name = "J2"
J = 0.05
[[element]]
name = "mesh"
from = "J1"
to = "J2"
ratio = 2.0
k = 1e5
clearance = 0.01
[[element]]
name = "k2"
from = "J2"
to = "ground"
k = 1000.0
[excitation]
type = "ramp"
inertia = "J1"
Tm = 0.0
dTm = 10.0
ta = 0.01
tb = 0.02
)";
  CHECK(error_of(base) ==
        "d.toml: initial.type: the static state is not unique: inertias {J1} float in the free piece of mesh (state 0) with no "
        "load to place them; give initial.type = \"given\"");
  std::string loaded = base;
  loaded.replace(loaded.find("Tm = 0.0"), 8, "Tm = 5.0");
  CHECK(error_of(loaded).empty());
  // Under a load the gap closes and the static state is exact: psi = delta/2 + T/k (on the J1 side).
  const Scene sc = parse_scene(loaded, "d.toml");
  CHECK(sc.model->twist(0, sc.initial_state().theta_rad) == doctest::Approx(0.005 + 5.0 / 1e5).epsilon(1e-13));
}

TEST_CASE("bad driveline input: one line naming the file and the field") {
  const std::string head = "[[inertia]]\nname = \"A\"\nJ = 1.0\n[[inertia]]\nname = \"B\"\nJ = 1.0\n[[element]]\nname = \"e\"\n";
  CHECK(error_of(head + "from = \"A\"\nto = \"B\"\ncurve = { twist = [0.0, 0.0], torque = [0.0, 1.0] }\n") ==
        "d.toml: element.e.curve.twist[2]: points must be strictly increasing, got 0 after 0");
  CHECK(error_of(head + "from = \"A\"\nto = \"B\"\ncurve = { twist = [0.1], torque = [1.0] }\n") ==
        "d.toml: element.e.curve.twist: needs at least two points (one piece)");
  CHECK(error_of(head + "from = \"A\"\nto = \"B\"\ncurve = { twist = [0.0, 0.1], torque = [0.0] }\n") ==
        "d.toml: element.e.curve.torque: must have as many entries as curve.twist (2)");
  CHECK(error_of(head + "from = \"A\"\nto = \"B\"\ncurve = { twist = [0.0, 0.1], torque = [1.0, 0.0] }\n") ==
        "d.toml: element.e.curve.torque[2]: must be non-decreasing (a spring has no negative stiffness), got 0 after 1");
  CHECK(error_of(head + "from = \"A\"\nto = \"B\"\nk = 1.0\ncurve = { twist = [0.0, 0.1], torque = [0.0, 1.0] }\n") ==
        "d.toml: element[1].k: an element has k (and clearance) or a curve, not both");
  CHECK(error_of(head + "twist = [{ inertia = \"C\", gain = 1.0 }]\nk = 1.0\n") == "d.toml: element[1].twist[1].inertia: names no inertia: 'C'");
  CHECK(error_of(head + "twist = [{ inertia = \"A\", gain = 0.0 }, { inertia = \"B\", gain = 0.0 }]\nk = 1.0\n") ==
        "d.toml: element.e.twist: every gain is zero: the element twists with nothing");
  CHECK(error_of(head + "twist = [{ inertia = \"A\", gain = 1.0 }]\nfrom = \"A\"\nk = 1.0\n") ==
        "d.toml: element[1].from: an element has from/to (and ratio) or a twist list, not both");
  CHECK(error_of(head + "from = \"A\"\nto = \"B\"\nratio = 0.0\nk = 1.0\n") == "d.toml: element.e.ratio: must be finite and non-zero, got 0");
  CHECK(error_of(head + "from = \"A\"\nto = \"ground\"\nratio = 2.0\nk = 1.0\n") ==
        "d.toml: element.e.ratio: needs an inertia on the 'to' side (a grounded element has no ratio)");
}

TEST_CASE("parameter paths reach ratios, twist gains and curve points") {
  const Scene sc = driveline_scene();
  CHECK(get_parameter(sc, "element.gearbox.ratio") == 3.5);
  CHECK(get_parameter(sc, "element.diff.twist.side_L") == -0.5);
  CHECK(get_parameter(sc, "element.damper.curve.torque.4") == 215.0);
  const Scene lower = with_parameters(sc, {{"element.gearbox.ratio", 2.1}});
  CHECK(lower.model->element(1).ratio == 2.1);
  // The scene rebuilt from its own table (what --set does) is the same model.
  const Scene again = with_parameters(sc, {{"element.gearbox.ratio", 3.5}});
  CHECK(again.model->n_elements() == sc.model->n_elements());
  for (int e = 0; e < sc.model->n_elements(); ++e) {
    CHECK(again.model->twist_row(e) == sc.model->twist_row(e));
    CHECK(again.model->breakpoints(e) == sc.model->breakpoints(e));
  }
}

TEST_CASE("the decompositions' cache is bounded: a full cache evicts, one decomposition beyond the bound stops the run") {
  const Scene sc = two_clearances_scene();
  const Solution full = simulate(sc);
  const std::size_t each = SpectralPropagator::memory_bytes(*sc.model);
  REQUIRE(full.summary().configurations >= 4);
  CHECK(full.summary().decomposition_bytes == full.summary().configurations * each);
  CHECK(full.summary().cache_evictions == 0);
  // Room for three: the run goes on, evicting, with the same events.
  SimulationOverrides ov;
  ov.max_decomposition_bytes = 3 * each;
  const Solution small = simulate(sc, ov);
  CHECK(small.events().size() == full.events().size());
  CHECK(small.summary().peak_decomposition_bytes <= 3 * each);
  CHECK(small.summary().cache_evictions > 0);
  // Room for none: the first configuration is refused, naming the model size.
  ov.max_decomposition_bytes = each - 1;
  try {
    (void)simulate(sc, ov);
    FAIL("expected the bound to stop the run");
  } catch (const NumericalError& e) {
    CHECK(std::string(e.what()).find("decomposition memory cap: one decomposition of a 5-inertia model") != std::string::npos);
  }
  ov.max_decomposition_bytes = 0;
  CHECK_THROWS_AS(simulate(sc, ov), InputError);
}

TEST_CASE("the open-question studies on geared and curved models") {
  // Zero crossings of a geared pair's linear reference are those of the pair reflected by hand, with the
  // same phase: the twist row carries the ratio.
  const double n = 3.7, J1 = 0.2, J2 = 0.9, k = 3.2e5, c = 0.3, k2 = 2.0e4, c2 = 4.0;
  const auto scene_of = [](std::shared_ptr<const Model> m) {
    Scene sc;
    sc.model = std::move(m);
    sc.ramp = RampParameters{0, 80.0, -110.0, 0.01, 0.03};
    sc.excitation = Excitation::ramp(0, 2, 80.0, -110.0, 0.01, 0.03);
    sc.t_end_s = 0.3;
    return sc;
  };
  const Scene geared = scene_of(std::make_shared<const Model>(
      std::vector<Inertia>{{"J1", J1}, {"J2", J2}},
      std::vector<Element>{plain("mesh", 0, 1, k, c, 0.002, n), plain("k2", 1, kGround, k2, c2)}));
  const Scene reflected = scene_of(std::make_shared<const Model>(
      std::vector<Inertia>{{"J1", J1}, {"J2", J2 / (n * n)}},
      std::vector<Element>{plain("mesh", 0, 1, k, c, 0.002), plain("k2", 1, kGround, k2 / (n * n), c2 / (n * n))}));
  const Solution lg = simulate(linear_reference_scene(geared)), lr = simulate(linear_reference_scene(reflected));
  const std::vector<ZeroCrossing> zg = zero_crossings(lg, 0, 1, 0.0), zr = zero_crossings(lr, 0, 1, 0.0);
  REQUIRE(zg.size() >= 2);
  REQUIRE(zg.size() == zr.size());
  for (std::size_t i = 0; i < zg.size(); ++i) {
    CHECK(std::abs(zg[i].t_s - zr[i].t_s) < 1e-12);
    CHECK(zg[i].phase_deg == doctest::Approx(zr[i].phase_deg).epsilon(1e-9));
    CHECK(zg[i].amplitude_rad == doctest::Approx(zr[i].amplitude_rad).epsilon(1e-9));
  }
  // A curve keeps pieces with the clearances closed: no linear reference, said so; clearance placements
  // skip it.
  const Scene dl = driveline_scene();
  CHECK_THROWS_WITH_AS(linear_reference_scene(dl), doctest::Contains("element.damper.curve: the linear reference needs every other element linear"),
                       InputError);
  for (const std::vector<int>& p : clearance_placements(*dl.model, true))
    for (int e : p) CHECK_FALSE(dl.model->element(e).curve);
  CHECK(clearance_placements(*dl.model, false).size() == static_cast<std::size_t>(dl.model->n_elements() - 1));
}

TEST_CASE("a load beyond what a saturating curve can hold has no static state, and the message says which group") {
  // The curve's end pieces are flat at +-10 N m: under 50 N m nothing holds the engine side, the potential
  // falls without bound along the free direction, and the search says so instead of returning numbers.
  const std::string text = R"(
[[inertia]]
name = "engine"
J = 0.25
[[inertia]]
name = "hub"
J = 0.01
[[element]]
name = "slip"
from = "engine"
to = "hub"
ratio = 2.0
curve = { twist = [-0.2, -0.1, 0.1, 0.2], torque = [-10.0, -10.0, 10.0, 10.0] }
[[element]]
name = "shaft"
from = "hub"
to = "ground"
k = 5000.0
[excitation]
type = "ramp"
inertia = "engine"
Tm = 50.0
dTm = -50.0
ta = 0.01
tb = 0.02
)";
  CHECK(error_of(text) ==
        "d.toml: initial.type: no static equilibrium: inertias {engine} float in the free piece of slip (state 1) and a "
        "net torque drives them without bound; give initial.type = \"given\"");
  // Under 8 N m the middle piece (100 N m/rad) holds it: psi = 8/100 on the engine side.
  std::string held = text;
  held.replace(held.find("Tm = 50.0"), 9, "Tm = 8.0");
  const Scene sc = parse_scene(held, "d.toml");
  CHECK(sc.model->twist(0, sc.initial_state().theta_rad) == doctest::Approx(0.08).epsilon(1e-13));
}
