// The paper's open questions: the zero-crossing study and the clearance-location study.
#include <doctest/doctest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <string>

#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/impacts.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/simulation.hpp"
#include "clunk/studies/clearance_location.hpp"
#include "clunk/studies/zero_crossing.hpp"

using namespace clunk;

namespace {

// Root of a decreasing-through-zero function on [a, b] by bisection (independent of the library's Brent).
double bisect(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm > 0) == (fa > 0)) a = m, fa = fm;
    else b = m;
  }
  return 0.5 * (a + b);
}

double wrap_deg(double rad) {
  double d = std::remainder(rad, 2.0 * std::numbers::pi) * 180.0 / std::numbers::pi;
  return d <= -180.0 ? d + 360.0 : d;
}

double angle_diff_deg(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }

}  // namespace

TEST_CASE("linear reference: the zero crossing of a free two-inertia pair under a ramp against its closed form") {
  // J1 -k12- J2, no ground, undamped. The twist obeys mu psi'' + k psi = F(t) with mu = J1 J2/(J1+J2),
  // F = T J2/(J1+J2). Started at the steady twist F(0)/k at rest, during the ramp (slope s of T)
  //   psi(t) = F(t)/k - F'/(k w) sin(w (t - ta)),  w = sqrt(k/mu),  F' = s J2/(J1+J2),
  // so the crossing solves F0 + F' (tau - sin(w tau)/w) = 0 (monotone in tau: a unique root), and the mode's
  // transient is A sin(w tau) = Re(A e^{i(w tau - pi/2)}), A = |F'|/(k w): phase w tau - 90 deg (tip-out).
  const double J1 = 0.2, J2 = 0.05, k = 8000.0, Tm = 80.0, dTm = -112.0, ta = 0.025, tb = 0.075;
  const double F0 = Tm * J2 / (J1 + J2), psi0 = F0 / k;
  const std::string text = R"(
name = "free pair"
[[inertia]]
name = "J1"
J = 0.2
[[inertia]]
name = "J2"
J = 0.05
[[element]]
name = "k12"
from = "J1"
to = "J2"
k = 8000.0
c = 0.0
clearance = 0.001
[excitation]
type = "ramp"
inertia = "J1"
Tm = 80.0
dTm = -112.0
ta = 0.025
tb = 0.075
[initial]
type = "given"
theta = [0.002, 0.0]  # F0/k = 16/8000: at its steady twist
[time]
t_end = 0.1
)";
  const Scene sc = parse_scene(text, "two-inertia.toml");
  const Scene lin = linear_reference_scene(sc);
  CHECK(lin.model->clearance_elements().empty());
  const Solution sol = simulate(lin);
  CHECK(sol.events().empty());
  const std::vector<ZeroCrossing> zc = zero_crossings(sol, 0, 1, ta, 1);
  REQUIRE(zc.size() == 1);

  const double mu = J1 * J2 / (J1 + J2), w = std::sqrt(k / mu), Fs = dTm / (tb - ta) * J2 / (J1 + J2);
  REQUIRE(psi0 == 0.002);
  const auto psi = [&](double tau) { return psi0 + (Fs / k) * (tau - std::sin(w * tau) / w); };
  const double tau0 = bisect(psi, 0.0, tb - ta);
  CHECK(zc[0].t_s == doctest::Approx(ta + tau0).epsilon(1e-12));
  CHECK(std::abs(zc[0].t_s - (ta + tau0)) < 1e-11);
  CHECK(zc[0].direction == -1);
  CHECK(zc[0].during_ramp);
  CHECK(zc[0].psi_dot_rad_s == doctest::Approx(Fs / k * (1.0 - std::cos(w * tau0))).epsilon(1e-9));
  const double A = std::abs(Fs) / (k * w);
  CHECK(zc[0].amplitude_rad == doctest::Approx(A).epsilon(1e-9));
  CHECK(angle_diff_deg(zc[0].phase_deg, wrap_deg(w * tau0 - 0.5 * std::numbers::pi)) < 1e-6);
  CHECK(zc[0].mode_psi_dot_rad_s == doctest::Approx(-Fs / k * std::cos(w * tau0)).epsilon(1e-9));
}

