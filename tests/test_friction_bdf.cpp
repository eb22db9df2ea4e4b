// Friction in the BDF cross-check : the located BDF against the exact solver, and the
// step-over BDF's chatter at stick.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "clunk/clunk.hpp"
#include "clunk/solution/compare.hpp"
#include "clunk/solver/bdf.hpp"
#include "helpers.hpp"

using namespace clunk;

namespace {

// The Coulomb oscillator of test_friction.cpp: J on a spring k to ground with friction T_f, released from
// rest at A. It turns every pi/omega, 2 T_f/k nearer to 0, and sticks for good at -(A - 10 T_f/k).
constexpr double kJ = 0.01, kK = 1000.0, kTf = 1.0, kA = 0.0105;
std::shared_ptr<const Model> coulomb() {
  return std::make_shared<const Model>(std::vector<Inertia>{{"J1", kJ}},
                                       std::vector<Element>{test::friction_element("k1", 0, kGround, kK, 0.0, kTf)});
}

// A two-inertia stick-slip case: J1 on k1, J2 on k2 (both to ground, lightly damped), joined by a clutch
// T_f; a ramp on J1 to 10 N m at 0.2 s. Stuck, the pair is one inertia and the clutch holds J2 against k2;
// the load breaks it away, it re-sticks, breaks away again and sticks for good.
std::shared_ptr<const Model> clutch() {
  return std::make_shared<const Model>(
      std::vector<Inertia>{{"J1", 0.02}, {"J2", 0.05}},
      std::vector<Element>{test::friction_element("k1", 0, kGround, 800.0, 0.2, 0.0), test::friction_element("clutch", 0, 1, 0.0, 0.0, 2.0),
                           test::friction_element("k2", 1, kGround, 400.0, 0.2, 0.0)});
}
Excitation clutch_ramp() { return Excitation::ramp(0, 2, 0.0, 10.0, 0.0, 0.2); }

BdfSolution bdf(const std::shared_ptr<const Model>& m, const Excitation& u, const InitialState& x0, double t_end,
                BdfEvents mode, double rtol) {
  BdfOptions b;
  b.rtol = rtol;
  b.events = mode;
  return simulate_bdf(m, u, x0, 0.0, t_end, b);
}

}  // namespace

// Tolerances at rtol 1e-10 (atol 1e-13). The BDF's global error stays within about 100 times its local
// tolerance over these runs (a few thousand steps, no growing modes): 100 rtol |x|_max. Here |theta| <=
// 0.011 rad and |omega| <= A sqrt(k/J) = 3.3 rad/s (Coulomb), |theta| <= 0.01 rad and |omega| <= 1 rad/s
// (clutch): theta to 1.1e-10 rad, omega to 3.3e-8 rad/s. An event time is off by the witness's error over
// its rate at the crossing: a slip end by the omega error over |psi_ddot| = (k |psi| + T_f)/J at the turn,
// >= 150 rad/s^2 (the last turn, |psi| = 0.0005 rad, is the slowest), i.e. 2.2e-10 s;
// a breakaway by the lambda error (k theta error, 1e-7 N m) over lambda_dot (>= 16 N m/s here), 6e-9 s.
// The bounds below round those up: 1e-9 s and 1e-8 s for events, 2e-10 rad and 5e-8 rad/s for the state.

TEST_CASE("located BDF at rtol 1e-10 reproduces the exact solver's friction events on the Coulomb oscillator") {
  const auto m = coulomb();
  const Excitation none = Excitation::constant(0, 1, 0.0);
  const InitialState x0 = test::given({kA}, {0.0});
  const Solution ex = simulate(m, none, x0, test::span(0.1));
  REQUIRE(ex.events().size() == 6);  // test_friction.cpp: stick -> slip-, four turns, slip- -> stick
  const BdfSolution bd = bdf(m, none, x0, 0.1, BdfEvents::located, 1e-10);
  const EventComparison c = compare_events(ex.events(), bd.events());
  CHECK(c.same_sequence());
  CHECK(c.matched == 6);
  CHECK(c.max_time_error_s < 1e-9);
  // The turns are merged slip -> slip events, exactly as the exact solver records them.
  REQUIRE(bd.events().size() == 6);
  for (std::size_t i = 0; i < 6; ++i) {
    CHECK(bd.events()[i].friction);
    CHECK(bd.events()[i].from == ex.events()[i].from);
    CHECK(bd.events()[i].to == ex.events()[i].to);
  }
  const TrajectoryComparison tc = compare_trajectories(ex, bd, 1e4);
  CHECK(tc.max_theta_error_rad < 2e-10);
  CHECK(tc.max_omega_error_rad_s < 5e-8);
  // Stuck for good at the closed-form angle; the projection set the rate to zero and the constrained
  // dynamics keep it there (P = 0 for one inertia).
  const State end = bd.state(0.1);
  CHECK(std::abs(end.theta_rad(0) + (kA - 10.0 * kTf / kK)) < 2e-10);
  CHECK(std::abs(end.omega_rad_s(0)) < 1e-15);
}

