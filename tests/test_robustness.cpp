// Regression tests of the solver's robustness: breakpoints that round, rest on a boundary, runs that must
// end (scan and search caps, overflow), each against a closed form or an exact expected error.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <random>
#include <numbers>
#include <string>

#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/signals.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/solution/compare.hpp"
#include "clunk/solver/bdf.hpp"
#include "helpers.hpp"

using namespace clunk;
using namespace clunk::test;

namespace {

// One inertia J = 1 kg m^2 in a clearance delta = 0.01 rad (k = 100, c = 0) to ground, at rest in the gap
// centre: while the gap is open theta'' = T(t) exactly, so the first contact time has a closed form.
constexpr double kDelta = 0.01;
constexpr double kTa = 0.00719935, kTb = 0.079414;  // t_a + (t_b - t_a) rounds one ulp below t_b

Solution run_free_gap(const Excitation& ex, double t_end = 0.3) {
  return simulate(oscillator(1.0, 100.0, 0.0, kDelta), ex, given({0.0}, {0.0}), span(t_end));
}

std::string numerical_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const NumericalError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a breakpoint that t + (t_stop - t) rounds below is still honoured (table jump)") {
  REQUIRE(kTa + (kTb - kTa) < kTb);  // the premise: the naive segment end misses the breakpoint
  // Torque 0 until t_b, then a jump to 1 N m: theta = (t - t_b)^2 / 2 reaches delta/2 at t_b + 0.1 s.
  const Excitation ex({TorqueChannel{0, {{0.0, 0.0}, {kTa, 0.0}, {kTb, 0.0}, {kTb, 1.0}}}}, 1);
  const Solution s = run_free_gap(ex);
  REQUIRE(s.events().size() == 1);
  CHECK(s.events()[0].t_s == doctest::Approx(kTb + std::sqrt(2.0 * 0.5 * kDelta)).epsilon(1e-12));
  CHECK(s.events()[0].to == 1);
}

TEST_CASE("a ramp whose end rounds below tb stops rising at tb") {
  // T = (t - ta)/(tb - ta) on [ta, tb], 1 after: theta(tb) = D^2/6, omega(tb) = D/2 with D = tb - ta, then
  // theta = theta_b + omega_b s + s^2/2 = delta/2.
  const Excitation ex = Excitation::ramp(0, 1, 0.0, 1.0, kTa, kTb);
  const double D = kTb - kTa, thb = D * D / 6.0, wb = D / 2.0;
  const double s_hit = -wb + std::sqrt(wb * wb - 2.0 * (thb - 0.5 * kDelta));
  const Solution s = run_free_gap(ex);
  REQUIRE(s.events().size() == 1);
  CHECK(s.events()[0].t_s == doctest::Approx(kTb + s_hit).epsilon(1e-12));
  CHECK(kTb + s_hit == doctest::Approx(0.14110964).epsilon(1e-8));
}

TEST_CASE("at rest exactly on a contact boundary with no load: no event") {
  for (double c : {0.0, 0.5, 3.0})
    for (double side : {1.0, -1.0}) {
      CAPTURE(c);
      CAPTURE(side);
      const auto m = oscillator(1.0, 100.0, c, kDelta);
      const Solution s = simulate(m, Excitation::constant(0, 1, 0.0), given({side * 0.5 * kDelta}, {0.0}), span(0.3));
      CHECK(s.events().empty());
      CHECK(s.state(0.3).theta_rad(0) == doctest::Approx(side * 0.5 * kDelta).epsilon(1e-12));
    }
  // Two bodies, the clearance between them at its boundary, nothing loaded: the equilibrium holds (this
  // gave a spurious contact loss at 0.0998 s).
  const auto two = std::make_shared<const Model>(
      std::vector<Inertia>{{"J1", 1.0}, {"J2", 0.5}},
      std::vector<Element>{{"k1", 0, kGround, 100.0, 0.1, 0.0, true}, {"gap", 0, 1, 1000.0, 0.2, 0.001, true}});
  for (double side : {1.0, -1.0}) {
    const Solution s = simulate(two, Excitation::constant(0, 2, 0.0), given({0.0, -side * 0.0005}, {0.0, 0.0}), span(0.3));
    CHECK(s.events().empty());
  }
}

