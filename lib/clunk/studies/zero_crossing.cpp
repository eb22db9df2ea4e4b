#include "clunk/studies/zero_crossing.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <utility>

#include "clunk/errors.hpp"
#include "clunk/metrics/signals_internal.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/simulation.hpp"
#include "clunk/solver/event_locator.hpp"
#include "clunk/util/workers.hpp"

namespace clunk {

using cd = std::complex<double>;

Scene with_clearances(const Scene& scene, const std::vector<double>& clearance_rad) {
  const Model& m = *scene.model;
  if (static_cast<int>(clearance_rad.size()) != m.n_elements())
    throw InputError(scene.source, "element", "one clearance per element expected");
  std::vector<Element> elements = m.elements();
  for (std::size_t e = 0; e < elements.size(); ++e) {
    if (elements[e].curve && clearance_rad[e] != 0.0)
      throw InputError(scene.source, "element." + elements[e].name + ".clearance",
                       "a curve element has no clearance to place (its curve is its characteristic)");
    elements[e].clearance_rad = clearance_rad[e];
  }
  Scene out = scene;
  out.model = std::make_shared<const Model>(m.inertias(), std::move(elements), scene.source);
  return out;
}

Scene linear_reference_scene(const Scene& scene) {
  Scene out = with_clearances(scene, std::vector<double>(static_cast<std::size_t>(scene.model->n_elements()), 0.0));
  // The phase is that of a mode of one linear system: a curve would still switch pieces.
  for (int e : out.model->nonlinear_elements())
    throw InputError(scene.source, "element." + out.model->element(e).name + ".curve",
                     "the linear reference needs every other element linear, and this curve has " +
                         std::to_string(out.model->pieces(e).size()) + " pieces; give the element a linear k for the study");
  return out;
}

namespace {

Eigen::RowVectorXcd twist_row(const Model& m, const SpectralPropagator& P, int element) {
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(P.n_state());
  g.head(m.n_inertias()) = m.twist_row(element);  // with the element's gains (ratios, general twists)
  return P.functional(g);
}

// Modal index q (into eigenvalues()) of the n-th oscillatory mode by |lambda| (Im > 0 member) and of its
// conjugate partner.
std::pair<int, int> oscillatory_pair(const SpectralPropagator& P, int n) {
  const Eigen::VectorXcd& l = P.eigenvalues();
  std::vector<int> up;
  for (int q = 0; q < l.size(); ++q)
    if (l(q).imag() > 0.0) up.push_back(q);
  std::stable_sort(up.begin(), up.end(), [&](int a, int b) { return std::abs(l(a)) < std::abs(l(b)); });
  if (n < 1 || n > static_cast<int>(up.size()))
    throw InputError("options", "mode", "mode " + std::to_string(n) + " requested, the configuration has " +
                                            std::to_string(up.size()) + " oscillatory modes");
  const int q = up[static_cast<std::size_t>(n - 1)];
  int partner = -1;
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < l.size(); ++r) {
    if (l(r).imag() >= 0.0) continue;
    const double d = std::abs(l(r) - std::conj(l(q)));
    if (d < best) best = d, partner = r;
  }
  if (partner < 0) throw NumericalError("oscillatory mode without a conjugate partner");
  return {q, partner};
}

double wrap_deg(double a_rad) {
  double d = a_rad * 180.0 / std::numbers::pi;
  if (d <= -180.0) d += 360.0;
  if (d > 180.0) d -= 360.0;
  return d;
}

}  // namespace

ModeTransient mode_transient(const Solution& sol, int element, int mode, double t) {
  const Segment& seg = sol.segments()[sol.segment_index(t)];
  const SpectralPropagator& P = *seg.propagator;
  const auto [q, r] = oscillatory_pair(P, mode);
  const Eigen::RowVectorXcd p = twist_row(sol.model(), P, element);
  const int m0 = P.n_rigid() + P.n_free();
  const double tau = t - seg.t_begin_s;
  // xi(tau) = e^{l tau} h - b0/l - b1/l^2 - b1 tau/l with h = xi0 + b0/l + b1/l^2 (spectral_propagator.hpp)
  const auto transient = [&](int k) {
    const cd l = P.eigenvalues()(k);
    const int j = m0 + k;
    const cd h = seg.coeffs.c0(j) + seg.coeffs.b0(j) / l + seg.coeffs.b1(j) / (l * l);
    return p(j) * h * std::exp(l * tau);
  };
  ModeTransient out;
  out.lambda = P.eigenvalues()(q);
  out.z = transient(q) + std::conj(transient(r));
  out.psi_dot_rad_s = (out.lambda * out.z).real();
  return out;
}

