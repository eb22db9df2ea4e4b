// The rules that decide what is an event: a start on a boundary at rest, the friction elements that change at
// one instant, curve points without a change of slope. Every expected value is derived by hand (closed forms
// of constant accelerations, a free oscillator) or is a property that holds for any scene.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <tuple>

#include "clunk/clunk.hpp"
#include "helpers.hpp"

using namespace clunk;

namespace {

// One inertia J = 1 on an element to ground with the given curve, no load, from rest at theta0.
Solution rest_on_curve(std::vector<double> twist, std::vector<double> torque, double theta0, double t_end) {
  Element e;
  e.name = "k1";
  e.curve = SpringCurve{std::move(twist), std::move(torque), {}};
  const auto model = std::make_shared<const Model>(std::vector<Inertia>{{"J1", 1.0}}, std::vector<Element>{e});
  return simulate(model, Excitation::constant(0, 1, 0.0), test::given({theta0}, {0.0}), test::span(t_end));
}

std::vector<std::tuple<std::string, std::int8_t, std::int8_t>> events_at(const Solution& sol, double t) {
  std::vector<std::tuple<std::string, std::int8_t, std::int8_t>> out;
  for (const Event& e : sol.events())
    if (e.t_s == t) out.emplace_back(sol.model().element(e.element).name, e.from, e.to);
  return out;
}

// A random friction scene, as tests/friction_differential.py makes them: a chain of 2-5 inertias whose
// elements have, at random, friction, a lash, damping; a spring (with or without friction) to ground; a ramp
// from rest. Drawn with rng() % n, the same on every platform.
std::string random_friction_scene(std::mt19937& rng, int& n_friction) {
  const auto draw = [&](unsigned below) { return static_cast<unsigned>(rng() % below); };
  const auto pick = [&](std::initializer_list<const char*> v) { return *(v.begin() + draw(static_cast<unsigned>(v.size()))); };
  const auto chance = [&](unsigned percent) { return draw(100) < percent; };
  const unsigned n = 2 + draw(4);
  std::ostringstream s;
  n_friction = 0;
  for (unsigned i = 1; i <= n; ++i) s << "[[inertia]]\nname = \"J" << i << "\"\nJ = " << pick({"0.01", "0.02", "0.05", "0.1"}) << "\n";
  for (unsigned i = 1; i < n; ++i) {
    s << "[[element]]\nname = \"e" << i << "\"\nfrom = \"J" << i << "\"\nto = \"J" << i + 1 << "\"\nk = "
      << pick({"100.0", "300.0", "1000.0", "5e4"}) << "\n";
    if (chance(50)) s << "c = " << pick({"0.05", "0.1", "0.5"}) << "\n";
    const unsigned r = draw(10);
    if (r < 4) {
      s << "friction = " << pick({"0.5", "1.0", "3.0", "5.5"}) << "\n";
      ++n_friction;
    } else if (r < 7) {
      s << "clearance = " << pick({"0.001", "0.002", "0.005"}) << "\n";
    }
  }
  s << "[[element]]\nname = \"g\"\nfrom = \"J" << 1 + draw(n) << "\"\nto = \"ground\"\nk = " << pick({"100.0", "400.0", "1000.0"})
    << "\n";
  if (chance(70)) {
    s << "friction = " << pick({"0.3", "0.5", "1.0", "5.5"}) << "\n";
    ++n_friction;
  }
  const char* ta = pick({"0.0", "0.01"});
  s << "[[excitation]]\ntype = \"ramp\"\ninertia = \"J" << 1 + draw(n) << "\"\nTm = " << pick({"0.0", "0.0", "1.0", "4.0"})
    << "\ndTm = " << pick({"-10.0", "-5.0", "5.0", "10.0"}) << "\nta = " << ta << "\ntb = "
    << std::stod(ta) + std::stod(pick({"0.01", "0.02", "0.05"})) << "\n[time]\nt_end = 0.1\n";
  return s.str();
}


// n copies of the chain ground -A- J1 -B- J2 -C- J3 of pure washers (k = 0, J = 1, T_f = 1, 3, 8 N m), each
// with a step of 10 N m on its J3 at 10 ms (names suffixed by the copy's number from the second on).
std::string washer_chains(int copies) {
  std::ostringstream s;
  for (int c = 0; c < copies; ++c) {
    const std::string k = c == 0 ? "" : std::to_string(c + 1);
    for (const char* j : {"J1", "J2", "J3"}) s << "[[inertia]]\nname = \"" << j << k << "\"\nJ = 1.0\n";
    const auto washer = [&](const char* name, const char* from, const std::string& to, const char* Tf) {
      s << "[[element]]\nname = \"" << name << k << "\"\nfrom = \"" << from << k << "\"\nto = \"" << to << "\"\nk = 0.0\nfriction = " << Tf
        << "\n";
    };
    washer("A", "J1", "ground", "1.0");
    washer("B", "J2", "J1" + k, "3.0");
    washer("C", "J3", "J2" + k, "8.0");
    s << "[[excitation]]\ntype = \"table\"\ninertia = \"J3" << k << "\"\nt = [0.0, 0.01, 0.01, 0.1]\ntorque = [0.0, 0.0, 10.0, 10.0]\n";
  }
  s << "[initial]\ntype = \"given\"\ntheta = [";
  for (int i = 0; i < 3 * copies; ++i) s << (i ? ", 0.0" : "0.0");
  s << "]\n";
  return s.str();
}

}  // namespace

