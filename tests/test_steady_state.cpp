// Start states of free (ungrounded) models: the steady state under constant torques, against closed forms
// and hand statics, and the modes of a free model.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "clunk/errors.hpp"
#include "clunk/model/initial_state.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/scene/scene_writer.hpp"
#include "clunk/solver/simulate.hpp"
#include "helpers.hpp"

using namespace clunk;
using test::friction_element;
using test::span;
using test::vec;

namespace {

// Two inertias joined by one spring k, nothing to ground; the torque T on J1.
std::string free_pair_text(const std::string& initial) {
  return R"(
[[inertia]]
name = "J1"
J = 2.0
[[inertia]]
name = "J2"
J = 3.0
[[element]]
name = "k12"
from = "J1"
to = "J2"
k = 600.0
c = 4.0
[excitation]
type = "ramp"
inertia = "J1"
Tm = 10.0
dTm = 0.0
ta = 0.1
tb = 0.2
[initial]
)" + initial + R"(
[time]
t_end = 0.5
)";
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// doc/scenes/driveline.toml without its road spring: the free car.
Scene free_car(const std::string& initial) {
  std::string text = read_text(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml");
  const std::size_t road = text.find("[[element]]\nname = \"road\"");
  const std::size_t excitation = text.find("[excitation]");
  REQUIRE(road != std::string::npos);
  REQUIRE(excitation != std::string::npos);
  text.erase(road, excitation - road);
  const std::size_t init = text.find("[initial]\ntype = \"static\"");
  REQUIRE(init != std::string::npos);
  text.replace(init, std::string("[initial]\ntype = \"static\"").size(), "[initial]\n" + initial);
  return parse_scene(text, "free car");
}

}  // namespace

TEST_CASE("steady state of a free pair under a constant torque: twist T J2 / ((J1 + J2) k), acceleration T / (J1 + J2)") {
  const Scene sc = parse_scene(free_pair_text("type = \"steady\""), "pair");
  const InitialState x0 = sc.initial_state();
  // J2 alone is accelerated by the spring: k psi = J2 a with a = T / (J1 + J2).
  const double T = 10.0, J1 = 2.0, J2 = 3.0, k = 600.0;
  CHECK(x0.theta_rad(0) - x0.theta_rad(1) == doctest::Approx(T * J2 / ((J1 + J2) * k)).epsilon(1e-14));
  CHECK(x0.alpha_rad_s2(0) == doctest::Approx(T / (J1 + J2)).epsilon(1e-14));
  CHECK(x0.alpha_rad_s2(1) == doctest::Approx(T / (J1 + J2)).epsilon(1e-14));
  CHECK(x0.omega_rad_s.cwiseAbs().maxCoeff() == 0.0);
  // The rigid position is fixed by the gauge J^T theta = 0 (the centre of inertia at rest at 0).
  CHECK(std::abs(J1 * x0.theta_rad(0) + J2 * x0.theta_rad(1)) <= 1e-15);
}

TEST_CASE("a steady start under a constant torque stays steady: constant twist, speed growing as T / sum J") {
  const Scene sc = parse_scene(free_pair_text("type = \"steady\"\nspeed = 5.0\nspeed_inertia = \"J2\""), "pair");
  const InitialState x0 = sc.initial_state();
  CHECK(x0.omega_rad_s(0) == 5.0);
  CHECK(x0.omega_rad_s(1) == 5.0);
  // The ramp of the scene has dTm = 0: the torque stays 10 N m over the whole run.
  const Solution sol = test::run_scene(sc);
  const double psi0 = x0.theta_rad(0) - x0.theta_rad(1), a = 10.0 / 5.0;
  for (double t : {0.05, 0.13, 0.25, 0.41, 0.5}) {
    const State s = sol.state(t);
    CAPTURE(t);
    CHECK(s.theta_rad(0) - s.theta_rad(1) == doctest::Approx(psi0).epsilon(1e-12));
    CHECK(s.omega_rad_s(0) == doctest::Approx(5.0 + a * t).epsilon(1e-12));
    CHECK(s.omega_rad_s(1) == doctest::Approx(5.0 + a * t).epsilon(1e-12));
    CHECK(s.alpha_rad_s2(1) == doctest::Approx(a).epsilon(1e-12));
  }
}

TEST_CASE("steady state of the free car (driveline scene without its road spring) under 150 N m, against hand statics") {
  const Scene sc = free_car("type = \"steady\"\nspeed = 10.0\nspeed_inertia = \"vehicle\"");
  const Model& m = *sc.model;
  const InitialState x0 = sc.initial_state();
  // Rigid motion (every twist constant): vehicle = wheels = side gears = carrier = x, pinion = gb_out = 3.9 x,
  // gb_in = engine = 3.5 * 3.9 x = 13.65 x. Virtual work: T 13.65 = J_eff a_x with J_eff = sum J_i r_i^2.
  const double T = 150.0, r_e = 13.65, r_p = 3.9;
  const double J_eff = (0.25 + 0.012) * r_e * r_e + (0.02 + 0.01) * r_p * r_p + 0.08 + 2 * 0.004 + 2 * 1.2 + 126.0;
  const double ax = T * r_e / J_eff;
  // Element torques by cutting the chain from the engine: each element carries what drives the rest.
  const double T_damper = T - 0.25 * r_e * ax;
  const double T_gearbox = T_damper - 0.012 * r_e * ax;                  // on the gb_in side
  const double T_prop = 3.5 * T_gearbox - 0.02 * r_p * ax;
  const double T_final = T_prop - 0.01 * r_p * ax;                      // on the pinion side
  const double T_diff = 3.9 * T_final - 0.08 * ax;
  const double T_half = 0.5 * T_diff - 0.004 * ax;                      // the open differential: half each
  const double T_tyre = T_half - 1.2 * ax;
  CHECK(2 * T_tyre == doctest::Approx(126.0 * ax).epsilon(1e-12));  // the vehicle's own balance
  // Twists: the damper's drive stage 15 + 1000 (psi - 0.05) N m (its friction beside the spring carries
  // nothing), the lashes closed on the drive side (+delta/2), the rest T / k.
  const auto twist = [&](const char* name) { return m.twist(*m.find_element(name), x0.theta_rad); };
  CHECK(twist("damper") == doctest::Approx(0.05 + (T_damper - 15.0) / 1000.0).epsilon(1e-10));
  CHECK(twist("gearbox") == doctest::Approx(0.001 + T_gearbox / 323000.0).epsilon(1e-10));
  CHECK(twist("propshaft") == doctest::Approx(T_prop / 60000.0).epsilon(1e-10));
  CHECK(twist("final_drive") == doctest::Approx(0.0015 + T_final / 450000.0).epsilon(1e-10));
  CHECK(twist("diff") == doctest::Approx(0.002 + T_diff / 900000.0).epsilon(1e-10));
  CHECK(twist("halfshaft_L") == doctest::Approx(T_half / 9000.0).epsilon(1e-10));
  CHECK(twist("halfshaft_R") == doctest::Approx(T_half / 6000.0).epsilon(1e-10));
  CHECK(twist("tyre_L") == doctest::Approx(T_tyre / 15000.0).epsilon(1e-10));
  CHECK(twist("tyre_R") == doctest::Approx(T_tyre / 15000.0).epsilon(1e-10));
  CHECK(x0.alpha_rad_s2(9) == doctest::Approx(ax).epsilon(1e-12));
  CHECK(x0.alpha_rad_s2(0) == doctest::Approx(r_e * ax).epsilon(1e-12));
  CHECK(x0.omega_rad_s(9) == doctest::Approx(10.0).epsilon(1e-14));
  CHECK(x0.omega_rad_s(0) == doctest::Approx(136.5).epsilon(1e-12));
  CHECK(x0.omega_rad_s(3) == doctest::Approx(39.0).epsilon(1e-12));
  REQUIRE(x0.config);
  CHECK(m.describe(*x0.config) == m.describe(m.configuration_for(x0.theta_rad)));
  // Until the tip-out ramp starts (ta = 0.05 s) the torque is constant: the run keeps the steady state. The
  // tolerances are the exact solver's rounding on this stiff model (gear meshes of 4e6 N m/rad at gb_out
  // beside a 126 kg m^2 vehicle): its vehicle acceleration is 3e-11 relative from the exact one from t = 0,
  // while the state's own torque residual is 1e-10 N m (eps k theta at the meshes).
  const Solution sol = simulate(sc.model, sc.excitation, x0, span(0.05));
  CHECK(sol.events().empty());
  for (double t : {0.001, 0.01, 0.03, 0.05}) {
    const State s = sol.state(t);
    CAPTURE(t);
    for (int e = 0; e < m.n_elements(); ++e)
      CHECK(m.twist(e, s.theta_rad) == doctest::Approx(m.twist(e, x0.theta_rad)).epsilon(1e-10));
    CHECK(s.omega_rad_s(9) == doctest::Approx(10.0 + ax * t).epsilon(1e-11));
    CHECK(s.omega_rad_s(0) == doctest::Approx(r_e * (10.0 + ax * t)).epsilon(1e-11));
  }
}

TEST_CASE("steady on a grounded model is the static state, bit for bit") {
  const std::string path = std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml";
  std::string text = read_text(path);
  const Scene st = parse_scene(text, "driveline");
  text.replace(text.find("[initial]\ntype = \"static\""), std::string("[initial]\ntype = \"static\"").size(), "[initial]\ntype = \"steady\"");
  const Scene sd = parse_scene(text, "driveline");
  const InitialState a = st.initial_state(), b = sd.initial_state();
  CHECK(a.theta_rad == b.theta_rad);
  CHECK(a.omega_rad_s == b.omega_rad_s);
  CHECK(b.alpha_rad_s2.cwiseAbs().maxCoeff() == 0.0);
  const Scene paper = paper_scene();
  Scene steady = paper;
  steady.static_initial = false;
  steady.steady_initial = true;
  CHECK(paper.initial_state().theta_rad == steady.initial_state().theta_rad);
}

TEST_CASE("a pure friction clutch in a free pair: stuck while it carries T J2 / (J1 + J2), else named as slipping") {
  const auto pair = [](double Tf) {
    return std::make_shared<const Model>(std::vector<Inertia>{{"J1", 2.0}, {"J2", 3.0}},
                                         std::vector<Element>{friction_element("clutch", 0, 1, 0.0, 0.0, Tf)});
  };
  const Excitation T({TorqueChannel{0, {{0.0, 10.0}}}}, 2);
  // The clutch must carry the torque that accelerates J2 with the pair: 10 * 3 / 5 = 6 N m.
  const auto held = pair(6.5);
  const InitialState x0 = steady_state(*held, T.torque(0.0), std::nullopt);
  CHECK(x0.alpha_rad_s2(0) == doctest::Approx(2.0).epsilon(1e-14));
  CHECK(x0.alpha_rad_s2(1) == doctest::Approx(2.0).epsilon(1e-14));
  const Solution sol = simulate(held, T, x0, span(0.3));
  CHECK(sol.state(0.3).omega_rad_s(0) == doctest::Approx(0.6).epsilon(1e-12));
  CHECK(sol.state(0.3).omega_rad_s(1) == doctest::Approx(0.6).epsilon(1e-12));
  try {
    steady_state(*pair(5.9), T.torque(0.0), std::nullopt, "clutch.toml");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(e.field() == "initial.type");
    CHECK(std::string(e.what()).find("'clutch' must slip") != std::string::npos);
  }
}

TEST_CASE("steady state input errors name the field") {
  const auto fails = [](const std::string& initial, const std::string& field) {
    try {
      parse_scene(free_pair_text(initial), "pair.toml");
      FAIL("expected an InputError");
    } catch (const InputError& e) {
      CHECK(e.field() == field);
      CHECK(std::string(e.what()).find("pair.toml") != std::string::npos);
    }
  };
  fails("type = \"steady\"\nspeed = 1.0", "initial.speed_inertia");
  fails("type = \"steady\"\nspeed_inertia = \"J1\"", "initial.speed");
  fails("type = \"steady\"\nspeed = 1.0\nspeed_inertia = \"J9\"", "initial.speed_inertia");
  fails("type = \"steady\"\nomega = [1.0, 1.0]", "initial.omega");
  fails("type = \"static\"", "initial.type");  // a free model has no static state
  // A grounded model has no rigid motion to give a speed to.
  const std::string ground = "\n[[element]]\nname = \"kg\"\nfrom = \"J2\"\nto = \"ground\"\nk = 100.0\n";
  CHECK_NOTHROW(parse_scene(free_pair_text("type = \"steady\"") + ground, "pair.toml"));
  try {
    parse_scene(free_pair_text("type = \"steady\"\nspeed = 1.0\nspeed_inertia = \"J1\"") + ground, "pair.toml");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(e.field() == "initial.speed_inertia");
  }
}

TEST_CASE("modes of a free pair: a 0 Hz rigid mode and sqrt(k (J1 + J2) / (J1 J2)) / 2 pi") {
  // A static start does not exist for a free model; the modes need none.
  const Scene sc = parse_scene(free_pair_text("type = \"static\""), "pair", InitialCheck::defer);
  const ModalAnalysis modes = analyse_modes(*sc.model, sc.model->all_contact());
  REQUIRE(modes.undamped.size() == 2);
  CHECK(modes.undamped[0].f_Hz == 0.0);
  CHECK(modes.undamped[0].shape(0) == doctest::Approx(1.0));
  CHECK(modes.undamped[0].shape(1) == doctest::Approx(1.0));
  CHECK(modes.undamped[1].f_Hz == doctest::Approx(std::sqrt(600.0 * 5.0 / 6.0) / (2 * std::numbers::pi)).epsilon(1e-12));
  // Momentum: the elastic shape has J1 phi1 + J2 phi2 = 0.
  CHECK(2.0 * modes.undamped[1].shape(0) + 3.0 * modes.undamped[1].shape(1) == doctest::Approx(0.0).scale(1.0));
  CHECK_THROWS_AS(sc.initial_state(), InputError);
}

TEST_CASE("a steady start survives the scene's own TOML (provenance) and the parameter path initial.speed") {
  const Scene sc = parse_scene(free_pair_text("type = \"steady\"\nspeed = 5.0\nspeed_inertia = \"J2\""), "pair");
  const Scene back = parse_scene(scene_to_toml(sc), "pair (written)");
  CHECK(back.steady_initial);
  CHECK(!back.static_initial);
  REQUIRE(back.initial_speed);
  CHECK(back.initial_speed->inertia == 1);
  CHECK(back.initial_speed->speed_rad_s == 5.0);
  CHECK(back.initial_state().theta_rad == sc.initial_state().theta_rad);
  CHECK(get_parameter(sc, "initial.speed") == 5.0);
  const Scene faster = with_parameters(sc, {{"initial.speed", 7.0}});
  CHECK(faster.initial_state().omega_rad_s(0) == 7.0);
  CHECK(faster.initial_state().omega_rad_s(1) == 7.0);
  const Scene at_rest = parse_scene(free_pair_text("type = \"steady\""), "pair");
  CHECK(!parse_scene(scene_to_toml(at_rest), "pair (written)").initial_speed);
  CHECK_THROWS_AS(get_parameter(at_rest, "initial.speed"), InputError);
}