TEST_CASE("phase at a crossing: a damped oscillator under a ramp, by hand") {
  // J psi'' + c psi' + k psi = T(t) on one grounded inertia. During the ramp (slope s) the affine part is
  // psi_p = (T(t) - c s/k)/k; from the static state at ta the transient starts at x = c s/k^2 with rate -s/k.
  // With lambda = -sigma + i wd and Z = x + i y: Re(lambda Z) = -s/k gives y = (s/k - sigma x)/wd... taken
  // exactly as Re(lambda Z) = Re(lambda) x - Im(lambda) y. Then psi = psi_p + Re(Z e^{lambda tau}) and the
  // phase at a descending crossing is arg(Z e^{lambda tau}).
  const double J = 0.05, k = 7180.0, c = 1.5, Tm = 100.0, dTm = -150.0, ta = 0.01, tb = 0.06;
  const std::string text = R"(
[[inertia]]
name = "J1"
J = 0.05
[[element]]
name = "k1"
from = "J1"
to = "ground"
k = 7180.0
c = 1.5
clearance = 0.002
[excitation]
type = "ramp"
inertia = "J1"
Tm = 100.0
dTm = -150.0
ta = 0.01
tb = 0.06
[time]
t_end = 0.2
)";
  const Scene sc = parse_scene(text, "oscillator.toml");
  const Solution sol = simulate(linear_reference_scene(sc));
  const std::vector<ZeroCrossing> zc = zero_crossings(sol, 0, 1, ta, 10);
  REQUIRE(!zc.empty());

  const double s = dTm / (tb - ta);
  const std::complex<double> lambda = (-c + std::sqrt(std::complex<double>(c * c - 4.0 * J * k))) / (2.0 * J);
  const double x = c * s / (k * k), y = (lambda.real() * x + s / k) / lambda.imag();
  const std::complex<double> Z(x, y);
  const auto psi = [&](double tau) { return (Tm + s * tau - c * s / k) / k + (Z * std::exp(lambda * tau)).real(); };
  // the first sign change of the hand solution, bracketed on a fine grid
  double lo = 0.0;
  while (psi(lo + 1e-5) > 0.0) lo += 1e-5;
  REQUIRE(lo < tb - ta);
  const double tau0 = bisect(psi, lo, lo + 1e-5);
  CHECK(std::abs(zc[0].t_s - (ta + tau0)) < 1e-11);
  CHECK(zc[0].direction == -1);
  const std::complex<double> z = Z * std::exp(lambda * tau0);
  CHECK(angle_diff_deg(zc[0].phase_deg, wrap_deg(std::arg(z))) < 1e-6);
  CHECK(zc[0].amplitude_rad == doctest::Approx(std::abs(z)).epsilon(1e-9));
  CHECK(zc[0].mode_psi_dot_rad_s == doctest::Approx((lambda * z).real()).epsilon(1e-9));
  // the transient plus the affine part is the whole solution: psi_dot = s/k + the mode's rate
  CHECK(zc[0].psi_dot_rad_s == doctest::Approx(s / k + zc[0].mode_psi_dot_rad_s).epsilon(1e-9));
  // later crossings alternate in direction and are strictly increasing in time
  for (std::size_t i = 1; i < zc.size(); ++i) {
    CHECK(zc[i].direction == -zc[i - 1].direction);
    CHECK(zc[i].t_s > zc[i - 1].t_s);
    CHECK(std::abs(sol.twist(0, zc[i].t_s)) < 1e-12);
  }
}

TEST_CASE("delta -> 0: the first primary impact converges to the linear reference's zero crossing") {
  // In contact the clearance model is the linear one shifted by delta/2 (eq 10), so the gap entry c is the
  // linear crossing t0 itself (to rounding). The gap is then crossed in t_d - t0: for a large delta the
  // in-gap acceleration rules (delta ~ a t^2: sqrt(delta)), for a small one the crossing rate psi_dot(t0)
  // (t_d - t0 -> delta / |psi_dot(t0)|, first order).
  const Scene paper = paper_scene();
  const Solution lin = simulate(linear_reference_scene(paper));
  const std::vector<ZeroCrossing> zc = zero_crossings(lin, 1, 1, paper.ramp->ta_s, 1);
  REQUIRE(zc.size() == 1);
  const double t0 = zc[0].t_s, rate = std::abs(zc[0].psi_dot_rad_s);
  double previous = 1.0, previous_rel = 1.0;
  for (double delta : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9}) {
    CAPTURE(delta);
    const Scene sc = with_parameters(paper, {{"element.k23.clearance", delta}});
    const Solution sol = simulate(sc);
    ImpactOptions io;
    io.element = 1;
    const ImpactAnalysis ia = analyse_impacts(sol, io);
    REQUIRE(ia.d);
    REQUIRE(ia.t_c_s);
    const double td = ia.impacts[*ia.d].t_s, err = td - t0, rel = std::abs(err * rate / delta - 1.0);
    MESSAGE("delta " << delta << ": t_c - t0 = " << *ia.t_c_s - t0 << " s, t_d - t0 = " << err << " s, (t_d - t0) |psi_dot| / delta - 1 = " << rel);
    CHECK(std::abs(*ia.t_c_s - t0) < 1e-12);
    CHECK(err > 0.0);
    CHECK(err < previous / 2.5);  // at least the sqrt order, sqrt(10) = 3.16 per decade
    CHECK(rel < previous_rel);
    previous = err;
    previous_rel = rel;
  }
  CHECK(previous_rel < 1e-6);  // 5.7e-8 at delta = 1e-9
}