std::vector<ZeroCrossing> zero_crossings(const Solution& sol, int element, int mode, double t_from, std::size_t max_count) {
  std::vector<ZeroCrossing> out;
  const Model& m = sol.model();
  EventLocator loc;
  constexpr double kTol_s = 1e-13, kResume_s = 1e-9;
  double t = std::max(t_from, sol.t_begin());
  while (out.size() < max_count && t < sol.t_end()) {
    const std::size_t si = sol.segment_index(t);
    const Segment& seg = sol.segments()[si];
    const SpectralPropagator& P = *seg.propagator;
    loc.bind(&P, &seg.coeffs, kTol_s, seg.t_begin_s);
    Witness w;
    w.element = element;
    w.p = twist_row(m, P, element);
    loc.prepare(w);
    const double tau_end = seg.t_end_s - seg.t_begin_s;
    double tau = t - seg.t_begin_s;
    const double h0 = P.max_rate() > 0.0 ? 0.5 * std::numbers::pi / P.max_rate() : tau_end;
    double h = h0;
    bool found = false;
    Sample a = loc.sample(tau);
    double psi = real_dot(w.p, a.c);
    while (psi == 0.0 && tau < tau_end) {  // exactly on zero: step past it
      charge_analysis_scan(loc, sol, P, seg.t_begin_s + tau);
      tau = std::min(tau_end, tau + kResume_s);
      a = loc.sample(tau);
      psi = real_dot(w.p, a.c);
    }
    w.sigma = psi > 0.0 ? 1.0 : -1.0;
    while (tau < tau_end && psi != 0.0) {
      const double b_tau = std::min(tau_end, tau + h);
      charge_analysis_scan(loc, sol, P, seg.t_begin_s + tau);
      const Sample b = loc.sample(b_tau);
      const std::optional<double> root = loc.find_first(w, a, b);
      if (root) {
        ZeroCrossing z;
        z.t_s = seg.t_begin_s + *root;
        z.direction = w.sigma > 0.0 ? -1 : 1;
        const Sample at = loc.sample(*root);
        z.psi_dot_rad_s = real_dot(w.p, at.cdot);
        const ModeTransient mt = mode_transient(sol, element, mode, std::min(z.t_s, sol.t_end()));
        z.phase_deg = wrap_deg(std::arg(-static_cast<double>(z.direction) * mt.z));
        z.amplitude_rad = std::abs(mt.z);
        z.mode_psi_dot_rad_s = mt.psi_dot_rad_s;
        z.during_ramp = seg.u1_N_m_s.size() > 0 && seg.u1_N_m_s.cwiseAbs().maxCoeff() > 0.0;
        out.push_back(z);
        t = z.t_s + kResume_s;
        found = true;
        break;
      }
      if (loc.last_excluded_at_once()) h = std::min(2.0 * h, 16.0 * h0);
      tau = b_tau;
      a = b;
    }
    if (found) continue;
    if (si + 1 >= sol.segments().size()) break;
    t = sol.segments()[si + 1].t_begin_s;
  }
  return out;
}

std::size_t ZeroCrossingGrid::size() const {
  return Tm_N_m.size() * ratios.size() * ramp_times_s.size() * ((tip_out ? 1u : 0u) + (tip_in ? 1u : 0u));
}