TEST_CASE("a body at rest exactly on a boundary with nothing to move it stays there: curve point, clearance, friction") {
  // One rule decides a start on a boundary: a witness whose every derivative is zero holds, and the state the
  // start rule gives (a point belongs to the piece further from state 0, |psi| = delta/2 is contact, zero rate
  // is stuck) is an equilibrium. J = 1 on the curve [-0.01, 0, 0.01] -> [-1, 0, 10] at theta = 0: the point
  // at psi = 0 has kappa = 0 and every modal coordinate is 0, so the witness has no rounding scale at all.
  for (const double t_end : {0.1, 0.5, 1.0}) {
    const Solution sol = rest_on_curve({-0.01, 0.0, 0.01}, {-1.0, 0.0, 10.0}, 0.0, t_end);
    CHECK(sol.events().empty());
    CHECK(sol.state(t_end).theta_rad(0) == 0.0);
    CHECK(sol.state(t_end).omega_rad_s(0) == 0.0);
  }
  // The same kink at psi = 0.005.
  CHECK(rest_on_curve({-0.005, 0.005, 0.015}, {-1.0, 0.0, 10.0}, 0.005, 1.0).events().empty());
  // A clearance at its edge, psi = delta/2, without load: in contact, and it stays so.
  {
    const Solution sol = simulate(test::oscillator(1.0, 100.0, 0.0, 0.002), Excitation::constant(0, 1, 0.0),
                                  test::given({0.001}, {0.0}), test::span(1.0));
    CHECK(sol.events().empty());
    CHECK(std::abs(sol.state(1.0).theta_rad(0) - 0.001) < 1e-15);
  }
  // A stuck brake whose torque is exactly T_f (a constant 5 N m on J = 1, T_f = 5 N m): |lambda| <= T_f holds,
  // and slipping would not move it either (psi_ddot = (5 - T_f)/J = 0). No event.
  {
    const auto model = std::make_shared<const Model>(std::vector<Inertia>{{"J1", 1.0}},
                                                     std::vector<Element>{test::friction_element("b1", 0, kGround, 100.0, 0.0, 5.0)});
    const Solution sol = simulate(model, Excitation::constant(0, 1, 5.0), test::given({0.0}, {0.0}), test::span(1.0));
    CHECK(sol.events().empty());
    CHECK(sol.state(1.0).theta_rad(0) == 0.0);
  }
}

