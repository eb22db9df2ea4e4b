// The NVH outputs of a run (element torque extremes and overshoot, body jerk extremes, first impacts)
// against closed forms and against dense sampling of the exact solution.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "clunk/metrics/nvh.hpp"
#include "clunk/errors.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/scene/scene_writer.hpp"
#include "clunk/solver/simulate.hpp"
#include "helpers.hpp"

using namespace clunk;
using test::given;
using test::span;

namespace {

// The largest and smallest sampled whole torque of element e: n + 1 points over [t0, t1], and both sides
// of every event in it (a damped element's torque jumps there: a sample only approaches its one-sided limit).
std::pair<double, double> sampled_torque_range(const Solution& sol, int e, double t0, double t1, int n) {
  double hi = -INFINITY, lo = INFINITY;
  const auto take = [&](double t) {
    const double v = sol.element_torque(e, t);
    hi = std::max(hi, v);
    lo = std::min(lo, v);
  };
  for (int i = 0; i <= n; ++i) take(t0 + (t1 - t0) * i / n);
  for (const Event& ev : sol.events())
    if (ev.t_s > t0 && ev.t_s <= t1) {
      take(ev.t_s);
      take(std::nextafter(ev.t_s, -INFINITY));
    }
  return {hi, lo};
}

}  // namespace

TEST_CASE("two free inertias on an undamped spring under a step torque: torque and jerk extremes in closed form") {
  // J1 x'' = T - k x (x = theta1 - theta2), J2 theta2'' = k x. With mu = J1 J2 / (J1 + J2):
  // mu x'' + k x = T J2 / (J1 + J2), from rest x = x_s (1 - cos w t), x_s = T J2 / ((J1 + J2) k), w = sqrt(k / mu).
  // Spring torque k x: peak 2 T J2 / (J1 + J2) at t = pi / w, minimum 0 at t = 0.
  // Jerks: theta2''' = k x' / J2 = T w sin(w t) / (J1 + J2); theta1''' = -k x' / J1 = -(J2 / J1) theta2'''.
  const double J1 = 0.3, J2 = 0.1, k = 2000.0, T = 50.0;
  const double mu = J1 * J2 / (J1 + J2), w = std::sqrt(k / mu), period = 2.0 * std::numbers::pi / w;
  const Model m({{"J1", J1}, {"J2", J2}}, {{"k12", 0, 1, k, 0.0, 0.0}});
  const Excitation step({TorqueChannel{0, {{0.0, T}}}}, 2);
  const double t_end = 1.1 * period;  // one maximum and one minimum of each: their times are unique
  const Solution sol = simulate(m, step, given({0.0, 0.0}, {0.0, 0.0}), span(t_end));
  const NvhSummary s = nvh_summary(sol);
  REQUIRE(s.elements.size() == 1);
  const ElementTorqueExtremes& x = s.elements[0];
  const double peak = 2.0 * T * J2 / (J1 + J2);
  CHECK(x.exact);
  CHECK(x.max_N_m == doctest::Approx(peak).epsilon(1e-10));
  CHECK(x.t_max_s == doctest::Approx(period / 2).epsilon(1e-7));
  CHECK(std::abs(x.min_N_m) < 1e-9 * peak);
  const double final_value = T * J2 / (J1 + J2) * (1.0 - std::cos(w * t_end));
  CHECK(x.final_N_m == doctest::Approx(final_value).epsilon(1e-10));
  CHECK(x.overshoot_N_m == doctest::Approx(peak - final_value).epsilon(1e-9));
  CHECK(x.undershoot_N_m == doctest::Approx(final_value - x.min_N_m).epsilon(1e-12));
  REQUIRE(s.bodies.size() == 2);
  const double j2 = T * w / (J1 + J2), j1 = j2 * J2 / J1;
  CHECK(s.bodies[1].max_rad_s3 == doctest::Approx(j2).epsilon(1e-10));
  CHECK(s.bodies[1].t_max_s == doctest::Approx(period / 4).epsilon(1e-7));
  CHECK(s.bodies[1].min_rad_s3 == doctest::Approx(-j2).epsilon(1e-10));
  CHECK(s.bodies[1].t_min_s == doctest::Approx(3 * period / 4).epsilon(1e-7));
  CHECK(s.bodies[0].max_rad_s3 == doctest::Approx(j1).epsilon(1e-10));
  CHECK(s.bodies[0].t_max_s == doctest::Approx(3 * period / 4).epsilon(1e-7));
  CHECK(s.bodies[0].min_rad_s3 == doctest::Approx(-j1).epsilon(1e-10));
  // The jerk is the derivative of alpha: a central difference at the peak agrees to its truncation error.
  const double h = 1e-6 * period, tp = s.bodies[1].t_max_s;
  CHECK((sol.state(tp + h).alpha_rad_s2(1) - sol.state(tp - h).alpha_rad_s2(1)) / (2 * h) ==
        doctest::Approx(j2).epsilon(1e-6));
  CHECK(s.first_impacts.empty());
}

