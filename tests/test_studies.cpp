// Sampled-signal metrics, controlled impacts (Table 5), two and three clearances.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "clunk/errors.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/metrics/sampled_signal.hpp"
#include "clunk/solution/compare.hpp"
#include "clunk/solver/bdf.hpp"
#include "clunk/studies/controlled_impact.hpp"
#include "helpers.hpp"

using namespace clunk;

namespace {
SampledSignal sampled_alpha3(const Solution& sol, double rate) {
  SampledSignal s;
  for (double t = sol.t_begin(); t <= sol.t_end(); t += 1.0 / rate) {
    s.t_s.push_back(t);
    s.value.push_back(sol.state(t).alpha_rad_s2(2));
  }
  return s;
}
// The first primary impact d of the sample simulation and its exact Q7 (default window).
struct PointD {
  double t_s, exact;
};
PointD exact_at_d(const Solution& sol) {
  const ImpactAnalysis a = analyse_impacts(sol, ImpactOptions{});
  const Impact& d = a.impacts[*a.d];
  return {d.t_s, impact_metrics(sol, d, contact_end(sol, d, 1), MetricOptions{}).Q7};
}
}  // namespace

TEST_CASE("Q7 on a sampled signal converges to the exact-solution Q7 at second order in the sample spacing") {
  const Solution sol = test::run_scene(paper_scene());
  const PointD d = exact_at_d(sol);
  const MetricOptions mo;
  std::vector<double> err;
  for (double rate : {25e3, 50e3, 100e3}) {
    const SampledMetrics m = sampled_metrics(sampled_alpha3(sol, rate), d.t_s, mo.window);
    err.push_back(std::abs(m.Q7 / d.exact - 1.0));
  }
  CHECK(err[2] < 2e-3);
  CHECK(err[1] / err[2] > 3.0);  // about 4 per halving of the spacing
  CHECK(err[0] / err[1] > 3.0);
}

TEST_CASE("Q7 on a non-uniformly sampled signal agrees with the exact value to the sampling's accuracy") {
  const Solution sol = test::run_scene(paper_scene());
  const PointD d = exact_at_d(sol);
  const MetricOptions mo;
  // Spacings alternating 5 and 15 microseconds (mean 10 us, i.e. 100 kHz on average).
  SampledSignal s;
  double t = 0.07;
  for (int i = 0; t < 0.09; ++i) {
    s.t_s.push_back(t);
    s.value.push_back(sol.state(t).alpha_rad_s2(2));
    t += i % 2 ? 15e-6 : 5e-6;
  }
  const SampledMetrics m = sampled_metrics(s, d.t_s, mo.window);
  CHECK(std::abs(m.Q7 / d.exact - 1.0) < 5e-3);
}

TEST_CASE("automatic impact detection finds the primary impacts of the sample simulation") {
  const Solution sol = test::run_scene(paper_scene());
  const ImpactAnalysis a = analyse_impacts(sol, ImpactOptions{});
  const std::vector<double> tp = detect_impacts(sampled_alpha3(sol, 50e3), Window{});
  REQUIRE(!tp.empty());
  // The first detection is the impulse of d, within its rise time (< 0.5 ms).
  CHECK(tp.front() >= a.impacts[*a.d].t_s);
  CHECK(tp.front() - a.impacts[*a.d].t_s < 5e-4);
}

TEST_CASE("bad signal files are refused with the line and column named") {
  const std::string path = "clunk_test_signal.csv";
  const auto write = [&](const std::string& text) { std::ofstream(path) << text; };
  write("t_s,a\n0,1\n0.001,2\n0.0005,3\n");
  CHECK_THROWS_WITH_AS(read_signal_csv(path, "t_s", "a"), (path + ": line 4, column 1: time must increase (0.0005 after 0.001)").c_str(), InputError);
  write("t_s,a\n0,1\n0.001,nan\n");
  CHECK_THROWS_WITH_AS(read_signal_csv(path, "t_s", "a"), (path + ": line 3, column 2: 'a' value 'nan' must be finite").c_str(), InputError);
  write("t_s,a\n0,1\n0.001,2\n");
  CHECK_THROWS_WITH_AS(read_signal_csv(path, "t_s", "b"), (path + ": header: no column 'b'").c_str(), InputError);
  write("t_s,a\n0,1\n0.001,2\n0.002,3\n0.003,4\n0.004,5\n0.005,6\n");
  const SampledSignal s = read_signal_csv(path, "t_s", "a");
  CHECK_THROWS_AS(sampled_metrics(s, 0.0, Window{0.002, 0.002}), InputError);  // 4 samples in the window
  std::remove(path.c_str());
}

