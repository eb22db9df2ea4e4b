// Impulsive-source metrics against closed forms, and the paper's map results (Q1 pattern, Table 4).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/metrics/signals_internal.hpp"
#include "clunk/scene/parameters.hpp"
#include "helpers.hpp"

using namespace clunk;
using test::given;
using test::span;

TEST_CASE("Q7 window (eq 17): weight 1 up to tp + tw1, 0.1 at tp + tw1 + tw2") {
  const Window w{0.002, 0.003};
  CHECK(w.weight(-1e-9) == 0.0);
  CHECK(w.weight(0.0) == 1.0);
  CHECK(w.weight(0.0019) == 1.0);
  CHECK(w.weight(0.002) == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(w.weight(0.005) == doctest::Approx(0.1).epsilon(1e-14));
  CHECK(w.xi_per_s() < 0.0);
  std::string err;
  CHECK(!Window{0.0, 0.002}.IsValid(&err));
  CHECK(err == "tw1 = 0. Violated constraint: tw1 > 0");
}

TEST_CASE("Q7 quadrature on an exact solution against the closed form of the windowed integral") {
  // Linear undamped oscillator theta = A cos(w t): theta'' = -A w^2 cos(w t).
  const double J = 0.01, k = 4e4, A = 1e-3, w = std::sqrt(k / J);
  const auto m = test::oscillator(J, k, 0.0, 0.0);
  const Solution sol = simulate(m, Excitation({}, 1), given({A}, {0.0}), span(0.02));
  const Window win{0.002, 0.002};
  const double tp = 0.001;
  const double q7 = windowed_mean_square(sol, [&](std::size_t s, double t) { return sol.state_in(s, t).alpha_rad_s2(0); }, tp, win);
  // (A w^2)^2 / T [ int_tp^{tp+tw1} cos^2 + int_{tp+tw1}^{tp+T} cos^2(w t) e^{2 xi (t - tp - tw1)} ]
  // with cos^2 = (1 + cos 2wt)/2 and int e^{a t} cos(b t) = e^{a t}(a cos bt + b sin bt)/(a^2 + b^2).
  const double T = win.tw1_s + win.tw2_s, xi = win.xi_per_s(), t1 = tp + win.tw1_s, t2 = tp + T;
  const auto F = [&](double a, double b, double t) { return std::exp(a * t) * (a * std::cos(b * t) + b * std::sin(b * t)) / (a * a + b * b); };
  const double part1 = 0.5 * (t1 - tp) + (std::sin(2 * w * t1) - std::sin(2 * w * tp)) / (4 * w);
  const double a = 2 * xi, shift = std::exp(-a * t1);
  const double part2 = 0.5 * shift * ((std::exp(a * t2) - std::exp(a * t1)) / a + F(a, 2 * w, t2) - F(a, 2 * w, t1));
  const double expect = std::pow(A * w * w, 2) * (part1 + part2) / T;
  CHECK(q7 == doctest::Approx(expect).epsilon(1e-9));
  // The closed form over mode pairs (impact_metrics' Q7) against the same integral.
  CHECK(windowed_mean_square_acceleration(sol, 0, tp, win) == doctest::Approx(expect).epsilon(1e-12));
}

TEST_CASE("Q7 in closed form agrees with adaptive quadrature at every impact of the paper's map and the driveline") {
  // Two independent methods on the same exact segments: pair sums of exponential integrals, and GSL's
  // adaptive Gauss-Kronrod on the evaluated acceleration (epsrel 1e-11). Every impact of the clearance,
  // labelled or not, with the scene's own element, body and window.
  std::vector<Scene> scenes;
  const MapGrid g = paper_map_grid();
  for (double Tm : g.Tm_N_m)
    for (double r : g.ratios) scenes.push_back(paper_scene().with_ramp(Tm, -r * Tm));
  scenes.push_back(load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml"));
  int checked = 0, checked_driveline = 0;
  double worst = 0.0;
  for (const Scene& sc : scenes) {
    const Solution sol = test::run_scene(sc);
    ImpactOptions io;
    io.element = sc.metrics.element.value_or(1);  // the paper scene names none: k23 and J3, the defaults
    const int body = sc.metrics.body.value_or(2);
    const Window win{sc.metrics.tw1_s, sc.metrics.tw2_s};
    for (const Impact& im : analyse_impacts(sol, io).impacts) {
      const double quad = windowed_mean_square(
          sol, [&](std::size_t s, double t) { return sol.state_in(s, t).alpha_rad_s2(body); }, im.t_s, win);
      const double closed = windowed_mean_square_acceleration(sol, body, im.t_s, win);
      worst = std::max(worst, std::abs(closed - quad) / quad);
      ++checked;
      if (&sc == &scenes.back()) ++checked_driveline;
    }
  }
  CHECK(checked > 1000);
  CHECK(checked_driveline > 0);
  CHECK(worst < 1e-10);
}

TEST_CASE("the certified minimum of a twist against a damped oscillator's closed form and a dense grid") {
  // theta = e^{-z w t} (A cos(wd t) + B sin(wd t)), started at theta = A, theta_dot = 0: the first minimum
  // is at wd t = pi, theta = -A e^{-z w pi / wd}.
  const double J = 0.01, k = 4e4, c = 0.4, A = 1e-3, w = std::sqrt(k / J), z = c / (2 * std::sqrt(k * J));
  const double wd = w * std::sqrt(1 - z * z);
  const auto m = test::oscillator(J, k, c, 0.0);
  const Solution sol = simulate(m, Excitation({}, 1), given({A}, {0.0}), span(0.02));
  const Quantity q{Quantity::Kind::twist, 0};
  const double t_min = std::numbers::pi / wd;
  CHECK(certified_minimum(sol, q, 1.0, 0.0, 1.5 * t_min, 1e-15) ==
        doctest::Approx(-A * std::exp(-z * w * t_min)).epsilon(1e-12));
  // Over a window that stops before the minimum, the minimum is the end value; the maximum (-min of -theta)
  // over the first period is the start value A.
  CHECK(certified_minimum(sol, q, 1.0, 0.0, 0.5 * t_min, 1e-15) == doctest::Approx(sol.twist(0, 0.5 * t_min)).epsilon(1e-14));
  CHECK(certified_minimum(sol, q, -1.0, 0.0, 2.0 * t_min, 1e-15) == doctest::Approx(-A).epsilon(1e-14));
  // Against a dense grid over many periods: never above the grid's minimum, and within the grid's own
  // resolution (|theta''| h^2 / 8 <= A w^2 h^2 / 8) of it.
  const double t1 = 0.02, h = t1 / 20000;
  double grid = sol.twist(0, 0.0);
  for (int i = 1; i <= 20000; ++i) grid = std::min(grid, sol.twist(0, i * h));
  const double cert = certified_minimum(sol, q, 1.0, 0.0, t1, 1e-15);
  CHECK(cert <= grid + 1e-18);
  CHECK(grid - cert <= A * w * w * h * h / 8);
}

namespace {
// Checks a run with its gap visits of element e measured by the scan against the same run without: the
// segments and events the same, bit for bit; each measured visit depth within the certificate's 1e-12 delta
// (plus the reference's 1e-15 delta) of certified_minimum over the visit; every other field NaN. Returns
// the number of depths checked.
int check_measured_visits(const Scene& sc, int e) {
  SimulationOptions plain_opt;
  plain_opt.t_begin_s = sc.t_begin_s;
  plain_opt.t_end_s = sc.t_end_s;
  SimulationOptions measured_opt = plain_opt;
  measured_opt.visit_depth_element = e;
  const Solution plain = simulate(sc.model, sc.excitation, sc.initial_state(), plain_opt);
  const Solution measured = simulate(sc.model, sc.excitation, sc.initial_state(), measured_opt);
  REQUIRE(measured.segments().size() == plain.segments().size());
  for (std::size_t i = 0; i < plain.segments().size(); ++i) {
    CHECK(measured.segments()[i].t_begin_s == plain.segments()[i].t_begin_s);
    CHECK(measured.segments()[i].t_end_s == plain.segments()[i].t_end_s);
  }
  REQUIRE(measured.events().size() == plain.events().size());
  // The summary counts the event search's work alone.
  CHECK(measured.summary().evaluations == plain.summary().evaluations);
  CHECK(measured.summary().root_iterations == plain.summary().root_iterations);
  CHECK(measured.summary().scan_intervals == plain.summary().scan_intervals);
  CHECK(measured.summary().unresolved_tangencies == plain.summary().unresolved_tangencies);
  const double delta = sc.model->element(e).clearance_rad;
  int checked = 0;
  std::int8_t side = 0;  // the side the current visit of e entered from (0: none yet, or the centre)
  double entry = 0.0;
  for (std::size_t i = 0; i < plain.events().size(); ++i) {
    const Event& a = plain.events()[i];
    const Event& b = measured.events()[i];
    CHECK(b.t_s == a.t_s);
    CHECK((b.element == a.element && b.from == a.from && b.to == a.to && b.friction == a.friction));
    CHECK(std::isnan(a.visit_extreme_rad));
    const bool exit = b.element == e && !b.friction && b.from == 0;
    if (exit && side != 0 && b.t_s > entry) {
      REQUIRE(std::isfinite(b.visit_extreme_rad));
      const double ref = certified_minimum(plain, {Quantity::Kind::twist, e}, side, entry, b.t_s, 1e-15 * delta);
      CHECK(std::abs(b.visit_extreme_rad - ref) <= 1e-12 * delta + 1e-15 * delta);
      ++checked;
    } else {
      CHECK(std::isnan(b.visit_extreme_rad));
    }
    if (exit) side = 0;
    if (b.element == e && !b.friction && b.to == 0) {
      side = b.from;
      entry = b.t_s;
    }
  }
  // The impact analysis reads the measured depths, or searches them itself: the same depths either way.
  ImpactOptions io;
  io.element = e;
  const ImpactAnalysis x = analyse_impacts(plain, io), y = analyse_impacts(measured, io);
  REQUIRE(x.impacts.size() == y.impacts.size());
  for (std::size_t i = 0; i < x.impacts.size(); ++i)
    CHECK(std::abs(x.impacts[i].depth_fraction - y.impacts[i].depth_fraction) <= 2e-12);
  CHECK(x.Q1 == y.Q1);
  return checked;
}
}  // namespace

TEST_CASE("gap depths measured by the solver's scan: the same run, and each depth as certified_minimum finds it") {
  const Scene paper = paper_scene();
  const MapGrid g = paper_map_grid();
  int checked = 0;
  for (double Tm : {g.Tm_N_m.front(), g.Tm_N_m.back()})
    for (double r : g.ratios) checked += check_measured_visits(paper.with_ramp(Tm, -r * Tm), 1);
  CHECK(checked > 100);  // the map's rebounds: a test over a handful would prove little
  // Two clearances, each measured in turn while the other's visits stay unmeasured.
  const Scene two = with_parameters(paper, {{"element.k45.clearance", 0.005}});
  CHECK(check_measured_visits(two, 1) > 0);
  CHECK(check_measured_visits(two, 3) > 0);
  // Only a clearance can be measured.
  SimulationOptions o;
  o.visit_depth_element = 0;  // k12: no clearance
  CHECK_THROWS_AS(simulate(paper.model, paper.excitation, paper.initial_state(), o), InputError);
  o.visit_depth_element = -2;
  CHECK_THROWS_AS(simulate(paper.model, paper.excitation, paper.initial_state(), o), InputError);
}

TEST_CASE("first extrema of a speed, an acceleration and a twist against a damped oscillator's closed form") {
  // theta = A e^{-s t} (cos(wd t) + (s/wd) sin(wd t)), s = z w, started at rest at A: theta_dot =
  // -A (w^2/wd) e^{-s t} sin(wd t). Its extrema (theta_ddot = 0) are at tan(wd t) = wd/s, those of
  // theta_ddot (jerk = 0) at tan(wd t) = 2 s wd/(s^2 - wd^2), those of theta at wd t = pi.
  const double J = 0.01, k = 4e4, c = 0.4, A = 1e-3, w = std::sqrt(k / J), z = c / (2 * std::sqrt(k * J));
  const double wd = w * std::sqrt(1 - z * z), s = z * w, pi = std::numbers::pi;
  const auto m = test::oscillator(J, k, c, 0.0);
  const Solution sol = simulate(m, Excitation({}, 1), given({A}, {0.0}), span(0.02));
  const Quantity omega{Quantity::Kind::omega, 0}, alpha{Quantity::Kind::alpha, 0}, twist{Quantity::Kind::twist, 0};
  const double t_w = std::atan(wd / s) / wd;  // theta_dot's first extremum: a minimum (theta_ddot - to +)
  int sign = 0;
  const auto e = first_extremum(sol, omega, 0.0, 0.02, 0, &sign);
  REQUIRE(e);
  CHECK(std::abs(*e - t_w) <= 1e-12);
  CHECK(sign == -1);
  // A maximum is asked for: the minimum is passed over, and the next extremum, half a period later, is it.
  const auto e_max = first_extremum(sol, omega, 0.0, 0.02, +1, &sign);
  REQUIRE(e_max);
  CHECK(std::abs(*e_max - (t_w + pi / wd)) <= 1e-12);
  CHECK(sign == +1);
  // theta_ddot starts at its minimum -A w^2 and rises: its first extremum is the maximum at
  // wd t = pi + atan(2 s wd / (s^2 - wd^2)) (the angle in (pi/2, pi) for light damping).
  const double t_a = (pi + std::atan(2 * s * wd / (s * s - wd * wd))) / wd;
  const auto ea = first_extremum(sol, alpha, 0.0, 0.02, +1, &sign);
  REQUIRE(ea);
  CHECK(std::abs(*ea - t_a) <= 1e-12);
  const auto et = first_extremum(sol, twist, 1e-6, 0.02, -1, &sign);  // theta falls from A: its minimum
  REQUIRE(et);
  CHECK(std::abs(*et - pi / wd) <= 1e-12);
  // None in a window that ends before the first one.
  CHECK(!first_extremum(sol, omega, 0.0, 0.9 * t_w, 0));
  // The certified extrema of theta_ddot = -A (w^2/wd) e^{-s t} (wd cos(wd t) - s sin(wd t)) over its first
  // period: the minimum -A w^2 at the start, the maximum at t_a.
  const auto accel = [&](double t) { return -A * (w * w / wd) * std::exp(-s * t) * (wd * std::cos(wd * t) - s * std::sin(wd * t)); };
  const double T = 2 * pi / wd;
  CHECK(certified_minimum(sol, alpha, 1.0, 0.0, T, 1e-12) == doctest::Approx(-A * w * w).epsilon(1e-12));
  CHECK(-certified_minimum(sol, alpha, -1.0, 0.0, T, 1e-12) == doctest::Approx(accel(t_a)).epsilon(1e-12));
}

TEST_CASE("a quantity by its row (StateRowCache::value) is the whole state's, on the paper scene and the driveline") {
  // Two ways to the same number: Re(p c(tau)) + k0 + k1 tau with the rows the peak searches use, and the
  // state reconstructed in physical coordinates (Solution::state, Model::element_torque). Every segment's
  // start (the right limit, as Solution::state), middle and end, every inertia's speed and acceleration,
  // every element's twist and torque (the driveline: gear ratios, a rigid mode, friction, whose stuck
  // torque the row leaves out). Within 1e-12 of the largest of the quantity and the terms either path
  // sums (after a few radians of rotation a stiff element's twist is a difference of large angles, each
  // a sum of modes of which the rigid one grows with the angle; its torque multiplies that by the slope).
  std::vector<Scene> scenes;
  scenes.push_back(paper_scene());
  scenes.push_back(load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/driveline.toml"));
  for (const Scene& sc : scenes) {
    const Solution sol = test::run_scene(sc);
    const Model& m = sol.model();
    StateRowCache rows;
    std::vector<Quantity> qs;
    for (int i = 0; i < m.n_inertias(); ++i) {
      qs.push_back({Quantity::Kind::omega, i});
      qs.push_back({Quantity::Kind::alpha, i});
    }
    for (int e = 0; e < m.n_elements(); ++e) {
      qs.push_back({Quantity::Kind::twist, e});
      qs.push_back({Quantity::Kind::element_torque, e});
    }
    std::vector<double> times;
    for (const Segment& sg : sol.segments()) {
      times.push_back(sg.t_begin_s);
      times.push_back(0.5 * (sg.t_begin_s + sg.t_end_s));
    }
    times.push_back(sol.segments().back().t_end_s);
    // The quantity from the whole state, and the rounding of each path at t.
    const auto compare = [&](const Quantity& q, double t, double& rounding) {
      const State st = sol.state(t);
      const std::size_t k = sol.segment_index(t);
      const Segment& sg = sol.segments()[k];
      const SpectralPropagator& prop = *sg.propagator;
      Eigen::VectorXcd c, cd;
      prop.evaluate(sg.coeffs, t - sg.t_begin_s, c, cd);
      // The reconstruction's terms: each coordinate x_i = Re sum_j V_ij c_j sums |V_ij c_j|, mode by mode.
      const int n = m.n_inertias();
      Eigen::VectorXd bound = Eigen::VectorXd::Zero(2 * n);
      for (Eigen::Index j = 0; j < c.size(); ++j) {
        Eigen::VectorXcd one = Eigen::VectorXcd::Zero(c.size());
        one(j) = c(j);
        bound += prop.reconstruct(one).cwiseAbs();
      }
      // The row's: sum |p_j c_j| and its constants.
      Eigen::RowVectorXcd p;
      double k0 = 0.0, k1 = 0.0;
      rows.state_row(sol, q, k, false, p, k0, k1);
      double modal = std::abs(k0) + std::abs(k1 * (t - sg.t_begin_s));
      for (Eigen::Index j = 0; j < p.size(); ++j) modal += std::abs(p(j)) * std::abs(c(j));
      double a = 0.0, phys = 0.0;
      if (q.kind == Quantity::Kind::omega || q.kind == Quantity::Kind::alpha) {
        a = q.kind == Quantity::Kind::omega ? st.omega_rad_s(q.index) : st.alpha_rad_s2(q.index);
        phys = std::abs(a);
      } else {
        double angles = 0.0, speeds = 0.0;
        for (const TwistTerm& g : m.terms(q.index)) {
          angles += std::abs(g.gain) * bound(g.inertia);
          speeds += std::abs(g.gain) * prop.w0() * bound(n + g.inertia);
        }
        if (q.kind == Quantity::Kind::twist) {
          a = m.twist(q.index, st.theta_rad);
          phys = angles;
        } else {
          const Piece& pc = m.piece(q.index, prop.config().state[static_cast<std::size_t>(q.index)]);
          a = sol.element_torque(q.index, t) - sol.friction_torque(q.index, t);
          phys = std::abs(pc.slope_N_m_per_rad) * (angles + std::abs(pc.anchor_rad)) + std::abs(pc.torque_N_m) +
                 std::abs(pc.damping_N_m_s_per_rad) * speeds;
        }
      }
      rounding = phys + modal;
      return std::abs(a - rows.value(sol, q, t));
    };
    for (const Quantity& q : qs) {
      double scale = 0.0, rounding = 0.0, worst = 0.0;
      for (double t : times) {
        double r = 0.0;
        worst = std::max(worst, compare(q, t, r));
        rounding = std::max(rounding, r);
        scale = std::max(scale, std::abs(rows.value(sol, q, t)));
      }
      INFO("kind " << static_cast<int>(q.kind) << " index " << q.index << " scale " << scale << " rounding " << rounding);
      CHECK(worst <= 1e-12 * std::max(scale, rounding));
    }
  }
}

TEST_CASE("metrics at a one-DOF impact: Q2, Q4, Q5 and Q7 in closed form") {
  // Body J on a contact spring to ground (element from J to ground, so J is the element's 'a' side);
  // free flight at v into the +delta/2 boundary: in contact theta - delta/2 = (v/w) sin(w s).
  const double J = 0.01, k = 4e4, v = 0.6, delta = 0.05, w = std::sqrt(k / J);
  const auto m = test::oscillator(J, k, 0.0, delta);
  const Solution sol = simulate(m, Excitation({}, 1), given({0.0}, {v}), span(0.06));
  ImpactOptions io;
  io.element = 0;
  const ImpactAnalysis a = analyse_impacts(sol, io);
  REQUIRE(!a.impacts.empty());
  const Impact& im = a.impacts.front();
  CHECK(im.kind == ImpactKind::primary);  // the run started in the gap: the first exit counts as primary
  CHECK(im.side == 1);
  MetricOptions mo;
  mo.element = 0;
  mo.body = 0;
  const double t_exit = im.t_s + std::numbers::pi / w;
  const ImpactMetrics r = impact_metrics(sol, im, contact_end(sol, im, 0), mo);
  CHECK(r.Q2 == doctest::Approx(0.5 * J * v * v).epsilon(1e-12));
  CHECK(std::abs(r.Q3) < 1e-9);
  // Q4: the contact pushes J back (sense -1) until theta'' returns to 0 exactly at the exit (theta_dot = -v).
  CHECK(r.t_peak_Q4_s == doctest::Approx(t_exit).epsilon(1e-12));
  CHECK(r.Q4 == doctest::Approx(-2 * v).epsilon(1e-9));
  // Q5: T = k (theta - delta/2) peaks at a quarter period: k v / w.
  CHECK(!r.interrupted_Q5);
  CHECK(r.t_peak_Q5_s == doctest::Approx(im.t_s + 0.5 * std::numbers::pi / w).epsilon(1e-12));
  CHECK(r.Q5 == doctest::Approx(k * v / w).epsilon(1e-9));
  // Q7: theta'' = -v w sin(w s) for s < pi/w (< tw1), then 0 in free flight: Q7 = v^2 w pi / (2 T).
  REQUIRE(std::numbers::pi / w < mo.window.tw1_s);
  const double T = mo.window.tw1_s + mo.window.tw2_s;
  CHECK(r.Q7 == doctest::Approx(v * v * w * std::numbers::pi / (2 * T)).epsilon(1e-9));
  CHECK(r.Q7star == doctest::Approx(std::sqrt(r.Q7)).epsilon(1e-15));
}

TEST_CASE("Q3 is the in-gap relative acceleration just before impact") {
  const double J = 0.02, T0 = 0.8;
  const auto m = test::oscillator(J, 1e4, 0.0, 0.01);
  const Solution sol = simulate(m, Excitation::constant(0, 1, T0), given({0.0}, {0.0}), span(0.3));
  ImpactOptions io;
  io.element = 0;
  const ImpactAnalysis a = analyse_impacts(sol, io);
  REQUIRE(!a.impacts.empty());
  MetricOptions mo;
  mo.element = 0;
  mo.body = 0;
  const ImpactMetrics r = impact_metrics(sol, a.impacts.front(), contact_end(sol, a.impacts.front(), 0), mo);
  CHECK(r.Q3 == doctest::Approx(T0 / J).epsilon(1e-12));
  // Free flight from rest: the impact is at sqrt(2 (delta/2) J / T0).
  CHECK(a.impacts.front().t_s == doctest::Approx(std::sqrt(2 * 0.005 * J / T0)).epsilon(1e-12));
}

TEST_CASE("Q1 rule of Table 3") {
  CHECK(q1_class(0, 0) == "0");
  CHECK(q1_class(1, 0) == "S(1)");
  CHECK(q1_class(0, 1) == "S(1)");
  CHECK(q1_class(1, 1) == "S(m)");
  CHECK(q1_class(0, 3) == "S(m)");
  CHECK(q1_class(2, 0) == "D(1)");
  CHECK(q1_class(3, 0) == "D(m)");  // a double-sided impact followed by a single-sided one
  CHECK(q1_class(2, 1) == "D(m)");
  CHECK(q1_class(4, 0) == "D(m)");
}

namespace {
const MapResult& paper_map() {
  static const MapResult r = [] {
    MapOptions o;
    o.simulation.t_end_s = 0.5;
    o.threads = 2;
    return run_map(paper_scene(), paper_map_grid(), o);
  }();
  return r;
}
}  // namespace

TEST_CASE("the paper's map: Q1 is D(1) for every M(j,1) and D(m) elsewhere (Section 5.1)") {
  const MapResult& r = paper_map();
  REQUIRE(r.cases.size() == 45);
  for (const MapCase& c : r.cases) {
    CAPTURE(c.j);
    CAPTURE(c.k);
    CHECK(c.impacts.Q1 == (c.k == 1 ? "D(1)" : "D(m)"));
    CHECK(c.impacts.d.has_value());
    CHECK(c.impacts.g.has_value());
  }
  // M(1,1) as the paper describes it (Fig. 8): d, then g after crossing back, and a secondary h.
  const MapCase& c11 = r.cases[0];
  CHECK(c11.impacts.primaries == 2);
  CHECK(c11.impacts.h.has_value());
}

TEST_CASE("the paper's map: Table 4 (a) and (c), mean deviations at the primary impacts d and g") {
  const MapResult& r = paper_map();
  const auto& d = r.deviations.at("d").value;
  // Paper Table 4(a).
  CHECK(d.at("Q5/Q4") == doctest::Approx(1.05).epsilon(0.015));
  CHECK(d.at("Q6/Q4") == doctest::Approx(1.06).epsilon(0.015));
  CHECK(d.at("Q6/Q5") == doctest::Approx(1.01).epsilon(0.015));
  CHECK(d.at("Q7/Q4") == doctest::Approx(0.70).epsilon(0.015));
  CHECK(d.at("Q7/Q5") == doctest::Approx(0.67).epsilon(0.015));
  CHECK(d.at("Q7/Q6") == doctest::Approx(0.67).epsilon(0.015));
  CHECK(d.at("Q7*/Q4") == doctest::Approx(1.06).epsilon(0.015));
  CHECK(d.at("Q7*/Q5") == doctest::Approx(1.01).epsilon(0.015));
  CHECK(d.at("Q7*/Q6") == doctest::Approx(1.00).epsilon(0.015));
  // Paper Table 4(c); its Q7*/Q4 = 1.07 is not asserted (see doc/paper.md: it is inconsistent with its
  // own Q7*/Q5 = 0.98 and Q5/Q4 = 1.05).
  const auto& g = r.deviations.at("g").value;
  CHECK(g.at("Q5/Q4") == doctest::Approx(1.05).epsilon(0.015));
  CHECK(g.at("Q6/Q4") == doctest::Approx(1.02).epsilon(0.015));
  CHECK(g.at("Q6/Q5") == doctest::Approx(0.98).epsilon(0.015));
  CHECK(g.at("Q7/Q4") == doctest::Approx(0.59).epsilon(0.015));
  CHECK(g.at("Q7/Q5") == doctest::Approx(0.57).epsilon(0.015));
  CHECK(g.at("Q7/Q6") == doctest::Approx(0.57).epsilon(0.015));
  CHECK(g.at("Q7*/Q5") == doctest::Approx(0.98).epsilon(0.015));
  CHECK(g.at("Q7*/Q6") == doctest::Approx(1.00).epsilon(0.015));
}

TEST_CASE("sample case M(3,5): the secondary impact e has the larger response (Section 6)") {
  const MapCase& c = paper_map().cases[2 * 9 + 4];
  const ImpactMetrics& d = c.metrics.at("d");
  const ImpactMetrics& e = c.metrics.at("e");
  // "for M3,5, (Qq)e > (Qq)d (q = 4, 5 and 6) and (Q7)e > (Q7)d", while (Q2)d > (Q2)e.
  CHECK(std::abs(e.Q4) > std::abs(d.Q4));
  CHECK(std::abs(e.Q5) > std::abs(d.Q5));
  CHECK(e.Q6 > d.Q6);
  CHECK(e.Q7 > d.Q7);
  CHECK(d.Q2 > e.Q2);
}

TEST_CASE("map output is identical whatever the thread count") {
  MapOptions o;
  o.simulation.t_end_s = 0.3;
  const MapGrid grid{{50.0, 110.0}, {0.8, 1.0, 1.35}};
  o.threads = 1;
  const MapResult a = run_map(paper_scene(), grid, o);
  o.threads = 2;
  const MapResult b = run_map(paper_scene(), grid, o);
  REQUIRE(a.cases.size() == b.cases.size());
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    CHECK(a.cases[i].impacts.Q1 == b.cases[i].impacts.Q1);
    REQUIRE(a.cases[i].impacts.impacts.size() == b.cases[i].impacts.impacts.size());
    for (std::size_t j = 0; j < a.cases[i].impacts.impacts.size(); ++j)
      CHECK(a.cases[i].impacts.impacts[j].t_s == b.cases[i].impacts.impacts[j].t_s);
    for (const auto& [p, m] : a.cases[i].metrics) {
      CHECK(m.Q4 == b.cases[i].metrics.at(p).Q4);
      CHECK(m.Q7 == b.cases[i].metrics.at(p).Q7);
    }
  }
}

TEST_CASE("bad map input is refused") {
  const Scene sc = paper_scene();
  MapOptions o;
  CHECK_THROWS_WITH_AS(run_map(sc, MapGrid{{40.0, 0.0}, {1.0}}, o), "<paper scene>: map.Tm[2]: must be finite and non-zero", InputError);
  CHECK_THROWS_AS(run_map(sc, MapGrid{{40.0}, {std::nan("")}}, o), InputError);
  CHECK_THROWS_AS(run_map(sc, MapGrid{std::vector<double>(200, 1.0), std::vector<double>(60, 1.0)}, o), InputError);
  o.metrics.window.tw2_s = -1.0;
  CHECK_THROWS_AS(run_map(sc, MapGrid{{40.0}, {1.0}}, o), InputError);
}