TEST_CASE("on a boundary, a load that pulls away opens the contact at once; one that pushes keeps it") {
  const auto m = oscillator(1.0, 100.0, 0.5, kDelta);
  // At psi = +delta/2 in contact, T = -1 pulls into the gap: the contact ends at t = 0.
  const Solution away = simulate(m, Excitation::constant(0, 1, -1.0), given({0.5 * kDelta}, {0.0}), span(0.05));
  REQUIRE(!away.events().empty());
  CHECK(away.events()[0].t_s == 0.0);
  CHECK(away.events()[0].to == 0);
  // T = +1 pushes into the contact: it stays (static deflection 1/100 rad into the spring, no event).
  const Solution push = simulate(m, Excitation::constant(0, 1, 1.0), given({0.5 * kDelta}, {0.0}), span(0.05));
  CHECK(push.events().empty());
}

TEST_CASE("every run ends: the scan is capped, and a quiet span costs a handful of intervals") {
  // J = 1e-18 on k = 100: a 1.6 GHz mode. Without a witness (a linear element) nothing can happen, and the
  // scan interval doubles without bound while whole intervals are certified at once: 0.5 s
  // costs about log2(0.5 s / quarter period) ~ 31 intervals, where 5e9 quarter periods fit. The undamped
  // oscillator keeps its energy (k A^2 / 2 at rest) to rounding of a phase of 5e9 rad.
  const double A = 0.001;
  const auto light = oscillator(1e-18, 100.0, 0.0, 0.0);
  const Solution quiet = simulate(light, Excitation::constant(0, 1, 0.0), given({A}, {0.0}), span(0.5));
  CHECK(quiet.summary().scan_intervals < 64);
  const State end = quiet.state(0.5);
  const double energy = 0.5 * 1e-18 * end.omega_rad_s(0) * end.omega_rad_s(0) + 0.5 * 100.0 * end.theta_rad(0) * end.theta_rad(0);
  CHECK(std::abs(energy / (0.5 * 100.0 * A * A) - 1.0) < 1e-5);
  // With a clearance it oscillates on the contact side, about a point 2 mrad inside its boundary with an
  // amplitude of 1 mrad, under a torque that holds it there: the witness is real. Each interval is certified by the mode's
  // amplitude (fast_lower_bound) up to the length where the rounding charged to the rest of the witness,
  // 128 eps A (omega h)^2 (the Taylor polynomial of a remainder whose curvature is the difference of two
  // of size A omega^2), reaches the 1 mrad of margin: omega h = (128 eps)^-1/2 = 5.93e6, h = 5.93e-4 s. The
  // scan's intervals are H0 2^k (H0 = pi / (2 omega) = 1.57e-10 s): 2^21 H0 = 3.29e-4 s is certified and
  // 2^22 H0 is not, so the scan alternates between the two (the longer one halved), 9.88e-4 s per two
  // intervals: 0.5 s costs 1012 intervals and the ~22 of the doubling from H0, against ~5e9 quarter periods.
  const double delta = 0.01;
  const auto lash = oscillator(1e-18, 100.0, 0.0, delta);
  const Solution held = simulate(lash, Excitation::constant(0, 1, 100.0 * 0.002), given({0.5 * delta + 0.003}, {0.0}), span(0.5));
  CHECK(held.events().empty());
  CHECK(held.summary().scan_intervals >= 1012);
  CHECK(held.summary().scan_intervals <= 1012 + 40);
  // Under a cap of 100 intervals the run stops at the cap.
  SimulationOptions capped = span(0.5);
  capped.max_scan_intervals = 100;
  const std::string msg = numerical_message([&] {
    simulate(lash, Excitation::constant(0, 1, 100.0 * 0.002), given({0.5 * delta + 0.003}, {0.0}), capped);
  });
  CHECK(msg.find("scan limit: more than 100 scan intervals") != std::string::npos);
  CHECK(msg.find("max_scan_intervals") != std::string::npos);
  // The cap is configurable: a smaller one refuses the paper scene's 0.5 s, a larger one runs it.
  const Scene sc = paper_scene();
  SimulationOptions o = span(0.5);
  o.max_scan_intervals = 100;
  CHECK(numerical_message([&] { simulate(sc.model, sc.excitation, sc.initial_state(), o); }).find("scan limit") !=
        std::string::npos);
  o.max_scan_intervals = 100000;
  CHECK(simulate(sc.model, sc.excitation, sc.initial_state(), o).events().size() == 94);
}

