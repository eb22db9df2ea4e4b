// Coulomb friction with stick and slip. Every expected value is independent of the code under
// test: the closed form of the Coulomb oscillator, a hand-solved breakaway, conservation of energy with the
// friction work, and the frictionless solver on scenes without friction.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "clunk/clunk.hpp"
#include "helpers.hpp"

using namespace clunk;
using test::vec;

namespace {

std::string model_error(std::vector<Inertia> in, std::vector<Element> el) {
  try {
    Model m(std::move(in), std::move(el), "f.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("Coulomb oscillator: half-cycles of pi/omega, amplitude down 2 T_f/k each, sticks at the first |psi| <= T_f/k") {
  // One inertia on a spring to ground with friction, released from rest at A >> T_f/k. In slip- the
  // motion is the free oscillation about +T_f/k, in slip+ about -T_f/k: each half-cycle lasts pi/omega
  // and ends at rest on the far side, 2 T_f/k nearer to 0. It sticks for good at the first turning point
  // with |psi| <= T_f/k (where the spring cannot overcome the friction).
  const double J = 0.01, k = 1000.0, Tf = 1.0, A = 0.0105;
  const double w = std::sqrt(k / J), half = std::numbers::pi / w, d = Tf / k;
  const auto model = std::make_shared<const Model>(std::vector<Inertia>{{"J1", J}},
                                                   std::vector<Element>{test::friction_element("k1", 0, kGround, k, 0.0, Tf)});
  const Solution sol = simulate(model, Excitation::constant(0, 1, 0.0), test::given({A}, {0.0}), test::span(0.2));
  // Turning points A, A - 2d, ...: 0.0105, 0.0085, 0.0065, 0.0045, 0.0025, 0.0005 (<= d: stuck).
  const std::vector<Event>& ev = sol.events();
  REQUIRE(ev.size() == 6);
  CHECK(ev[0].t_s == 0.0);
  CHECK(ev[0].friction);
  CHECK(ev[0].from == kStick);
  CHECK(ev[0].to == kSlipNegative);
  for (std::size_t i = 1; i < ev.size(); ++i) {
    CHECK(ev[i].friction);
    CHECK(std::abs(ev[i].t_s - static_cast<double>(i) * half) < 1e-12);
    const std::int8_t slip = i % 2 == 1 ? kSlipNegative : kSlipPositive;
    CHECK(ev[i].from == slip);
    CHECK(ev[i].to == (i == 5 ? kStick : -slip));
    // The angle at each turning point: (-1)^i (A - 2 i d).
    const double turn = (i % 2 == 1 ? -1.0 : 1.0) * (A - 2.0 * static_cast<double>(i) * d);
    CHECK(std::abs(sol.state(ev[i].t_s).theta_rad(0) - turn) < 1e-12);
  }
  // At rest for good: the final angle -(A - 10 d) = -0.0005 rad, no velocity, friction holds k |psi| < T_f.
  const State end = sol.state(0.2);
  CHECK(std::abs(end.theta_rad(0) + (A - 10.0 * d)) < 1e-12);
  CHECK(std::abs(end.omega_rad_s(0)) < 1e-12);
  CHECK(std::abs(sol.friction_torque(0, 0.2) - (-k * end.theta_rad(0))) < 1e-9);
  CHECK(std::abs(sol.element_torque(0, 0.2)) < 1e-9);  // spring + friction hold nothing else
  // Energy: the potential k A^2/2 - k psi_end^2/2 went into friction, T_f times the path length.
  const EnergyBalance b = energy_balance(sol);
  // The path: A to -(A - 2d), on to (A - 4d), ..., to -(A - 10d): swings of 2 (A - (2i + 1) d), i = 0..4.
  CHECK(std::abs(b.friction_J - Tf * (2.0 * (A - d) + 2.0 * (A - 3.0 * d) + 2.0 * (A - 5.0 * d) + 2.0 * (A - 7.0 * d) +
                                    2.0 * (A - 9.0 * d))) < 1e-12);
  CHECK(std::abs(b.residual_J()) < 1e-9 * b.friction_J);
  CHECK(std::abs(b.potential_begin_J - 0.5 * k * A * A) < 1e-15);
}

TEST_CASE("max_events counts contact changes, with the reversals a friction element makes at one instant") {
  // The Coulomb oscillator above: a breakaway at t = 0, four reversals slip -> stick -> other slip (each one
  // event of two changes, merged at its instant) and the final stick: 6 events, 10 changes. The cap bounds
  // the changes, so that changes merged or undone at their instant cannot run a simulation on without end.
  const double J = 0.01, k = 1000.0, Tf = 1.0, A = 0.0105;
  const auto model = std::make_shared<const Model>(std::vector<Inertia>{{"J1", J}},
                                                   std::vector<Element>{test::friction_element("k1", 0, kGround, k, 0.0, Tf)});
  SimulationOptions opt = test::span(0.2);
  opt.max_events = 10;
  CHECK(simulate(model, Excitation::constant(0, 1, 0.0), test::given({A}, {0.0}), opt).events().size() == 6);
  opt.max_events = 9;
  CHECK_THROWS_AS((void)simulate(model, Excitation::constant(0, 1, 0.0), test::given({A}, {0.0}), opt), NumericalError);
}

TEST_CASE("a slow ramp breaks a stuck clutch away when the torque it holds reaches T_f (by hand)") {
  // J1 (driven, u = r t) joined to J2 only by a friction clutch; J2 on a spring k2 to ground. Stuck, both
  // turn as one: (J1 + J2) th'' + k2 th = r t, th = (r/k2)(t - sin(W t)/W), W^2 = k2/(J1 + J2), and the
  // clutch holds lambda = u - J1 th'' = r (t - J1/(J1 + J2) sin(W t)/W), increasing. It slips (slip+) at
  // the root of lambda = T_f.
  const double J1 = 0.02, J2 = 0.05, k2 = 400.0, r = 50.0, Tf = 3.0;
  const auto model = std::make_shared<const Model>(
      std::vector<Inertia>{{"J1", J1}, {"J2", J2}},
      std::vector<Element>{test::friction_element("clutch", 0, 1, 0.0, 0.0, Tf), test::friction_element("k2", 1, kGround, k2, 0.0, 0.0)});
  const Excitation ramp = Excitation::ramp(0, 2, 0.0, r * 1.0, 0.0, 1.0);  // u = r t on [0, 1] s
  const double W = std::sqrt(k2 / (J1 + J2)), m = J1 / (J1 + J2);
  const auto lambda = [&](double t) { return r * (t - m * std::sin(W * t) / W); };
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (lambda(mid) < Tf ? lo : hi) = mid;
  }
  const double t_break = 0.5 * (lo + hi);
  const Solution sol = simulate(model, ramp, test::given({0.0, 0.0}, {0.0, 0.0}), test::span(t_break + 0.01));
  REQUIRE(!sol.events().empty());
  const Event& e = sol.events().front();
  CHECK(e.friction);
  CHECK(e.element == 0);
  CHECK(e.from == kStick);
  CHECK(e.to == kSlipPositive);
  CHECK(std::abs(e.t_s - t_break) < 1e-12);
  // Before it, the held torque is the closed form and the two turn as one.
  const double t = 0.6 * t_break;
  CHECK(std::abs(sol.friction_torque(0, t) - lambda(t)) < 1e-9 * Tf);
  const State s = sol.state(t);
  CHECK(std::abs(s.theta_rad(0) - (r / k2) * (t - std::sin(W * t) / W)) < 1e-12);
  CHECK(std::abs(s.theta_rad(0) - s.theta_rad(1)) < 1e-15);
  // After it, the clutch slips forward with +T_f.
  CHECK(sol.friction_torque(0, t_break + 0.005) == Tf);
  CHECK(sol.state(t_break + 0.005).omega_rad_s(0) > sol.state(t_break + 0.005).omega_rad_s(1));
  const EnergyBalance b = energy_balance(sol);
  CHECK(std::abs(b.residual_J()) < 1e-9 * b.work_in_J);
}

TEST_CASE("friction on a geared pair sticks the pair as one inertia J_a n^2 + J_b") {
  // psi = th_a - n th_b stuck: th_a = n th_b, so the pair is one inertia J_a n^2 + J_b on the spring at b.
  const double Ja = 0.003, Jb = 0.04, n = 3.0, kb = 900.0, Tf = 1e3;
  Element clutch = test::friction_element("clutch", 0, 1, 0.0, 0.0, Tf);
  clutch.ratio = n;
  const auto model = std::make_shared<const Model>(std::vector<Inertia>{{"a", Ja}, {"b", Jb}},
                                                   std::vector<Element>{clutch, test::friction_element("kb", 1, kGround, kb, 0.0, 0.0)});
  // Released from th_b = 0.01 with th_a = n th_b: the stuck pair oscillates at sqrt(kb/(Ja n^2 + Jb)).
  const double B = 0.01, W = std::sqrt(kb / (Ja * n * n + Jb));
  const Solution sol = simulate(model, Excitation::constant(0, 2, 0.0), test::given({n * B, B}, {0.0, 0.0}), test::span(0.3));
  CHECK(sol.events().empty());  // the large T_f holds it
  for (double t : {0.05, 0.1234, 0.3}) {
    const State s = sol.state(t);
    CHECK(std::abs(s.theta_rad(1) - B * std::cos(W * t)) < 1e-13);
    CHECK(std::abs(s.theta_rad(0) - n * s.theta_rad(1)) < 1e-15);
  }
  // The held torque: J_a's equation, J_a th_a'' = -lambda (g_a = 1): lambda = Ja n B W^2 cos(W t).
  CHECK(std::abs(sol.friction_torque(0, 0.1234) - Ja * n * B * W * W * std::cos(W * 0.1234)) < 1e-9);
}

TEST_CASE("a scene without friction gives the same bytes as before: the friction branch costs it nothing") {
  // The paper scene's events and state are reproduced exactly by the same model with T_f = 0 given explicitly.
  const Scene sc = paper_scene();
  std::vector<Element> els = sc.model->elements();
  for (Element& e : els) e.friction_N_m = 0.0;
  const auto same = std::make_shared<const Model>(sc.model->inertias(), els);
  SimulationOptions o;
  o.t_end_s = 0.3;
  const Solution a = simulate(sc.model, sc.excitation, sc.initial_state(), o);
  const Solution b = simulate(same, sc.excitation, sc.initial_state(), o);
  REQUIRE(a.events().size() == b.events().size());
  for (std::size_t i = 0; i < a.events().size(); ++i) CHECK(a.events()[i].t_s == b.events()[i].t_s);
  CHECK(a.state(0.3).theta_rad == b.state(0.3).theta_rad);
}

TEST_CASE("friction input errors name the field") {
  const std::vector<Inertia> two{{"a", 1.0}, {"b", 1.0}};
  CHECK(model_error(two, {test::friction_element("f", 0, 1, 1.0, 0.0, -1.0)}).find("element.f.friction") != std::string::npos);
  CHECK(model_error(two, {test::friction_element("f", 0, 1, 1.0, 0.0, std::nan(""))}).find("element.f.friction") != std::string::npos);
  // A loop of friction elements (two in parallel) and a three-term twist are refused.
  CHECK(model_error(two, {test::friction_element("f", 0, 1, 1.0, 0.0, 1.0), test::friction_element("g", 0, 1, 1.0, 0.0, 1.0)}).find("close a loop") !=
        std::string::npos);
  CHECK(model_error(two, {test::friction_element("f", 0, kGround, 1.0, 0.0, 1.0), test::friction_element("g", 1, kGround, 1.0, 0.0, 1.0),
                          test::friction_element("h", 0, 1, 1.0, 0.0, 1.0)})
            .find("close a loop") != std::string::npos);
  Element diff = test::friction_element("d", 0, 1, 1.0, 0.0, 1.0);
  diff.twist = {{0, 1.0}, {1, -0.5}, {2, -0.5}};
  CHECK(model_error({{"a", 1.0}, {"b", 1.0}, {"c", 1.0}}, {diff}).find("element.d.friction") != std::string::npos);
  // A scene with friction: the scene text parses it, and refuses a negative one with the file and field.
  const std::string text = R"(
[[inertia]]
name = "J1"
J = 0.01
[[element]]
name = "k1"
from = "J1"
to = "ground"
k = 1000.0
friction = -2.0
[time]
t_end = 0.1
[initial]
type = "given"
theta = [0.01]
)";
  try {
    (void)parse_scene(text, "f.toml");
    FAIL("accepted a negative friction");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("f.toml") != std::string::npos);
    CHECK(std::string(e.what()).find("element.k1.friction") != std::string::npos);
  }
}