TEST_CASE("zero-crossing map: tip-in is the mirror of tip-out, and the result does not depend on the threads") {
  const Scene paper = paper_scene();
  ZeroCrossingGrid g;
  g.Tm_N_m = {60.0, 100.0};
  g.ratios = {1.2, 0.8};
  g.ramp_times_s = {0.02, 0.05};
  ZeroCrossingOptions o;
  o.element = 1;
  o.metrics.body = 2;
  o.threads = 1;
  const ZeroCrossingMap one = run_zero_crossing_map(paper, g, o);
  o.threads = 3;
  const ZeroCrossingMap three = run_zero_crossing_map(paper, g, o);
  REQUIRE(one.cases.size() == 16);
  // the mode's |lambda| from modal analysis and from the propagator of the linear reference agree
  const Solution lin = simulate(linear_reference_scene(paper.with_ramp(80.0, -80.0)));
  const ModeTransient mt = mode_transient(lin, 1, 1, 0.05);
  CHECK(one.mode_f_Hz == doctest::Approx(std::abs(mt.lambda) / (2.0 * std::numbers::pi)).epsilon(1e-10));
  CHECK(one.mode_f_Hz == doctest::Approx(10.0).epsilon(3e-3));  // the paper's 10 Hz mode
  const std::size_t half = one.cases.size() / 2;
  int impacts = 0;
  for (std::size_t i = 0; i < one.cases.size(); ++i) {
    const ZeroCrossingCase &a = one.cases[i], &b = three.cases[i];
    CHECK(a.Tm_N_m == b.Tm_N_m);
    REQUIRE(a.crossing.has_value() == b.crossing.has_value());
    if (a.crossing) CHECK(a.crossing->phase_deg == b.crossing->phase_deg);
    REQUIRE(a.metrics.has_value() == b.metrics.has_value());
    if (a.metrics) CHECK(a.metrics->Q7 == b.metrics->Q7);
    if (i >= half) continue;
    const ZeroCrossingCase& up = one.cases[i + half];
    CHECK(a.direction == -1);
    CHECK(up.direction == 1);
    CHECK(up.Tm_N_m == -a.Tm_N_m);
    CHECK(up.dTm_N_m == -a.dTm_N_m);
    REQUIRE(a.crossing.has_value() == up.crossing.has_value());
    if (a.crossing) {
      CHECK(up.crossing->t_s == doctest::Approx(a.crossing->t_s).epsilon(1e-12));
      CHECK(up.crossing->direction == -a.crossing->direction);
      CHECK(angle_diff_deg(up.crossing->phase_deg, a.crossing->phase_deg) < 1e-6);
    }
    REQUIRE(a.metrics.has_value() == up.metrics.has_value());
    if (!a.metrics) continue;
    ++impacts;
    CHECK(up.d->t_s == doctest::Approx(a.d->t_s).epsilon(1e-12));
    CHECK(up.metrics->Q4 == doctest::Approx(-a.metrics->Q4).epsilon(1e-8));
    CHECK(up.metrics->Q7star == doctest::Approx(a.metrics->Q7star).epsilon(1e-8));
  }
  CHECK(impacts > 0);
  // the summary counts every case with a crossing and an impact once, in its phase bin and its ramp row
  const ZeroCrossingSummary s = summarise(one, -1);
  int in_bins = 0, in_ramps = 0, both = 0;
  for (const PhaseBin& b : s.bins) in_bins += b.cases;
  for (const RampRow& r : s.ramps) in_ramps += r.cases;
  for (std::size_t i = 0; i < half; ++i) both += one.cases[i].crossing && one.cases[i].metrics ? 1 : 0;
  CHECK(s.cases == 8);
  CHECK(in_bins == both);
  CHECK(in_ramps == both);
  CHECK(s.ramps.size() == 2);
}