TEST_CASE("times beyond the resolvable range are refused with the reason") {
  SimulationOptions o = span(1e9);
  std::string err;
  CHECK_FALSE(o.IsValid(&err));
  CHECK(err.find("t_end = 1000000000. Violated constraint: |t_end| <= 1000000") != std::string::npos);
  o.t_end_s = 1.7e308;
  o.t_begin_s = -1.7e308;
  CHECK_FALSE(o.IsValid(&err));
  CHECK(err.find("t_begin") != std::string::npos);
  o = span(0.5);
  o.max_scan_intervals = 0;
  CHECK_FALSE(o.IsValid(&err));
}

TEST_CASE("overflowing magnitudes are numerical trouble, never an endless search") {
  // A given velocity of 1e300 rad/s: the angles leave the range in which the clearance can be resolved.
  const auto m = oscillator(1.0, 100.0, 0.0, kDelta);
  CHECK_THROWS_AS(simulate(m, Excitation::constant(0, 1, 0.0), given({0.0}, {1e300}), span(0.3)), InputError);
  CHECK_THROWS_AS(simulate(m, Excitation::constant(0, 1, 0.0), given({1e300}, {0.0}), span(0.3)), InputError);
  // A torque of 1e300 N m: accelerations overflow the derivative bounds.
  CHECK_THROWS_AS(simulate(m, Excitation::constant(0, 1, 1e300), given({0.0}, {0.0}), span(0.3)), NumericalError);
}