TEST_CASE("the signal CSV dialect: RFC 4180 quoting, CRLF, comments, blank lines") {
  // Quoted names with a comma and an escaped quote, a quoted number, CRLF endings, comments and a blank line.
  const std::string text =
      "\xEF\xBB\xBF# exported by a logger\r\n"
      "\"t_s\",\"acc, \"\"J3\"\"\",note\r\n"
      "0,1.5,\"first\r\nsample\"\r\n"
      "# a comment between records\n"
      "\n"
      "0.001,\"-2.5e1\",x\n"
      "+0.002,3,\"\"";
  const SampledSignal s = parse_signal_csv(text, "q.csv", "t_s", "acc, \"J3\"");
  REQUIRE(s.t_s.size() == 3);
  CHECK(s.t_s == std::vector<double>{0.0, 0.001, 0.002});
  CHECK(s.value == std::vector<double>{1.5, -25.0, 3.0});

  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {"t_s,a\n0,1\n0.001,1.5x\n", "f.csv: line 3, column 2: 'a' value '1.5x' is not a number"},
      {"t_s,a\n0,1\n0.001,0x10\n", "f.csv: line 3, column 2: 'a' value '0x10' is not a number"},
      {"t_s,a\n0,1\n0.001,inf\n", "f.csv: line 3, column 2: 'a' value 'inf' must be finite"},
      {"t_s,a\n0,1\n0.001,1e999\n", "f.csv: line 3, column 2: 'a' value '1e999' is out of the range of double"},
      {"t_s,a\n0,1\n0.001,\n", "f.csv: line 3, column 2: 'a' value '' is not a number"},
      {"t_s,a\n0,1\n0.001,2,3\n", "f.csv: line 3, column 3: the record has 3 fields, the header 2"},
      {"t_s,a\n0,1\n0.001\n", "f.csv: line 3, column 2: the record has 1 fields, the header 2"},
      {"t_s,a\n0,\"1\n0.001,2\n", "f.csv: line 2, column 2: quoted field is not closed"},
      {"t_s,a\n0,\"1\"x\n", "f.csv: line 2, column 2: text after the closing quote"},
      {"t_s,a\n0,1\"2\n", "f.csv: line 2, column 2: a quote inside an unquoted field (quote the whole field)"},
      {"t_s,a\r0,1\r", "f.csv: line 1, column 2: a carriage return not followed by a line feed (records end with LF or CRLF)"},
      {"t_s,a,a\n0,1,2\n", "f.csv: header: column 'a' appears twice (columns 2 and 3)"},
      {"# only a comment\n\n", "f.csv: header: no header line (the file is empty or holds only comments)"},
      {"t_s,a\n0,1\n", "f.csv: data: needs at least two samples"},
      // A record spanning lines: the next record's line number counts the line break inside the quotes.
      {"t_s,a,n\n0,1,\"x\ny\"\n0.001,z,w\n", "f.csv: line 4, column 2: 'a' value 'z' is not a number"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.text);
    CHECK_THROWS_WITH_AS(parse_signal_csv(c.text, "f.csv", "t_s", "a"), c.message.c_str(), InputError);
  }
}

TEST_CASE("sampled metrics of huge and tiny signals: Q7* scaled, overflow is a numerical error") {
  SampledSignal s;
  for (int i = 0; i <= 100; ++i) {
    s.t_s.push_back(1e-4 * i);
    s.value.push_back(std::sin(0.37 * i) + 0.5);
  }
  const Window w{0.002, 0.002};
  const SampledMetrics ref = sampled_metrics(s, 0.001, w);
  SampledSignal tiny = s;
  for (double& v : tiny.value) v *= 0x1p-600;  // squares underflow to zero unscaled
  const SampledMetrics m = sampled_metrics(tiny, 0.001, w);
  CHECK(m.Q7star == std::ldexp(ref.Q7star, -600));
  CHECK(m.peak_to_peak == std::ldexp(ref.peak_to_peak, -600));
  SampledSignal huge = s;
  for (double& v : huge.value) v *= 1e200;
  CHECK_THROWS_WITH_AS(sampled_metrics(huge, 0.001, w, "h.csv"),
                       "numerical error: h.csv: window at t = 0.001: Q7 (the windowed mean square) overflows the largest "
                       "double (values up to 1.4970241087570002e+200)",
                       NumericalError);
  // Neighbouring samples near -max and +max: interpolation must not overflow into inf or nan.
  SampledSignal edge;
  for (int i = 0; i <= 100; ++i) {
    edge.t_s.push_back(1e-4 * i);
    edge.value.push_back(i % 2 ? 1.5e308 : -1.5e308);
  }
  CHECK_THROWS_AS(sampled_metrics(edge, 0.00105, w), NumericalError);
}