void ZeroCrossingGrid::validate(const std::string& source) const {
  const auto check = [&](const std::vector<double>& v, const char* field, const char* what, auto ok) {
    if (v.empty()) throw InputError(source, field, "needs at least one value");
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]) || !ok(v[i]))
        throw InputError(source, std::string(field) + "[" + std::to_string(i + 1) + "]", std::string("must be ") + what);
  };
  check(Tm_N_m, "Tm", "finite and > 0 (the direction gives the sign)", [](double x) { return x > 0.0; });
  check(ratios, "ratios", "finite and > 0 (dTm = -ratio Tm: the torque changes against its initial sign)", [](double x) { return x > 0.0; });
  check(ramp_times_s, "ramp_times", "finite and > 0 (s)", [](double x) { return x > 0.0; });
  if (!tip_out && !tip_in) throw InputError(source, "direction", "needs tip-out, tip-in or both");
  if (size() > 1000000) throw InputError(source, "grid", "too large: " + std::to_string(size()) + " cases (at most 10^6)");
}

ZeroCrossingGrid default_zero_crossing_grid() {
  ZeroCrossingGrid g;
  const auto lin = [](double a, double b, int n) {
    std::vector<double> v;
    for (int i = 0; i < n; ++i) v.push_back(n == 1 ? a : a + (b - a) * i / (n - 1));
    return v;
  };
  g.Tm_N_m = lin(40.0, 120.0, 16);
  g.ratios = lin(1.0 / 1.4, 1.4, 25);
  g.ramp_times_s = lin(0.005, 0.1, 25);
  return g;
}