TEST_CASE("one inertia against a damped clearance: first impact in closed form, torque extremes against dense sampling") {
  // No damper in the gap: from rest at the gap's middle under T, theta = T t^2 / (2 J) reaches delta / 2 at
  // t = sqrt(delta J / T). The damper then makes the torque jump at each contact change.
  const double J = 0.02, k = 5e4, c = 4.0, delta = 0.01, T = 20.0;
  const auto m = test::oscillator(J, k, c, delta, false);
  const Excitation step({TorqueChannel{0, {{0.0, T}}}}, 1);
  const double t_end = 0.2;
  const Solution sol = simulate(m, step, given({0.0}, {0.0}), span(t_end));
  const NvhSummary s = nvh_summary(sol);
  REQUIRE(s.first_impacts.size() == 1);
  REQUIRE(s.first_impacts[0].t_s);
  CHECK(*s.first_impacts[0].t_s == doctest::Approx(std::sqrt(delta * J / T)).epsilon(1e-11));
  CHECK(s.first_impacts[0].side == 1);
  // The event list's first gap -> contact event.
  bool seen = false;
  for (const Event& e : sol.events())
    if (!seen && e.from == 0 && e.to != 0) {
      CHECK(e.t_s == *s.first_impacts[0].t_s);
      seen = true;
    }
  CHECK(seen);
  const ElementTorqueExtremes& x = s.elements[0];
  REQUIRE(x.exact);
  // Every sample lies within the certificate (1e-12 of the scale) of the extremes, and a fine sample
  // around each extreme's time reaches it to 1e-9.
  const auto [hi, lo] = sampled_torque_range(sol, 0, 0.0, t_end, 200000);
  const double scale = std::max(std::abs(hi), std::abs(lo)), eps = 1e-12 * scale;
  CHECK(x.max_N_m >= hi - eps);
  CHECK(x.min_N_m <= lo + eps);
  const double win = 1e-5;
  const auto near_max = sampled_torque_range(sol, 0, std::max(0.0, x.t_max_s - win), std::min(t_end, x.t_max_s + win), 20000);
  const auto near_min = sampled_torque_range(sol, 0, std::max(0.0, x.t_min_s - win), std::min(t_end, x.t_min_s + win), 20000);
  CHECK(std::abs(x.max_N_m - std::max(hi, near_max.first)) <= 1e-9 * scale);
  CHECK(std::abs(x.min_N_m - std::min(lo, near_min.second)) <= 1e-9 * scale);
  CHECK(x.max_N_m > T);  // an impact overshoots the static torque T
  CHECK(x.overshoot_N_m == doctest::Approx(x.max_N_m - sol.element_torque(0, t_end)).epsilon(1e-15));
}