TEST_CASE("located BDF on the Coulomb oscillator converges to the exact solution as rtol tightens") {
  const auto m = coulomb();
  const Excitation none = Excitation::constant(0, 1, 0.0);
  const InitialState x0 = test::given({kA}, {0.0});
  const Solution ex = simulate(m, none, x0, test::span(0.1));
  std::vector<double> err;
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    const BdfSolution bd = bdf(m, none, x0, 0.1, BdfEvents::located, rtol);
    CHECK(compare_events(ex.events(), bd.events()).same_sequence());
    err.push_back(compare_trajectories(ex, bd, 1e4).max_theta_error_rad);
  }
  CHECK(err[1] < 0.1 * err[0]);
  CHECK(err[2] < 0.1 * err[1]);
}

TEST_CASE("located BDF at rtol 1e-10 reproduces the exact solver on a two-inertia stick-slip clutch under a ramp") {
  const auto m = clutch();
  const Excitation u = clutch_ramp();
  const InitialState x0 = test::given({0.0, 0.0}, {0.0, 0.0});
  const Solution ex = simulate(m, u, x0, test::span(0.5));
  // Stick -> slip+ -> stick -> slip+ -> stick: both kinds of witness fire twice.
  REQUIRE(ex.events().size() == 4);
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(ex.events()[i].friction);
    CHECK(ex.events()[i].to == (i % 2 == 0 ? kSlipPositive : kStick));
  }
  const BdfSolution bd = bdf(m, u, x0, 0.5, BdfEvents::located, 1e-10);
  const EventComparison c = compare_events(ex.events(), bd.events());
  CHECK(c.same_sequence());
  CHECK(c.max_time_error_s < 1e-8);
  const TrajectoryComparison tc = compare_trajectories(ex, bd, 1e4);
  CHECK(tc.max_theta_error_rad < 2e-10);
  CHECK(tc.max_omega_error_rad_s < 5e-8);
  // While stuck the BDF keeps the clutch's twist rate at zero (G^T theta_ddot = 0 in the right-hand side).
  const double mid_stick = 0.5 * (ex.events()[1].t_s + ex.events()[2].t_s);
  const State s = bd.state(mid_stick);
  CHECK(std::abs(s.omega_rad_s(0) - s.omega_rad_s(1)) < 1e-12);
}

TEST_CASE("step-over BDF chatters on the Coulomb oscillator once the exact solver has stuck for good") {
  // The paper's setting (rtol 1e-3, hmax 4e-5 s), from the start to 0.2 ms after the final stick.
  const auto m = coulomb();
  const Excitation none = Excitation::constant(0, 1, 0.0);
  const InitialState x0 = test::given({kA}, {0.0});
  const Solution full = simulate(m, none, x0, test::span(0.1));
  const double t_stick = full.events().back().t_s;
  REQUIRE(full.events().back().to == kStick);
  const double window = 2e-4, t_end = t_stick + window;
  const Solution ex = simulate(m, none, x0, test::span(t_end));
  const BdfSolution so = bdf(m, none, x0, t_end, BdfEvents::step_over, 1e-3);
  const BdfSolution lo = bdf(m, none, x0, t_end, BdfEvents::located, 1e-3);
  const auto steps_after = [&](const BdfSolution& b) {
    std::size_t k = 0;
    for (double t : b.times()) k += t > t_stick;
    return k;
  };
  // The shorter exact run has the same six events (its last one at t_stick to rounding) and none after.
  REQUIRE(ex.events().size() == full.events().size());
  CHECK(std::abs(ex.events().back().t_s - t_stick) < 1e-12);
  // Located: stuck, the steps grow to hmax at once (window / hmax = 5 of them, plus the restart's ramp-up).
  const std::size_t lo_steps = steps_after(lo);
  CHECK(lo_steps <= 5 + 20);
  for (const Event& e : lo.events()) CHECK(e.t_s <= t_stick + 1e-6);
  // Step-over: sign(psi_dot) flips the friction torque between the evaluations of every step, the
  // implicit corrector cannot settle, and the steps collapse. In 0.2 ms it takes many times the located
  // run's steps, and its friction torque changes sign far more often than the exact solver changes state
  // in the whole run.
  const std::size_t so_steps = steps_after(so);
  INFO("step-over after the stick: " << so_steps << " steps, " << so.statistics().rejected_steps << " rejected, "
          << so.statistics().friction_sign_changes << " friction sign changes; located " << lo_steps << " steps");
  CHECK(so_steps > 1000 * lo_steps);
  CHECK(so.statistics().friction_sign_changes > 1000 * full.events().size());
  CHECK(lo.statistics().friction_sign_changes == 0);
  // And it never sticks: its last friction event is not the exact solver's slip- -> stick.
  const EventComparison c = compare_events(ex.events(), so.events());
  CHECK(c.missing >= 1);
}