TEST_CASE("a scene with meaningless magnitudes is refused with the file, the field and the reason") {
  const std::string base = std::string(paper_scene_text());
  const auto message = [&](const std::string& from, const std::string& to) {
    std::string text = base;
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    try {
      (void)parse_scene(text, "s.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(message("t_end = 0.5", "t_end = 1e9") ==
        "s.toml: time.t_end: must be within +-1000000 s (beyond it double precision cannot resolve event times to "
        "1e-10 s), got 1000000000");
  CHECK(message("Tm = 80.0", "Tm = 1e300").rfind("s.toml: initial.type: the static initial state (eq 9-10) reaches ", 0) == 0);
  CHECK(message("type = \"static\"", "type = \"given\"\ntheta = [0, 0, 0, 0, 0]\nomega = [1e300, 0, 0, 0, 0]")
            .rfind("s.toml: initial.omega: turns the model by |omega| (t_end - t_begin) to 5.0000000000000003e+299 rad", 0) == 0);
  // The limit itself: delta = 0.001 rad gives 1e-9 / 2^-52 = 4503599.6 rad; just inside is accepted.
  CHECK(paper_scene().model->max_resolvable_angle_rad() == doctest::Approx(1e-9 / std::ldexp(1.0, -52)));
  CHECK(message("type = \"static\"", "type = \"given\"\ntheta = [4.5e6, 4.5e6, 4.5e6, 4.5e6, 4.5e6]").empty());
}

TEST_CASE("modes with a nearly massless inertia: the slow modes resolved, none reported as rigid") {
  // J3 = 1e-12 makes J3 a massless node: k23 and k34 act in series, so the undamped modes 1-4 are those of
  // the 4-inertia chain J1-J2-J4-J5 with k_eff = (1/k23 + 1/k34)^-1, to O(J3/J) (a well-scaled problem).
  const Scene sc = paper_scene();
  std::vector<Inertia> in = sc.model->inertias();
  in[2].J_kg_m2 = 1e-12;
  const Model light(in, sc.model->elements());
  const ModalAnalysis m = analyse_modes(light, light.all_contact());
  const auto& el = sc.model->elements();
  const double keff = 1.0 / (1.0 / el[1].k_N_m_per_rad + 1.0 / el[2].k_N_m_per_rad);
  const Model chain({in[0], in[1], in[3], in[4]},
                    {{"k12", 0, 1, el[0].k_N_m_per_rad, 0.0, 0.0, true}, {"keff", 1, 2, keff, 0.0, 0.0, true},
                     {"k45", 2, 3, el[3].k_N_m_per_rad, 0.0, 0.0, true}, {"k5", 3, kGround, el[4].k_N_m_per_rad, 0.0, 0.0, true}});
  const ModalAnalysis ref = analyse_modes(chain, chain.all_contact());
  REQUIRE(m.undamped.size() == 5);
  for (int r = 0; r < 4; ++r) {
    CAPTURE(r);
    CHECK(m.undamped[static_cast<std::size_t>(r)].f_Hz == doctest::Approx(ref.undamped[static_cast<std::size_t>(r)].f_Hz).epsilon(1e-8));
  }
  // The fast mode: J3 between k23 and k34 with the rest nearly fixed, f = sqrt((k23 + k34)/J3)/2pi.
  CHECK(m.undamped[4].f_Hz == doctest::Approx(std::sqrt((el[1].k_N_m_per_rad + el[2].k_N_m_per_rad) / 1e-12) / (2.0 * std::numbers::pi)).epsilon(1e-6));
  // Damped: no zero eigenvalue in a grounded model; the slowest pair near the undamped mode 1.
  CHECK(m.damped[0].oscillatory);
  CHECK(m.damped[0].f_n_Hz > 9.0);
}

TEST_CASE("modes whose scales are too far apart for double precision are numerical trouble") {
  const Scene sc = paper_scene();
  std::vector<Inertia> in = sc.model->inertias();
  in[2].J_kg_m2 = 1e-300;
  const Model absurd(in, sc.model->elements());
  CHECK_THROWS_AS(analyse_modes(absurd, absurd.all_contact()), NumericalError);
}

TEST_CASE("random scenes with awkward breakpoints: the exact solver agrees with a tight located BDF") {
  // Independent method: GSL's BDF steps the ODE, evaluates the torque at its own times and locates each
  // crossing on its dense output; it shares no code with the closed form or its event search. Breakpoints
  // are drawn at arbitrary (non-representable) times, jumps included, so a lost breakpoint shows as a
  // wrong event (a breakpoint lost to rounding moved events by 1-39 ms).
  std::mt19937_64 rng(20261214);
  const auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const auto label = [](const char* prefix, int i) {  // (not "J" + to_string: a GCC 12 -Wrestrict false positive)
    std::string s = prefix;
    s += std::to_string(i);
    return s;
  };
  int compared = 0, events_total = 0;
  for (int trial = 0; trial < 60; ++trial) {
    CAPTURE(trial);
    const int n = 1 + trial % 3;
    std::vector<Inertia> in;
    std::vector<Element> el;
    for (int i = 0; i < n; ++i) in.push_back({label("J", i + 1), uni(0.05, 0.5)});
    for (int i = 0; i < n; ++i) {
      const bool gap = i == 0 || uni(0.0, 1.0) < 0.4;
      el.push_back({label("k", i + 1), i, i + 1 < n ? i + 1 : kGround, uni(200.0, 4000.0), uni(0.05, 0.5),
                    gap ? uni(0.002, 0.01) : 0.0, true});
    }
    const auto model = std::make_shared<const Model>(in, el);
    // Breakpoints in a geometric sequence: a segment that starts before half its breakpoint's time is the
    // case where t + (t_stop - t) can round below t_stop (Sterbenz: from t_stop/2 on it is exact).
    std::vector<Breakpoint> pts{{0.0, 0.0}};
    double t = uni(0.001, 0.01), T = 0.0;
    while (t < 0.25) {
      if (uni(0.0, 1.0) < 0.3) pts.push_back({t, T});  // a jump: two breakpoints at one time
      T += uni(-6.0, 6.0);
      pts.push_back({t, T});
      t *= uni(2.05, 3.5);
    }
    const Excitation ex({TorqueChannel{0, pts}}, n);
    const InitialState x0{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), std::nullopt};
    const Solution exact = simulate(model, ex, x0, span(0.25));
    BdfOptions b;
    b.rtol = 1e-11;
    b.atol = 1e-14;
    b.hmax_s = 2e-4;
    b.events = BdfEvents::located;
    const BdfSolution bd = simulate_bdf(model, ex, x0, 0.0, 0.25, b);
    const EventComparison c = compare_events(exact.events(), bd.events());
    CHECK(c.same_sequence());
    CHECK(c.max_time_error_s < 1e-6);
    ++compared;
    events_total += static_cast<int>(exact.events().size());
  }
  CHECK(compared == 60);
  CHECK(events_total > 60);  // the draw makes real impacts, not quiet runs
  // (Checked: the code before the fix fails trials 42, 55 and 57 of this draw.)
}

TEST_CASE("inertia and element names are restricted to what columns and parameter paths can carry") {
  const std::string base = std::string(paper_scene_text());
  const auto message = [&](const std::string& name) {
    std::string text = base;
    const std::string from = "name = \"k23\"";
    text.replace(text.find(from), from.size(), "name = \"" + name + "\"");
    try {
      (void)parse_scene(text, "s.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string rule = "s.toml: element[2].name: must be 1-64 letters, digits, '_' or '-', starting with a letter or '_'";
  for (const char* bad : {"", "k 23", "k,23", "k.23", "k23'", "k`23", "2k", "k\\n23"}) {
    CAPTURE(bad);
    CHECK(message(bad) == rule);
  }
  CHECK(message(std::string(65, 'k')) == rule);
  for (const char* good : {"k23", "_k", "gear-mesh_2", "K"}) CHECK(message(good).empty());
  CHECK(message(std::string(64, 'k')).empty());
}

TEST_CASE("the fuzzer's stalled and chattering scenes: they end, and agree with a tight located BDF") {
  // In both, a branch of the driveline carries no load in the static state, so one clearance rests exactly on
  // its boundary with zero force until the ramp starts at ta = 0.025 s and sets the branch moving at a higher
  // order (w ~ -tau^3 or beyond). The exact contact loss is then at ta: clunk finds it at ta itself when a
  // derivative up to order 2n+2 stands above rounding (stall scene), else when w passes its rounding scale
  // (chatter scene: 15 us later, while the contact force is below k times that scale, ~1e-13 N m). The BDF's
  // own noise puts that first loss anywhere (0.9 ms in the stall scene): it is compared from the second event.
  struct Case {
    const char* name;
    double first_tolerance_s;
  };
  for (const Case& k : {Case{"stall-two-clearances.toml", 0.0}, Case{"chatter-k5-to-J2.toml", 2e-5}}) {
    CAPTURE(k.name);
    const Scene sc = load_scene(std::string(CLUNK_SOURCE_DIR) + "/fuzz/corpus/scene/" + k.name);
    const Solution exact = simulate(sc.model, sc.excitation, sc.initial_state(), span(0.05));
    REQUIRE(exact.events().size() > 10);
    CHECK(exact.events()[0].t_s >= 0.025);
    CHECK(exact.events()[0].t_s <= 0.025 + k.first_tolerance_s);
    CHECK(exact.events()[0].to == 0);
    BdfOptions b;
    b.rtol = 1e-11;
    b.atol = 1e-14;
    b.hmax_s = 1e-4;
    b.events = BdfEvents::located;
    const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), 0.0, 0.05, b);
    REQUIRE(bd.events().size() == exact.events().size());
    CHECK(bd.events()[0].element == exact.events()[0].element);
    const std::vector<Event> ex_rest(exact.events().begin() + 1, exact.events().end());
    const std::vector<Event> bd_rest(bd.events().begin() + 1, bd.events().end());
    const EventComparison c = compare_events(ex_rest, bd_rest);
    CHECK(c.same_sequence());
    CHECK(c.max_time_error_s < 1e-6);
  }
}

TEST_CASE("the analyses of a run scan within what the run left of its work cap, and name the fastest mode") {
  // The paper scene with J3 = 1e-12 kg m^2: a mode near 1e8 Hz. The solver's doubling interval passes it in a
  // few thousand intervals; the metrics' quarter-period scans (first_extremum) need about 4e5 per millisecond
  // of search, so Q4-Q6 at the labelled impacts ran for hours. Now they stop at the cap.
  const Scene sc = with_parameters(paper_scene(), {{"inertia.J3.J", 1e-12}});
  SimulationOptions o = span(0.5);
  o.max_scan_intervals = 20000;
  o.visit_depth_element = 1;
  const Solution sol = simulate(sc.model, sc.excitation, sc.initial_state(), o);
  CHECK(sol.summary().max_scan_intervals == 20000);
  CHECK(analysis_scan_budget(sol) == 20000 - sol.summary().scan_intervals);
  ImpactOptions io;
  io.element = 1;
  MetricOptions mo;
  mo.element = 1;
  mo.body = 2;
  const std::string msg = numerical_message([&] { analyse_case(sol, io, mo); });
  REQUIRE(msg.find("numerical error: scan limit: the analysis of the solution (metrics, studies) needs more than the " +
                   std::to_string(analysis_scan_budget(sol)) + " scan intervals its run left of max_scan_intervals = 20000") == 0);
  // The mode it names is the fastest of the segment where the budget ran out, by the damped eigenproblem of
  // that segment's configuration (eq 3, a separate solver): J3 on its dampers, |lambda| about c / J3.
  const std::size_t at = msg.find("before t = ") + 11;
  const double t = std::stod(msg.substr(at));
  const Segment& seg = sol.segments()[sol.segment_index(t)];
  const double rate = seg.propagator->max_rate();
  CHECK(msg.find("the fastest mode of the configuration (|lambda| = " + number_text(rate) + " 1/s, f_n = " +
                 number_text(rate / (2.0 * std::numbers::pi)) + " Hz) sets its interval") != std::string::npos);
  const ModalAnalysis modes = analyse_modes(*sc.model, seg.propagator->config());
  double f_n = 0.0;
  for (const DampedMode& d : modes.damped) f_n = std::max(f_n, d.f_n_Hz);
  CHECK(std::abs(rate / (2.0 * std::numbers::pi) / f_n - 1.0) < 1e-6);
  CHECK(f_n > 5e7);
  // The same analysis of the paper scene itself passes within the same cap, with the results it has under
  // the default cap (the budget changes no value), and fails once the run has used the whole cap.
  const Scene paper = paper_scene();
  const auto run = [&](std::size_t cap) {
    SimulationOptions p = span(0.5);
    p.max_scan_intervals = cap;
    p.visit_depth_element = 1;
    return simulate(paper.model, paper.excitation, paper.initial_state(), p);
  };
  const Solution free = run(SimulationOptions{}.max_scan_intervals);
  const CaseAnalysis a = analyse_case(free, io, mo), b = analyse_case(run(20000), io, mo);
  REQUIRE(a.metrics.size() == b.metrics.size());
  for (const auto& [label, m] : a.metrics) {
    CHECK(b.metrics.at(label).Q4 == m.Q4);
    CHECK(b.metrics.at(label).Q6 == m.Q6);
    CHECK(b.metrics.at(label).t_peak_Q5_s == m.t_peak_Q5_s);
  }
  const Solution exact = run(free.summary().scan_intervals);  // the solver's own intervals, none left over
  CHECK(exact.events().size() == free.events().size());
  CHECK(analysis_scan_budget(exact) == 0);
  CHECK(numerical_message([&] { analyse_case(exact, io, mo); }).find("numerical error: scan limit: the analysis of the solution") == 0);
}

TEST_CASE("the modal analysis refuses a model above the decomposition cap before the work") {
  const Scene sc = paper_scene();
  const std::size_t need = SpectralPropagator::memory_bytes(*sc.model);
  CHECK(analyse_modes(*sc.model, sc.model->all_contact(), need).undamped.size() == 5);
  CHECK(numerical_message([&] { analyse_modes(*sc.model, sc.model->all_contact(), need - 1); }) ==
        "numerical error: decomposition memory cap: the modal analysis of a 5-inertia model needs at least " + std::to_string(need) +
            " bytes, more than max_decomposition_bytes = " + std::to_string(need - 1));
}