TEST_CASE("controlled impacts (Table 5): eq 20, gamma and psi_hat against the paper") {
  const std::vector<ControlledResult> r = run_controlled_impacts(paper_scene(), table5_cases(), ControlledOptions{});
  REQUIRE(r.size() == 11);
  const double psidd0[] = {-2500, -2000, -1500, -1000, -500, 0, 500, 1000, 1500, 2000, 2500};
  const double Te[] = {-625, -500, -375, -250, -125, 0, 125, 250, 375, 500, 625};
  // Table 5's psi_hat is measured from the far boundary: psi_hat - delta/2 in clunk's convention.
  const double psi_hat[] = {-1.219e-3, -1.204e-3, -1.189e-3, -1.175e-3, -1.162e-3, -1.149e-3, -1.138e-3, -1.128e-3, -1.119e-3, -1.110e-3, -1.103e-3};
  const double gamma[] = {0.0229, 0.0286, 0.0379, 0.0572, 0.1140, 90.0, 179.8888, 179.9431, 179.9621, 179.9716, 179.9772};
  for (std::size_t i = 0; i < 11; ++i) {
    CAPTURE(i + 1);
    CHECK(r[i].impacted);
    // Rounded table inputs (alpha = 1.667e-4, beta = -1.225, ...) shift eq 20 by up to 0.2 %.
    CHECK(r[i].psi_ddot0_rad_s2 == doctest::Approx(psidd0[i]).epsilon(2e-3).scale(1.0));
    CHECK(r[i].Te_N_m == doctest::Approx(Te[i]).epsilon(2e-3).scale(1.0));
    CHECK(r[i].psi_hat_rad - 0.0005 == doctest::Approx(psi_hat[i]).epsilon(6e-4));
    CHECK(r[i].impact_velocity_rad_s == doctest::Approx(-1.0).epsilon(0.01));  // c23 acts across the gap
    if (i != 5) CHECK(r[i].gamma_deg == doctest::Approx(gamma[i]).epsilon(0.02));  // case 6: see doc/paper.md
  }
  // Fig. 16: the larger the relative acceleration into the impact, the larger the twist.
  for (std::size_t i = 1; i < 11; ++i) CHECK(std::abs(r[i].psi_hat_rad) < std::abs(r[i - 1].psi_hat_rad));
}

TEST_CASE("two clearances (Section 5.3): the paper's impact times for k23 and k45") {
  const Scene sc = load_scene(std::string(CLUNK_SOURCE_DIR) + "/doc/scenes/two-clearances.toml");
  const Solution sol = test::run_scene(sc);
  ImpactOptions io;
  io.element = 1;
  const ImpactAnalysis k23 = analyse_impacts(sol, io);
  io.element = 3;
  const ImpactAnalysis k45 = analyse_impacts(sol, io);
  REQUIRE(k23.impacts.size() >= 3);
  // Paper: k23 primary 0.06978 s, secondaries 0.0727 and 0.07642 s.
  CHECK(k23.impacts[0].kind == ImpactKind::primary);
  CHECK(k23.impacts[0].t_s == doctest::Approx(0.06978).epsilon(1e-4));
  CHECK(k23.impacts[1].kind == ImpactKind::secondary);
  CHECK(k23.impacts[1].t_s == doctest::Approx(0.0727).epsilon(5e-4));
  CHECK(k23.impacts[2].t_s == doctest::Approx(0.07642).epsilon(1e-4));
  // Paper: k45 primary 0.07293 s, secondaries 0.07739 and 0.08062 s (clunk also resolves shallower ones).
  REQUIRE(!k45.impacts.empty());
  CHECK(k45.impacts[0].kind == ImpactKind::primary);
  CHECK(k45.impacts[0].t_s == doctest::Approx(0.07293).epsilon(1e-4));
  const auto has = [&](double t) {
    for (const Impact& im : k45.impacts)
      if (im.kind == ImpactKind::secondary && std::abs(im.t_s - t) < 1e-5) return true;
    return false;
  };
  CHECK(has(0.07739));
  CHECK(has(0.08062));
}

TEST_CASE("three clearances: exact solver against a tight BDF, and the energy balance") {
  Scene sc = paper_scene();
  std::vector<Element> els = sc.model->elements();
  els[0].clearance_rad = 0.002;  // k12
  els[3].clearance_rad = 0.005;  // k45
  sc.model = std::make_shared<const Model>(sc.model->inertias(), els);
  sc.t_end_s = 0.2;
  const Solution ex = test::run_scene(sc);
  int elements_with_events[5] = {0, 0, 0, 0, 0};
  for (const Event& e : ex.events()) elements_with_events[e.element] = 1;
  CHECK(elements_with_events[0] + elements_with_events[1] + elements_with_events[3] == 3);
  BdfOptions b;
  b.rtol = 1e-10;
  b.hmax_s = 1e-5;
  b.events = BdfEvents::located;
  const BdfSolution bd = simulate_bdf(sc.model, sc.excitation, sc.initial_state(), 0.0, 0.2, b);
  const EventComparison c = compare_events(ex.events(), bd.events());
  CHECK(c.same_sequence());
  CHECK(c.max_time_error_s < 1e-7);
  const EnergyBalance eb = energy_balance(ex);
  CHECK(std::abs(eb.residual_J()) <= 1e-9 * std::max(std::abs(eb.work_in_J), eb.dissipated_J));
}