TEST_CASE("a friction element that breaks away from rest goes on slipping, as the located BDF finds") {
  // A fuzz finding. J1 -clutch (T_f 3 N m, k 300)- J2 -lash (2 mrad)- J3, and a washer (T_f 0.5 N m, k 400)
  // from J2 to ground; at rest; on J1 a ramp from 0 to -10 N m over 10..30 ms (-500 N m/s). Stuck and at
  // rest, the washer holds the whole torque and breaks away when it reaches 0.5 N m: at 10 ms + 0.5/500 s
  // = 11 ms. Its slip starts from rest: the slip's witness sees no modal coordinate that is not zero, so
  // its value has no rounding scale to be shifted by, and its rate was -5e-15 rad/s^2 of rounding. That
  // ended the slip at the same instant, the breakaway fired again, the round trip merged away, and the run
  // repeated it until its scan cap (2e7 segments, 10 GB).
  const Scene sc = parse_scene(R"(
[[inertia]]
name = "J1"
J = 0.02
[[inertia]]
name = "J2"
J = 0.05
[[inertia]]
name = "J3"
J = 0.01
[[element]]
name = "clutch"
from = "J1"
to = "J2"
k = 300.0
c = 0.1
friction = 3.0
[[element]]
name = "lash"
from = "J2"
to = "J3"
k = 50000.0
clearance = 0.002
[[element]]
name = "washer"
from = "J2"
to = "ground"
k = 400.0
friction = 0.5
[[excitation]]
type = "ramp"
inertia = "J1"
Tm = 0.0
dTm = -10.0
ta = 0.010
tb = 0.03
[time]
t_end = 0.05
)",
                               "washer.toml");
  const Solution ex = simulate(sc.model, sc.excitation, sc.initial_state(), test::span(0.05));
  REQUIRE(ex.events().size() >= 2);
  CHECK(ex.events()[0].element == 2);
  CHECK(ex.events()[0].from == kStick);
  CHECK(ex.events()[0].to == kSlipNegative);
  CHECK(std::abs(ex.events()[0].t_s - 0.011) < 1e-15);
  CHECK(ex.events()[1].t_s > 0.0115);  // it slips on: nothing happens at the breakaway's instant
  for (const Segment& seg : ex.segments()) CHECK(seg.t_end_s > seg.t_begin_s);
  const BdfSolution bd = bdf(sc.model, sc.excitation, sc.initial_state(), 0.05, BdfEvents::located, 1e-10);
  const EventComparison c = compare_events(ex.events(), bd.events());
  CHECK(c.same_sequence());
  CHECK(c.max_time_error_s < 1e-8);
}