ZeroCrossingMap run_zero_crossing_map(const Scene& scene, const ZeroCrossingGrid& grid, const ZeroCrossingOptions& o) {
  grid.validate("grid");
  if (!scene.ramp || scene.excitation.channels().size() != 1)
    throw InputError(scene.source, "excitation", "the zero-crossing study needs a single ramp excitation");
  const Model& model = *scene.model;
  if (o.element < 0 || o.element >= model.n_elements() || !model.element(o.element).has_clearance())
    throw InputError("options", "element", "must be a clearance element");
  if (o.threads < 1) throw InputError("options", "threads", "must be >= 1");
  std::string err;
  if (!o.metrics.window.IsValid(&err)) throw InputError("metrics", "window", err);
  ImpactOptions io = o.impacts;
  io.element = o.element;
  MetricOptions mo = o.metrics;
  mo.element = o.element;

  // One scene per ramp time (tb moved, ta kept), and its linear reference; validated here, before any run.
  const double ta = scene.ramp->ta_s;
  std::vector<Scene> base, linear;
  for (double T : grid.ramp_times_s) {
    base.push_back(with_parameters(scene, {{"excitation.0.tb", ta + T}}));
    linear.push_back(linear_reference_scene(base.back()));
  }
  ZeroCrossingMap out;
  out.grid = grid;
  {
    const ModalAnalysis ma = analyse_modes(*linear.front().model, linear.front().model->all_contact());
    std::vector<const DampedMode*> osc;
    for (const DampedMode& d : ma.damped)
      if (d.oscillatory) osc.push_back(&d);
    if (o.mode < 1 || o.mode > static_cast<int>(osc.size()))
      throw InputError("options", "mode", "mode " + std::to_string(o.mode) + " requested, the linear reference has " +
                                              std::to_string(osc.size()) + " oscillatory modes");
    out.mode_f_Hz = osc[static_cast<std::size_t>(o.mode - 1)]->f_n_Hz;
    out.mode_zeta = osc[static_cast<std::size_t>(o.mode - 1)]->zeta;
  }

  const std::size_t nT = grid.Tm_N_m.size(), nr = grid.ratios.size(), nt = grid.ramp_times_s.size();
  const std::size_t per_direction = nT * nr * nt;
  std::vector<int> directions;
  if (grid.tip_out) directions.push_back(-1);
  if (grid.tip_in) directions.push_back(1);
  const std::size_t n = per_direction * directions.size();
  out.cases.resize(n);
  struct Workspaces {  // per thread: one per ramp time, of the placed and of the linear scene
    std::vector<std::unique_ptr<Workspace>> ws, ws_lin;
  };
  std::size_t done = 0;
  parallel_for(
      n, std::min<int>(o.threads, static_cast<int>(std::min<std::size_t>(n, 256))),
      [&] { return Workspaces{std::vector<std::unique_ptr<Workspace>>(nt), std::vector<std::unique_ptr<Workspace>>(nt)}; },
      [&](std::size_t i, Workspaces& w) {
        auto& ws = w.ws;
        auto& ws_lin = w.ws_lin;
        ZeroCrossingCase c;
        const std::size_t rest = i % per_direction;
        const std::size_t iT = rest / (nr * nt), ir = rest / nt % nr, it = rest % nt;
        c.direction = directions[i / per_direction];
        // tip-out: Tm > 0 ramping down through zero; tip-in: its negative, ramping up
        c.Tm_N_m = -c.direction * grid.Tm_N_m[iT];
        c.dTm_N_m = -grid.ratios[ir] * c.Tm_N_m;
        c.ramp_time_s = grid.ramp_times_s[it];
        if (!ws[it]) ws[it] = std::make_unique<Workspace>(*base[it].model);
        if (!ws_lin[it]) ws_lin[it] = std::make_unique<Workspace>(*linear[it].model);
        const Scene lc = linear[it].with_ramp(c.Tm_N_m, c.dTm_N_m);
        const Solution ls = simulate(lc, {}, ws_lin[it].get());
        const std::vector<ZeroCrossing> zc = zero_crossings(ls, o.element, o.mode, ta, 1);
        if (!zc.empty()) c.crossing = zc.front();
        const Scene sc = base[it].with_ramp(c.Tm_N_m, c.dTm_N_m);
        const Solution s = simulate(sc, {}, ws[it].get());
        c.events = s.events().size();
        const ImpactAnalysis ia = analyse_impacts(s, io);
        if (ia.d) {
          c.d = ia.impacts[*ia.d];
          c.metrics = impact_metrics(s, *c.d, contact_end(s, *c.d, o.element), mo);
        }
        out.cases[i] = std::move(c);
      },
      [&](std::size_t) {
        if (o.progress) o.progress(++done, n);
      });
  return out;
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

ZeroCrossingSummary summarise(const ZeroCrossingMap& map, int direction) {
  ZeroCrossingSummary s;
  s.direction = direction;
  const std::size_t nr = map.grid.ratios.size(), nt = map.grid.ramp_times_s.size();
  std::vector<const ZeroCrossingCase*> cs;
  for (const ZeroCrossingCase& c : map.cases)
    if (c.direction == direction) cs.push_back(&c);
  s.cases = static_cast<int>(cs.size());
  double max4 = 0.0, max7 = 0.0;
  for (const ZeroCrossingCase* c : cs) {
    s.with_crossing += c->crossing ? 1 : 0;
    if (!c->metrics) continue;
    ++s.with_impact;
    max4 = std::max(max4, std::abs(c->metrics->Q4));
    max7 = std::max(max7, std::abs(c->metrics->Q7star));
  }
  std::vector<std::vector<double>> b4(12), b7(12), b7c(12), bshare(12), r7c(nt);
  std::vector<double> gaps, cell_rate, cell_q;
  std::vector<double> rsin(nt, 0.0), rcos(nt, 0.0);
  std::vector<double> lr, lq, cosv, sinv, qn;
  // Q7* normalised by the largest of its (Tm, ratio) cell over the ramp times
  std::map<std::size_t, double> cell_max, cell_rate_max;
  for (std::size_t i = 0; i < cs.size(); ++i)
    if (cs[i]->metrics && cs[i]->crossing) {
      cell_max[i / nt] = std::max(cell_max[i / nt], cs[i]->metrics->Q7star);
      cell_rate_max[i / nt] = std::max(cell_rate_max[i / nt], std::abs(cs[i]->crossing->psi_dot_rad_s));
    }
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const ZeroCrossingCase* c = cs[i];
    if (!c->metrics || !c->crossing) continue;
    int bin = static_cast<int>(std::floor((c->crossing->phase_deg + 180.0) / 30.0));
    bin = std::clamp(bin, 0, 11);
    b4[static_cast<std::size_t>(bin)].push_back(max4 > 0 ? std::abs(c->metrics->Q4) / max4 : 0.0);
    b7[static_cast<std::size_t>(bin)].push_back(max7 > 0 ? c->metrics->Q7star / max7 : 0.0);
    if (c->crossing->psi_dot_rad_s != 0.0)
      bshare[static_cast<std::size_t>(bin)].push_back(c->crossing->mode_psi_dot_rad_s / c->crossing->psi_dot_rad_s);
    gaps.push_back(c->d->t_s - c->crossing->t_s);
    if (cell_max[i / nt] > 0 && cell_rate_max[i / nt] > 0) {
      cell_q.push_back(c->metrics->Q7star / cell_max[i / nt]);
      cell_rate.push_back(std::abs(c->crossing->psi_dot_rad_s) / cell_rate_max[i / nt]);
    }
    if (c->metrics->Q7star > 0 && c->crossing->psi_dot_rad_s != 0) {
      lr.push_back(std::log(std::abs(c->crossing->psi_dot_rad_s)));
      lq.push_back(std::log(c->metrics->Q7star));
    }
    const double cm = cell_max[i / nt];
    const double ph = c->crossing->phase_deg * std::numbers::pi / 180.0;
    rsin[i % nt] += std::sin(ph);
    rcos[i % nt] += std::cos(ph);
    if (cm > 0) {
      b7c[static_cast<std::size_t>(bin)].push_back(c->metrics->Q7star / cm);
      r7c[i % nt].push_back(c->metrics->Q7star / cm);
      cosv.push_back(std::cos(ph));
      sinv.push_back(std::sin(ph));
      qn.push_back(c->metrics->Q7star / cm);
    }
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int b = 0; b < 12; ++b) {
    PhaseBin pb;
    pb.lo_deg = -180.0 + 30.0 * b;
    pb.hi_deg = pb.lo_deg + 30.0;
    pb.cases = static_cast<int>(b7[static_cast<std::size_t>(b)].size());
    pb.median_Q4 = median(b4[static_cast<std::size_t>(b)]);
    pb.median_Q7star = median(b7[static_cast<std::size_t>(b)]);
    pb.median_Q7star_cell = median(b7c[static_cast<std::size_t>(b)]);
    pb.median_mode_share = median(bshare[static_cast<std::size_t>(b)]);
    if (pb.cases >= 10 && pb.median_Q7star_cell < lo) lo = pb.median_Q7star_cell, s.mildest_bin = b;
    if (pb.cases >= 10 && pb.median_Q7star_cell > hi) hi = pb.median_Q7star_cell, s.harshest_bin = b;
    s.bins.push_back(pb);
  }
  for (std::size_t k = 0; k < nt; ++k) {
    RampRow rr;
    rr.ramp_time_s = map.grid.ramp_times_s[k];
    rr.cases = static_cast<int>(r7c[k].size());
    rr.mean_phase_deg = std::atan2(rsin[k], rcos[k]) * 180.0 / std::numbers::pi;
    rr.median_Q7star_cell = median(r7c[k]);
    s.ramps.push_back(rr);
  }
  std::vector<double> effects;
  for (std::size_t cell = 0; cell * nt < cs.size(); ++cell) {
    double mn = std::numeric_limits<double>::infinity(), mx = 0.0;
    bool all = true;
    for (std::size_t k = 0; k < nt; ++k) {
      const ZeroCrossingCase* c = cs[cell * nt + k];
      if (!c->metrics || !(c->metrics->Q7star > 0)) {
        all = false;
        break;
      }
      mn = std::min(mn, c->metrics->Q7star);
      mx = std::max(mx, c->metrics->Q7star);
    }
    if (all) effects.push_back(mx / mn);
  }
  (void)nr;
  s.ramp_effect_median = median(effects);
  s.ramp_effect_max = effects.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(effects.begin(), effects.end());
  s.corr_log_rate = pearson(lr, lq);
  s.corr_cos_phase = pearson(cosv, qn);
  s.corr_sin_phase = pearson(sinv, qn);
  s.corr_cell_rate = pearson(cell_rate, cell_q);
  if (!gaps.empty()) {
    s.gap_time_min_s = *std::min_element(gaps.begin(), gaps.end());
    s.gap_time_max_s = *std::max_element(gaps.begin(), gaps.end());
    s.gap_time_median_s = median(gaps);
  }
  return s;
}

}  // namespace clunk