TEST_CASE("two washers break away at one instant, and the third holds: the stuck set whose torques all hold") {
  // ground -A- J1 -B- J2 -C- J3, pure washers (k = 0), J = 1 kg m^2 each, T_f = 1, 3, 8 N m; a step of 10 N m on
  // J3 at 10 ms. All stuck, each washer would hold 10 N m: more than every T_f. The set that holds:
  //   A, B slip+, C stuck: J1'' = (T_B - T_A)/J1 = 2, (J2 + J3) J2'' = 10 - T_B: J2'' = J3'' = 3.5 rad/s^2;
  //   C holds 10 - J3 J3'' = 6.5 N m <= 8; B's twist rate grows at J2'' - J1'' = 1.5 > 0, A's at 2 > 0.
  // Every other set fails: all stuck (10 N m > T_A); A slipping with B stuck (J1..J3 at (10 - T_A)/3 = 3, B
  // would hold J1 J1'' + T_A = 4 > T_B); A stuck with B slipping (A would hold T_B = 3 > T_A); C slipping
  // (J3'' = (10 - T_C)/J3 = 2 while C's 8 N m drive J2 at 3.5 or 5, or with A and B stuck B would hold 8 > T_B).
  // Resolving one washer at a time slipped C too, and stuck it again at once. The accelerations stay
  // constant: no other event.
  const Scene sc = parse_scene(washer_chains(1), "washers.toml");
  const Solution sol = test::run_scene(sc);
  REQUIRE(sol.events().size() == 2);
  using Ev = std::tuple<std::string, std::int8_t, std::int8_t>;
  CHECK(events_at(sol, 0.01) == std::vector<Ev>{{"A", kStick, kSlipPositive}, {"B", kStick, kSlipPositive}});
  for (const double t : {0.02, 0.05, 0.1}) {
    const double d = t - 0.01;
    const State s = sol.state(t);
    CHECK(std::abs(s.theta_rad(0) - 0.5 * 2.0 * d * d) < 1e-13);
    CHECK(std::abs(s.theta_rad(1) - 0.5 * 3.5 * d * d) < 1e-13);
    CHECK(std::abs(s.theta_rad(2) - 0.5 * 3.5 * d * d) < 1e-13);
    CHECK(std::abs(sol.friction_torque(2, t) - 6.5) < 1e-12);
  }
  // The friction study's breakaway count reads the events: two breakaways, not three.
  CHECK(std::count_if(sol.events().begin(), sol.events().end(), [](const Event& e) { return e.friction && e.from == kStick; }) == 2);
}

TEST_CASE("six washers at zero rate at one instant: the least-index rule finds each chain's stuck set") {
  // Two copies of the chain above, stepped at the same instant: six elements at zero rate, beyond the 5 that
  // are enumerated. Changing the first element (in element order) that does not hold, one at a time, gives
  // each chain's set: A and B slip+, C holds 6.5 N m.
  const Scene sc = parse_scene(washer_chains(2), "washers.toml");
  const Solution sol = test::run_scene(sc);
  using Ev = std::tuple<std::string, std::int8_t, std::int8_t>;
  CHECK(events_at(sol, 0.01) == std::vector<Ev>{{"A", kStick, kSlipPositive},
                                                {"B", kStick, kSlipPositive},
                                                {"A2", kStick, kSlipPositive},
                                                {"B2", kStick, kSlipPositive}});
  CHECK(sol.events().size() == 4);
  for (const int c : {2, 5}) CHECK(std::abs(sol.friction_torque(c, 0.1) - 6.5) < 1e-12);
  CHECK(std::abs(sol.state(0.1).theta_rad(4) - 0.5 * 3.5 * 0.09 * 0.09) < 1e-13);
}

TEST_CASE("a slip that ends reverses once while the washer beside it holds (one event, found by the scan)") {
  // ground -A- J1 -B- J2, washers T_A = 6, T_B = 4 N m, J = 1 each, 10 N m on J2, J2 turning at -1.5 rad/s. B
  // slips-: its friction pushes J2 up by 4 N m, J2'' = 14, and A holds B's 4 N m. B's rate reaches zero at
  // t1 = 1.5/14 s. There both stuck would need 10 N m of each (> T_A, T_B); A slipping would leave J1'' =
  // (T_B - T_A)/J1 < 0 against its slip+; with A stuck and B slip+, A holds T_B = 4 <= 6 and B's rate grows at
  // (10 - 4)/J2 = 6 rad/s^2. So B goes slip- -> slip+ and A holds: one event. Resolving one washer at a time
  // broke A away and stuck it again at once (four events at t1).
  const Scene sc = parse_scene(R"(
[[inertia]]
name = "J1"
J = 1.0
[[inertia]]
name = "J2"
J = 1.0
[[element]]
name = "A"
from = "J1"
to = "ground"
k = 0.0
friction = 6.0
[[element]]
name = "B"
from = "J2"
to = "J1"
k = 0.0
friction = 4.0
[excitation]
type = "ramp"
inertia = "J2"
Tm = 10.0
dTm = 0.0
ta = 0.0
tb = 0.0
[initial]
type = "given"
theta = [0.0, 0.0]
omega = [0.0, -1.5]
[time]
t_end = 0.2
)",
                               "reversal.toml");
  const Solution sol = test::run_scene(sc);
  const double t1 = 1.5 / 14.0;
  REQUIRE(sol.events().size() == 1);
  CHECK(std::abs(sol.events()[0].t_s - t1) < 1e-15);
  CHECK(sol.model().element(sol.events()[0].element).name == "B");
  CHECK(sol.events()[0].from == kSlipNegative);
  CHECK(sol.events()[0].to == kSlipPositive);
  // After t1: J1 at rest, J2 from theta2(t1) = -1.5 t1 + 7 t1^2 at 6 rad/s^2.
  const double th1 = -1.5 * t1 + 7.0 * t1 * t1;
  for (const double t : {0.15, 0.2}) {
    const State s = sol.state(t);
    CHECK(std::abs(s.theta_rad(0)) < 1e-15);
    CHECK(std::abs(s.theta_rad(1) - (th1 + 3.0 * (t - t1) * (t - t1))) < 1e-12);
    CHECK(std::abs(sol.friction_torque(0, t) - 4.0) < 1e-12);
  }
}