TEST_CASE("friction elements that change at one instant are resolved together: no slip that ends at once") {
  // A random friction scene (a differential test against the BDF): J1..J5 in a chain of three friction
  // elements and a lash, a washer from J4 to ground; a ramp on J3 from rest. At t = 70.27 ms the washer
  // sticks and e2 breaks away; taken one at a time, e1 broke away too, and with the others' changes its slip
  // decelerated at once (psi_ddot = -92 rad/s^2, not rounding), so it stuck again 2e-14 s later. Resolved
  // together, e1 holds at that instant and breaks away 1 ms later. Lifting that rate as if it were the
  // rounding of a breakaway's zero excess gave another run.
  const Scene sc = parse_scene(R"(
[[inertia]]
name = "J1"
J = 0.01
[[inertia]]
name = "J2"
J = 0.02
[[inertia]]
name = "J3"
J = 0.02
[[inertia]]
name = "J4"
J = 0.02
[[inertia]]
name = "J5"
J = 0.01
[[element]]
name = "e1"
from = "J1"
to = "J2"
k = 1000.0
c = 0.5
friction = 0.5
[[element]]
name = "e2"
from = "J2"
to = "J3"
k = 50000.0
c = 0.1
friction = 0.5
[[element]]
name = "e3"
from = "J3"
to = "J4"
k = 300.0
c = 0.05
friction = 3.0
[[element]]
name = "e4"
from = "J4"
to = "J5"
k = 300.0
clearance = 0.002
[[element]]
name = "g"
from = "J4"
to = "ground"
k = 1000.0
friction = 5.5
[[excitation]]
type = "ramp"
inertia = "J3"
Tm = 0.0
dTm = -10.0
ta = 0.01
tb = 0.03
)",
                               "chain.toml");
  const Solution ex = simulate(sc.model, sc.excitation, sc.initial_state(), test::span(0.1));
  const std::vector<Event>& ev = ex.events();
  // e1 (element 0) does not change at the instant the washer (element 4) sticks; it breaks away about 1 ms
  // later.
  const auto at = std::find_if(ev.begin(), ev.end(), [](const Event& e) { return e.element == 4 && e.to == kStick && e.t_s > 0.07; });
  REQUIRE(at != ev.end());
  std::vector<std::int8_t> e1_to;
  for (const Event& e : ev)
    if (e.element == 0 && e.t_s >= at->t_s && e.t_s < at->t_s + 1e-12) e1_to.push_back(e.to);
  CHECK(e1_to.empty());
  const auto next_e1 = std::find_if(at, ev.end(), [](const Event& e) { return e.element == 0; });
  REQUIRE(next_e1 != ev.end());
  CHECK(next_e1->to == kSlipPositive);
  CHECK(next_e1->t_s - at->t_s > 5e-4);
  // The located BDF resolves an instant one change at a time: it records e1's breakaway and its undoing
  // within 1e-12 s. Without that pair its events are the exact solver's.
  const BdfSolution bd = bdf(sc.model, sc.excitation, sc.initial_state(), 0.1, BdfEvents::located, 1e-10);
  std::vector<Event> reference;
  for (const Event& e : bd.events()) {
    const auto undone = std::find_if(reference.rbegin(), reference.rend(), [&](const Event& r) {
      return r.friction && e.friction && r.element == e.element && e.t_s - r.t_s < 1e-12 && r.from == e.to && r.to == e.from;
    });
    if (undone != reference.rend()) reference.erase(std::next(undone).base());
    else reference.push_back(e);
  }
  CHECK(reference.size() + 2 == bd.events().size());
  const EventComparison c = compare_events(ev, reference);
  CHECK(c.same_sequence());
  CHECK(c.max_time_error_s < 1e-6);  // the other run parted from this one by milliseconds
}

TEST_CASE("a clearance resting in contact without load stays decided when a friction element breaks away at its threshold") {
  // J1 on a spring-and-friction washer to ground (k 100, T_f 5.5 N m), J2 against J1 through a lash, in
  // contact and at rest with no load (the static state). The torque on J1 falls from 1 N m at 1000 N m/s from
  // t = 10 ms; stuck, the washer holds its change, and breaks away when that reaches 5.5 N m: t = 15.5 ms.
  // There J1's acceleration is the cancellation of the load and T_f, zero to rounding, and the lash's
  // rounding read as motion into and out of contact in turn until the event-storm cap. J1 leaves J2 (the
  // torque's slope decides at the third derivative): the lash opens at the breakaway. The located BDF
  // agrees from there on (it leaves contact at 3.9 ms already, by its own drift from the boundary).
  const Scene sc = parse_scene(R"(
[[inertia]]
name = "J1"
J = 0.01
[[inertia]]
name = "J2"
J = 0.02
[[element]]
name = "e1"
from = "J1"
to = "J2"
k = 50000.0
clearance = 0.005
[[element]]
name = "g"
from = "J1"
to = "ground"
k = 100.0
friction = 5.5
[[excitation]]
type = "ramp"
inertia = "J1"
Tm = 1.0
dTm = -10.0
ta = 0.01
tb = 0.02
)",
                               "rest.toml");
  const Solution ex = simulate(sc.model, sc.excitation, sc.initial_state(), test::span(0.1));
  const std::vector<Event>& ev = ex.events();
  REQUIRE(ev.size() > 2);
  CHECK(ev[0].element == 1);
  CHECK(ev[0].to == kSlipNegative);
  CHECK(std::abs(ev[0].t_s - 0.0155) < 1e-15);
  CHECK(ev[1].element == 0);
  CHECK(ev[1].from == 1);
  CHECK(ev[1].to == 0);
  CHECK(ev[1].t_s == ev[0].t_s);
  const BdfSolution bd = bdf(sc.model, sc.excitation, sc.initial_state(), 0.1, BdfEvents::located, 1e-12);
  REQUIRE(bd.events().size() > 2);
  CHECK(bd.events()[0].element == 0);  // its early opening
  const std::vector<Event> ex_after(ev.begin() + 2, ev.end()), bd_after(bd.events().begin() + 2, bd.events().end());
  const EventComparison c = compare_events(ex_after, bd_after);
  CHECK(c.same_sequence());
  CHECK(c.max_time_error_s < 1e-6);
}