TEST_CASE("the driveline with clutch-damper friction: stick-slip events, and the energy balance closes with the friction work") {
  Scene sc = load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml");
  sc = with_parameters(sc, {{"element.damper.friction", 20.0}});
  const Solution sol = test::run_scene(sc);
  int stick = 0, slip = 0;
  for (const Event& e : sol.events())
    if (e.friction) (e.to == kStick ? stick : slip) += 1;
  CHECK(slip >= 2);  // it breaks away on the tip-out and again as the shuffle reverses
  CHECK(stick >= 1);
  const EnergyBalance b = energy_balance(sol);
  CHECK(b.friction_J > 0.0);
  // Scale: the work in and the largest energy stored; the exact solver closes the balance to rounding.
  const double scale = std::abs(b.work_in_J) + b.potential_begin_J + b.kinetic_begin_J;
  CHECK(std::abs(b.residual_J()) < 1e-9 * scale);
  // While stuck, the friction torque never exceeds T_f; while slipping it is +-T_f.
  for (double t = sc.t_begin_s; t <= sc.t_end_s; t += 1e-3) CHECK(std::abs(sol.friction_torque(0, t)) <= 20.0 * (1.0 + 1e-9));
}

TEST_CASE("the friction study: T_f = 0 is the frictionless scene, a T_f above the locked torque never slips") {
  const Scene sc = load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml");
  const int damper = *sc.model->find_element("damper");
  FrictionStudyOptions o;
  o.element = damper;
  o.friction_N_m = {0.0};
  const FrictionStudy first = run_friction_study(sc, o);
  const double lock = first.lock_torque_N_m;
  // The damper holds at least its own spring's preload (150 N m under 150 N m of drive) once the drive goes.
  CHECK(lock > 150.0);
  o.friction_N_m = {0.0, 0.99 * lock, 1.01 * lock};
  o.threads = 2;
  const FrictionStudy s = run_friction_study(sc, o);
  CHECK(s.lock_torque_N_m == lock);
  REQUIRE(s.cases.size() == 3);
  // T_f = 0: the metrics of the scene without the damper's friction, from the map's own analysis.
  {
    const Solution sol = test::run_scene(with_parameters(sc, {{"element.damper.friction", 0.0}}));
    ImpactOptions io;
    io.element = *sc.metrics.element;
    MetricOptions mo;
    mo.element = io.element;
    mo.body = *sc.metrics.body;
    mo.window = {sc.metrics.tw1_s, sc.metrics.tw2_s};
    const CaseAnalysis a = analyse_case(sol, io, mo);
    REQUIRE(a.impacts.at("d"));
    REQUIRE(s.cases[0].metrics);
    CHECK(s.cases[0].d->t_s == a.impacts.at("d")->t_s);
    CHECK(s.cases[0].metrics->Q6 == a.metrics.at("d").Q6);
    CHECK(s.cases[0].metrics->Q7star == a.metrics.at("d").Q7star);
    CHECK(s.cases[0].breakaways == 0);
    CHECK(s.cases[0].friction_work_J == 0.0);
  }
  // Just below the largest torque the locked damper holds it slips (at least once); just above, never,
  // and its first impact is that of the locked damper (T_f = 1e12).
  CHECK(s.cases[1].breakaways >= 1);
  CHECK(s.cases[1].friction_work_J > 0.0);
  CHECK(s.cases[2].breakaways == 0);
  CHECK(s.cases[2].friction_work_J == 0.0);
  // On the same scan grid (a fixed scan step) the two runs bracket every root alike, so the never-firing
  // breakaway witness changes no bit. With the adaptive scan the grid follows every witness's margin, the
  // breakaway's too (563 and 613 scan intervals): the same events, refined from other brackets.
  const auto run = [&](double friction_N_m, double scan_step_s) {
    const Scene f = with_parameters(sc, {{"element.damper.friction", friction_N_m}});
    SimulationOptions so;
    so.t_begin_s = f.t_begin_s;
    so.t_end_s = f.t_end_s;
    so.scan_step_s = scan_step_s;
    return simulate(f.model, f.excitation, f.initial_state(), so);
  };
  for (double step : {1e-4, 0.0}) {
    CAPTURE(step);
    const Solution locked = run(1e12, step);
    const Solution above = run(1.01 * lock, step);
    REQUIRE(locked.events().size() == above.events().size());
    for (std::size_t i = 0; i < locked.events().size(); ++i) {
      const Event& l = locked.events()[i];
      const Event& u = above.events()[i];
      CHECK(l.element == u.element);
      CHECK(l.from == u.from);
      CHECK(l.to == u.to);
      if (step > 0.0) CHECK(l.t_s == u.t_s);
    }
  }
  // Bad input.
  o.friction_N_m = {-1.0};
  CHECK_THROWS_AS(run_friction_study(sc, o), InputError);
}