TEST_CASE("the paper scene: every element's certified torque extremes bound a dense sample and are reached") {
  const Scene sc = paper_scene();
  const Solution sol = test::run_scene(sc);
  const NvhSummary s = nvh_summary(sol);
  REQUIRE(static_cast<int>(s.elements.size()) == sc.model->n_elements());
  for (const ElementTorqueExtremes& x : s.elements) {
    CAPTURE(x.element);
    if (!x.exact) continue;
    const auto [hi, lo] = sampled_torque_range(sol, x.element, sol.t_begin(), sol.t_end(), 100000);
    const double scale = std::max(std::abs(hi), std::abs(lo)), eps = 1e-12 * scale;
    CHECK(x.max_N_m >= hi - eps);
    CHECK(x.min_N_m <= lo + eps);
    // The extremes are values the torque takes at their times (either side of an event there).
    const auto taken = [&](double t, double v) {
      return std::min(std::abs(sol.element_torque(x.element, t) - v),
                      std::abs(sol.element_torque(x.element, std::max(sol.t_begin(), std::nextafter(t, -INFINITY))) - v)) <= 1e-9 * scale;
    };
    CHECK(taken(x.t_max_s, x.max_N_m));
    CHECK(taken(x.t_min_s, x.min_N_m));
  }
  for (const FirstImpact& f : s.first_impacts) {
    CAPTURE(f.element);
    for (const Event& e : sol.events())
      if (e.element == f.element && e.from == 0 && e.to != 0) {
        REQUIRE(f.t_s);
        CHECK(*f.t_s == e.t_s);
        break;
      }
  }
}

namespace {

// Two free inertias (engine, car) on an undamped spring under a step torque on the engine, with a vehicle.
std::string vehicle_scene(const std::string& vehicle_table) {
  return "[[inertia]]\nname = \"engine\"\nJ = 0.3\n[[inertia]]\nname = \"car\"\nJ = 0.1\n"
         "[[element]]\nname = \"k12\"\nfrom = \"engine\"\nto = \"car\"\nk = 2000.0\n"
         "[excitation]\ntype = \"table\"\ninertia = \"engine\"\nt = [0.0]\ntorque = [50.0]\n"
         "[initial]\ntype = \"given\"\ntheta = [0.0, 0.0]\nomega = [0.0, 0.0]\n[time]\nt_end = 0.04\n" +
         vehicle_table;
}

}  // namespace

TEST_CASE("[vehicle]: the car's longitudinal acceleration and jerk are r alpha and r jerk in closed form") {
  // As the two-inertia case above: alpha_car = k x / J2 = T / (J1 + J2) (1 - cos w t), peak 2 T / (J1 + J2)
  // at half the period; jerk_car = T w sin(w t) / (J1 + J2). t_end = 1.04 periods: one maximum of each.
  const double J1 = 0.3, J2 = 0.1, k = 2000.0, T = 50.0, r = 0.3;
  const double w = std::sqrt(k * (J1 + J2) / (J1 * J2)), period = 2.0 * std::numbers::pi / w;
  const Scene sc = parse_scene(vehicle_scene("[vehicle]\nbody = \"car\"\nwheel_radius = 0.3\n"), "v.toml");
  REQUIRE(sc.vehicle);
  CHECK(sc.vehicle->body == 1);
  CHECK(sc.vehicle->wheel_radius_m == 0.3);
  CHECK(parse_scene(scene_to_toml(sc), "again.toml").vehicle->wheel_radius_m == 0.3);  // the writer keeps it
  const Solution sol = test::run_scene(sc);
  const VehicleExtremes v = vehicle_extremes(sol, sc.vehicle->body, sc.vehicle->wheel_radius_m);
  CHECK(v.accel_max_m_s2 == doctest::Approx(r * 2.0 * T / (J1 + J2)).epsilon(1e-10));
  CHECK(v.t_accel_max_s == doctest::Approx(period / 2).epsilon(1e-7));
  CHECK(std::abs(v.accel_min_m_s2) < 1e-9 * v.accel_max_m_s2);
  CHECK(v.jerk_max_m_s3 == doctest::Approx(r * T * w / (J1 + J2)).epsilon(1e-10));
  CHECK(v.t_jerk_max_s == doctest::Approx(period / 4).epsilon(1e-7));
  CHECK(v.jerk_min_m_s3 == doctest::Approx(-r * T * w / (J1 + J2)).epsilon(1e-10));
  CHECK_THROWS_AS(vehicle_extremes(sol, 2, r), std::invalid_argument);
  CHECK_THROWS_AS(vehicle_extremes(sol, 1, 0.0), std::invalid_argument);
}