TEST_CASE("located BDF with two elements stuck at once (a brake and a geared clutch) matches the exact solver") {
  // J1 braked to ground (T_f 0.8 N m) and joined to J2 by a clutch with ratio 2 (psi = th1 - 2 th2,
  // T_f 1.5 N m); J2-J3-ground springs. A tip-in to 4 N m on J1 and a tip-out to -3 N m: both stuck at
  // first (G has two columns), then the brake slips, the clutch slips, re-sticks, the brake reverses
  // (slip+ -> slip- at one instant) and the clutch breaks away backwards.
  Element clutch = test::friction_element("clutch", 0, 1, 0.0, 0.0, 1.5);
  clutch.ratio = 2.0;
  const auto m = std::make_shared<const Model>(
      std::vector<Inertia>{{"J1", 0.01}, {"J2", 0.05}, {"J3", 0.02}},
      std::vector<Element>{test::friction_element("brake", 0, kGround, 0.0, 0.0, 0.8), clutch,
                           test::friction_element("k23", 1, 2, 2000.0, 0.3, 0.0),
                           test::friction_element("k3", 2, kGround, 500.0, 0.1, 0.0)});
  const Excitation u({TorqueChannel{0, {{0.0, 0.0}, {0.1, 4.0}, {0.2, 4.0}, {0.3, -3.0}}}}, 3);
  const InitialState x0 = test::given({0.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
  const Solution ex = simulate(m, u, x0, test::span(0.5));
  REQUIRE(ex.events().size() == 5);
  CHECK(ex.events()[3].element == 0);
  CHECK(ex.events()[3].from == kSlipPositive);
  CHECK(ex.events()[3].to == kSlipNegative);
  const BdfSolution bd = bdf(m, u, x0, 0.5, BdfEvents::located, 1e-10);
  const TrajectoryComparison tc = compare_trajectories(ex, bd, 1e4);
  CHECK(tc.events.same_sequence());
  CHECK(tc.events.max_time_error_s < 1e-8);
  // The state bound of the header, 100 rtol |x|_max, with this run's own scales.
  double theta_max = 0.0, omega_max = 0.0;
  for (double t = 0.0; t <= 0.5; t += 1e-4) {
    theta_max = std::max(theta_max, ex.state(t).theta_rad.cwiseAbs().maxCoeff());
    omega_max = std::max(omega_max, ex.state(t).omega_rad_s.cwiseAbs().maxCoeff());
  }
  CHECK(tc.max_theta_error_rad < 100.0 * 1e-10 * theta_max);
  CHECK(tc.max_omega_error_rad_s < 100.0 * 1e-10 * omega_max);
}

namespace {

Scene driveline() { return load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml"); }

// The configuration the located BDF integrates with at each of its stored steps: the start's, with every
// event up to the step's time applied (a step stored at an event's instant is the state after it).
std::vector<Configuration> bdf_configurations(const Model& m, const Configuration& start, const BdfSolution& bd) {
  std::vector<Configuration> out;
  Configuration c = start;
  if (c.friction.empty() && !m.friction_elements().empty()) c.friction.assign(c.state.size(), kStick);
  std::size_t k = 0;
  for (double t : bd.times()) {
    for (; k < bd.events().size() && bd.events()[k].t_s <= t; ++k) {
      const Event& e = bd.events()[k];
      (e.friction ? c.friction : c.state)[static_cast<std::size_t>(e.element)] = e.to;
    }
    out.push_back(c);
  }
  return out;
}

double max_abs_theta(const Solution& ex) {
  double m = 0.0;
  for (double t = ex.t_begin(); t <= ex.t_end(); t += 1e-4) m = std::max(m, ex.state(t).theta_rad.cwiseAbs().maxCoeff());
  return m;
}

}  // namespace

// The driveline (doc/scenes/driveline.toml): ten inertias, three lashes, a two-stage clutch damper with a hard
// stop and friction that sticks and slips. At the paper's tolerance (rtol 1e-3, what `clunk simulate --compare`
// runs by default) the twists are resolved to about rtol times the chain's wind-up (17 rad), wider than the
// lashes, so the rattle's events differ; but every element must stay in the state the BDF integrates it
// with. A return through a boundary just crossed, while the redone step had left the state a step's error
// outside it, went unseen: the gearbox then stayed "in its lash" 9 rad past it and the engine spun away
// (theta 7.5 rad off at the end).
TEST_CASE("located BDF on the driveline at the paper's tolerance: every element stays in its state, theta within 100 rtol") {
  const Scene sc = driveline();
  const Model& m = *sc.model;
  const InitialState x0 = sc.initial_state();
  const Solution ex = simulate(sc);
  BdfOptions o;  // rtol 1e-3, atol 1e-6, hmax 4e-5 s: the paper's setting
  o.events = BdfEvents::located;
  const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, x0, sc.t_begin_s, sc.t_end_s, o);
  const std::vector<Configuration> cs = bdf_configurations(m, *x0.config, bd);
  // A witness on its boundary may lie within the twist's own error band, atol sum |g| + rtol |psi|, outside
  // its state (bdf.cpp); nothing may lie further out.
  double worst = 0.0;
  for (std::size_t k = 0; k < cs.size(); ++k)
    for (int e : m.nonlinear_elements()) {
      const double psi = m.twist(e, bd.states()[k].head(m.n_inertias()));
      const double band = m.twist_row(e).cwiseAbs().sum() * o.atol_value() + o.rtol * std::abs(psi);
      for (const BoundaryWitness& w : m.witnesses(e, cs[k].state[static_cast<std::size_t>(e)]))
        worst = std::min(worst, w.value(psi) + band);
    }
  CHECK(worst >= 0.0);
  const TrajectoryComparison tc = compare_trajectories(ex, bd, 1e4);
  CHECK(tc.max_theta_error_rad < 100.0 * o.rtol * max_abs_theta(ex));
}

// From rtol 1e-7 the located BDF gives every event of the exact solver on the driveline. At rtol 1e-8 (atol
// 1e-11) the state bound of the header is 100 rtol |theta|_max; a lash event is then off by at most the
// twist's error, sum |g| times that bound, over the twist rate at the crossing (the exact solver's); a
// friction event, whose witness moves from rest (psi_dot = 0 at a stick, lambda_dot at a breakaway), by no more
// than the neighbouring lash events allow it: their largest bound.
TEST_CASE("located BDF on the driveline at rtol 1e-8: the exact solver's events, times and final state") {
  const Scene sc = driveline();
  const Model& m = *sc.model;
  const Solution ex = simulate(sc);
  REQUIRE(ex.events().size() == 195);
  BdfOptions o;
  o.rtol = 1e-8;
  o.hmax_s = 1e-4;
  o.events = BdfEvents::located;
  const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), sc.t_begin_s, sc.t_end_s, o);
  REQUIRE(bd.events().size() == ex.events().size());
  const double theta_bound = 100.0 * o.rtol * max_abs_theta(ex);
  double lash_bound = 0.0;
  for (std::size_t i = 0; i < ex.events().size(); ++i) {
    const Event& a = ex.events()[i];
    const Event& b = bd.events()[i];
    CAPTURE(i);
    REQUIRE(a.element == b.element);
    REQUIRE(a.friction == b.friction);
    REQUIRE(a.from == b.from);
    REQUIRE(a.to == b.to);
    if (a.friction) continue;
    const double rate = std::abs(m.twist(a.element, ex.state(a.t_s).omega_rad_s));
    const double bound = m.twist_row(a.element).cwiseAbs().sum() * theta_bound / rate;
    CHECK(std::abs(a.t_s - b.t_s) <= bound);
    lash_bound = std::max(lash_bound, bound);
  }
  for (std::size_t i = 0; i < ex.events().size(); ++i)
    if (ex.events()[i].friction) CHECK(std::abs(ex.events()[i].t_s - bd.events()[i].t_s) <= lash_bound);
  const State end_ex = ex.state(sc.t_end_s), end_bd = bd.state(sc.t_end_s);
  CHECK((end_ex.theta_rad - end_bd.theta_rad).cwiseAbs().maxCoeff() <= theta_bound);
}