TEST_CASE("random friction scenes: no event is followed by its own reversal within 1e-12 s, one change per element per instant") {
  // Friction elements that change at one instant are resolved together, so an instant records each element's
  // net change once; one at a time they gave breakaway/re-stick and reversal pairs 1e-17 to 6e-16 s apart in
  // about one scene in twelve with two or three friction elements.
  std::mt19937 rng(20261225);
  int scenes = 0, stormed = 0;
  for (int i = 0; i < 200; ++i) {
    int n_friction = 0;
    const std::string text = random_friction_scene(rng, n_friction);
    if (n_friction < 2) continue;
    Scene sc;
    try {
      sc = parse_scene(text, "random.toml");
    } catch (const InputError&) {
      continue;  // no static state (a group held only by friction): not a case of this test
    }
    INFO("scene ", i, ":\n", text);
    std::optional<Solution> run;
    try {
      run.emplace(test::run_scene(sc));
    } catch (const NumericalError&) {
      // An event storm (reported, exit 3): friction states that hold at none of the orders the start
      // classification reads (doc/design.md, "Friction at one instant"); no events to check.
      ++stormed;
      continue;
    }
    ++scenes;
    const std::vector<Event>& ev = run->events();
    for (std::size_t a = 0; a < ev.size(); ++a)
      for (std::size_t b = a + 1; b < ev.size() && ev[b].t_s - ev[a].t_s <= 1e-12; ++b) {
        INFO("events ", a, " and ", b, " at t = ", ev[a].t_s);
        CHECK(ev[b].element != ev[a].element);
      }
  }
  CHECK(scenes > 60);
  CHECK(stormed <= 1);  // one of these scenes (five friction elements, two of T_f = 1 N m in series) storms
}

TEST_CASE("a curve point between pieces of one slope is no state change: merged when the model is built, with a note") {
  // [-0.1, 0.1, 0.3] -> [-1, 1, 3]: both pieces 10 N m/rad (10 and 10.000000000000002 in floating point).
  Element e;
  e.name = "k1";
  e.curve = SpringCurve{{-0.1, 0.1, 0.3}, {-1.0, 1.0, 3.0}, {}};
  const Model m({{"J1", 1.0}}, {e}, "m.toml");
  CHECK(m.pieces(0).size() == 1);
  CHECK(m.nonlinear_elements().empty());
  REQUIRE(m.notes().size() == 1);
  CHECK(m.notes()[0].rfind("element.k1.curve.twist[2]: psi = 0.1 rad joins two pieces of one slope", 0) == 0);
  // So the body oscillates through psi = 0.1 with no event: theta = 0.2 cos(sqrt(10) t), the free oscillator.
  const Solution sol = rest_on_curve({-0.1, 0.1, 0.3}, {-1.0, 1.0, 3.0}, 0.2, 2.0);
  CHECK(sol.events().empty());
  for (const double t : {0.3, 1.0, 2.0}) CHECK(std::abs(sol.state(t).theta_rad(0) - 0.2 * std::cos(std::sqrt(10.0) * t)) < 1e-12);
  // A point with a change of slope stays: 10 and 10.005 N m/rad.
  e.curve = SpringCurve{{-0.1, 0.1, 0.3}, {-1.0, 1.0, 3.001}, {}};
  const Model kept({{"J1", 1.0}}, {e}, "m.toml");
  CHECK(kept.pieces(0).size() == 2);
  CHECK(kept.notes().empty());
  // One slope but two dampings: a change of state.
  e.curve = SpringCurve{{-0.1, 0.1, 0.3}, {-1.0, 1.0, 3.0}, {0.5, 0.7}};
  CHECK(Model({{"J1", 1.0}}, {e}, "m.toml").pieces(0).size() == 2);
}