TEST_CASE("clearance location: the k23 row is clunk map on the paper scene, k23+k45 with 5 mrad the two-clearance scene") {
  const Scene paper = paper_scene();
  ClearanceLocationOptions o;
  o.grid = paper_map_grid();
  o.delta_rad = 0.001;
  o.second_delta_rad = 0.005;
  o.body = 2;
  o.threads = 2;
  const ClearanceLocationResult r = run_clearance_location(paper, o);
  REQUIRE(r.placements.size() == 15);  // 5 singles, 10 pairs
  const PlacementResult& k23 = r.placements[1];
  CHECK(k23.name == "k23");

  MapOptions mo;
  mo.impacts.element = 1;
  mo.metrics.element = 1;
  mo.metrics.body = 2;
  mo.simulation = simulation_options(paper);
  const MapResult map = run_map(paper, paper_map_grid(), mo);
  REQUIRE(map.cases.size() == k23.cases.size());
  for (std::size_t i = 0; i < map.cases.size(); ++i) {
    CAPTURE(i);
    const MapCase& m = map.cases[i];
    const LocationCase& c = k23.cases[i];
    CHECK(c.Tm_N_m == m.Tm_N_m);
    CHECK(c.dTm_N_m == m.dTm_N_m);
    REQUIRE(c.Q1.size() == 1);
    CHECK(c.Q1[0] == m.impacts.Q1);
    CHECK(c.events == m.events);
    REQUIRE(c.metrics.has_value() == (m.metrics.count("d") == 1));
    if (!c.metrics) continue;
    const ImpactMetrics& d = m.metrics.at("d");
    CHECK(c.d->t_s == m.impacts.impacts[*m.impacts.d].t_s);
    CHECK(c.metrics->Q4 == d.Q4);
    CHECK(c.metrics->Q5 == d.Q5);
    CHECK(c.metrics->Q6 == d.Q6);
    CHECK(c.metrics->Q7 == d.Q7);
  }

  // k23 (delta 1 mrad) + k45 (5 mrad): Section 5.3's scene, whose case is the map's M5,9
  const Scene two = two_clearances_scene();
  const PlacementResult* pair = nullptr;
  for (const PlacementResult& p : r.placements)
    if (p.name == "k23+k45") pair = &p;
  REQUIRE(pair != nullptr);
  const Solution sol = simulate(two);  // Tm = 120, dTm = -1.4 Tm
  const std::size_t idx = 4 * 9 + 8;     // Tm = 120 (row 5), ratio 1.4 (column 9)
  CHECK(pair->cases[idx].Tm_N_m == 120.0);
  CHECK(pair->cases[idx].events == sol.events().size());
  ImpactOptions io;
  io.element = 1;
  const ImpactAnalysis ia = analyse_impacts(sol, io);
  REQUIRE(ia.d);
  REQUIRE(pair->cases[idx].d);
  CHECK(pair->cases[idx].d->t_s == ia.impacts[*ia.d].t_s);

  // ranking: a permutation, harshest first
  REQUIRE(r.ranking.size() == r.placements.size());
  for (std::size_t i = 1; i < r.ranking.size(); ++i)
    if (r.placements[r.ranking[i]].with_impact > 0)
      CHECK(r.placements[r.ranking[i - 1]].mean_Q7star >= r.placements[r.ranking[i]].mean_Q7star);
}

TEST_CASE("zero-crossing and clearance-location studies refuse bad input") {
  const Scene paper = paper_scene();
  ZeroCrossingGrid g = default_zero_crossing_grid();
  g.ratios = {-0.5};
  ZeroCrossingOptions o;
  o.element = 1;
  CHECK_THROWS_AS(run_zero_crossing_map(paper, g, o), InputError);
  g = default_zero_crossing_grid();
  o.element = 0;  // k12 has no clearance
  CHECK_THROWS_AS(run_zero_crossing_map(paper, g, o), InputError);
  o.element = 1;
  o.mode = 6;  // five modes
  g.Tm_N_m = {80.0};
  g.ratios = {1.0};
  g.ramp_times_s = {0.05};
  CHECK_THROWS_AS(run_zero_crossing_map(paper, g, o), InputError);
  ClearanceLocationOptions co;
  co.grid = paper_map_grid();
  co.delta_rad = -1.0;
  CHECK_THROWS_AS(run_clearance_location(paper, co), InputError);
}