TEST_CASE("modes of a stuck configuration: the stuck pair is one body, one mode fewer") {
  // J1 and J2 joined by a clutch (k = 0, friction) and J2 on k2 to ground: stuck, one mode at
  // sqrt(k2 / (J1 + J2)) with both inertias turning alike; slipping, J1 is free (a rigid mode) and J2
  // oscillates alone at sqrt(k2 / J2).
  const double J1 = 0.02, J2 = 0.05, k2 = 400.0;
  const Model m(std::vector<Inertia>{{"J1", J1}, {"J2", J2}}, std::vector<Element>{test::friction_element("clutch", 0, 1, 0.0, 0.0, 3.0), test::friction_element("k2", 1, kGround, k2, 0.0, 0.0)});
  Configuration c = m.all_contact();
  REQUIRE(Model::friction_state(c, 0) == kStick);
  const ModalAnalysis stuck = analyse_modes(m, c);
  REQUIRE(stuck.undamped.size() == 1);
  CHECK(std::abs(stuck.undamped[0].omega_rad_s - std::sqrt(k2 / (J1 + J2))) < 1e-12 * std::sqrt(k2 / (J1 + J2)));
  CHECK(std::abs(stuck.undamped[0].shape(0) - 1.0) < 1e-15);
  CHECK(std::abs(stuck.undamped[0].shape(1) - 1.0) < 1e-15);
  // Held to ground by a stuck brake, nothing moves: no modes (not an eigenproblem of size 0).
  const Model brake(std::vector<Inertia>{{"J1", J1}}, std::vector<Element>{test::friction_element("brake", 0, kGround, 100.0, 0.0, 1.0)});
  const ModalAnalysis held = analyse_modes(brake, brake.all_contact());
  CHECK(held.undamped.empty());
  CHECK(held.damped.empty());
  c.friction[0] = kSlipPositive;
  const ModalAnalysis slip = analyse_modes(m, c);
  REQUIRE(slip.undamped.size() == 2);
  CHECK(slip.undamped[0].omega_rad_s == 0.0);
  CHECK(std::abs(slip.undamped[1].omega_rad_s - std::sqrt(k2 / J2)) < 1e-12 * std::sqrt(k2 / J2));
}