TEST_CASE("[vehicle]: an unknown body or a wheel radius not finite and > 0 is one error naming the file and field") {
  const auto message = [](const std::string& table) {
    try {
      parse_scene(vehicle_scene(table), "v.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(message("[vehicle]\nbody = \"truck\"\nwheel_radius = 0.3\n") == "v.toml: vehicle.body: names no inertia: 'truck'");
  CHECK(message("[vehicle]\nbody = \"car\"\nwheel_radius = 0.0\n") == "v.toml: vehicle.wheel_radius: must be > 0 (m)");
  CHECK(message("[vehicle]\nbody = \"car\"\nwheel_radius = -0.3\n") == "v.toml: vehicle.wheel_radius: must be > 0 (m)");
  CHECK(message("[vehicle]\nbody = \"car\"\nwheel_radius = 1e308\n") == "v.toml: vehicle.wheel_radius: must be <= 100 (m)");
  CHECK(message("[vehicle]\nbody = \"car\"\nwheel_radius = nan\n") == "v.toml: vehicle.wheel_radius: must be finite");
  CHECK(message("[vehicle]\nbody = \"car\"\nwheel_radius = inf\n") == "v.toml: vehicle.wheel_radius: must be finite");
  CHECK(message("[vehicle]\nbody = \"car\"\n") == "v.toml: vehicle.wheel_radius: is required");
  CHECK(message("[vehicle]\nwheel_radius = 0.3\n") == "v.toml: vehicle.body: is required");
  CHECK(message("[vehicle]\nbody = \"car\"\nwheel_radius = 0.3\nmass = 1500\n") == "v.toml: vehicle.mass: unknown key");
  CHECK(message("[[vehicle]]\nbody = \"car\"\n") == "v.toml: vehicle: must be a table");
}

TEST_CASE("a friction element that slips throughout: its whole torque's extremes include T_f, in closed form") {
  // One inertia on a spring k with friction T_f to ground, no torque, from theta = 0 at omega0 > 0: slip+
  // while theta' > 0, J theta'' = -k theta - T_f: theta = -(T_f / k)(1 - cos w t) + (omega0 / w) sin w t,
  // rising until tan w t = omega0 k / (T_f w). Over half that time the whole torque k theta + T_f rises:
  // its minimum is T_f at t = 0 (not 0: the friction part is in it), its maximum the final value.
  const double J = 0.05, k = 800.0, Tf = 6.0, omega0 = 3.0;
  const double w = std::sqrt(k / J), t_stop = std::atan(omega0 * k / (Tf * w)) / w, t_end = 0.5 * t_stop;
  const Model m({{"J", J}}, {test::friction_element("f", 0, kGround, k, 0.0, Tf)});
  const Solution sol = simulate(m, Excitation({}, 1), given({0.0}, {omega0}), span(t_end));
  REQUIRE(sol.events().empty());
  const ElementTorqueExtremes x = element_torque_extremes(sol, 0);
  REQUIRE(x.exact);
  const double theta_end = -(Tf / k) * (1.0 - std::cos(w * t_end)) + (omega0 / w) * std::sin(w * t_end);
  CHECK(x.min_N_m == doctest::Approx(Tf).epsilon(1e-12));
  CHECK(x.t_min_s == 0.0);
  CHECK(x.max_N_m == doctest::Approx(k * theta_end + Tf).epsilon(1e-10));
  CHECK(x.t_max_s == doctest::Approx(t_end).epsilon(1e-12));
  CHECK(std::abs(x.overshoot_N_m) <= 1e-12 * x.max_N_m);
  // A run long enough to stick at the turning point has no certified extremes, and says so.
  const Solution longer = simulate(m, Excitation({}, 1), given({0.0}, {omega0}), span(4.0 * t_stop));
  CHECK_FALSE(element_torque_extremes(longer, 0).exact);
}
