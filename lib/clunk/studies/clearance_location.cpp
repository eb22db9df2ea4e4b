#include "clunk/studies/clearance_location.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <numeric>

#include "clunk/errors.hpp"
#include "clunk/simulation.hpp"
#include "clunk/studies/zero_crossing.hpp"
#include "clunk/util/workers.hpp"

namespace clunk {

std::vector<std::vector<int>> clearance_placements(const Model& model, bool pairs) {
  std::vector<std::vector<int>> out;
  // Every element that can take a clearance: not a curve (its curve is its characteristic).
  std::vector<int> can;
  for (int e = 0; e < model.n_elements(); ++e)
    if (!model.element(e).curve) can.push_back(e);
  for (int e : can) out.push_back({e});
  if (pairs)
    for (std::size_t a = 0; a < can.size(); ++a)
      for (std::size_t b = a + 1; b < can.size(); ++b) out.push_back({can[a], can[b]});
  return out;
}

Scene placement_scene(const Scene& scene, const std::vector<int>& elements, double delta, double second_delta) {
  std::vector<double> c(static_cast<std::size_t>(scene.model->n_elements()), 0.0);
  for (std::size_t i = 0; i < elements.size(); ++i) c[static_cast<std::size_t>(elements[i])] = i == 0 ? delta : second_delta;
  return with_clearances(scene, c);
}

namespace {

std::string placement_name(const Model& m, const std::vector<int>& elements) {
  std::string s;
  for (int e : elements) s += (s.empty() ? "" : "+") + m.element(e).name;
  return s;
}

LocationCase run_location_case(const Scene& psc, const std::vector<int>& elements, double Tm, double dTm,
                               const ClearanceLocationOptions& o) {
  LocationCase c;
  c.Tm_N_m = Tm;
  c.dTm_N_m = dTm;
  const Scene sc = psc.with_ramp(Tm, dTm);
  const Solution sol = simulate(sc);
  c.events = sol.events().size();
  for (std::size_t i = 0; i < elements.size(); ++i) {
    ImpactOptions io;
    io.element = elements[i];
    io.rebound_fraction = o.rebound_fraction;
    io.min_depth_fraction = o.min_depth_fraction;
    const ImpactAnalysis ia = analyse_impacts(sol, io);
    c.Q1.push_back(ia.Q1);
    if (ia.d && (!c.d || ia.impacts[*ia.d].t_s < c.d->t_s)) {
      c.d = ia.impacts[*ia.d];
      c.first = static_cast<int>(i);
    }
  }
  if (c.d) {
    MetricOptions mo;
    mo.element = elements[static_cast<std::size_t>(*c.first)];
    mo.body = o.body;
    mo.window = o.window;
    c.metrics = impact_metrics(sol, *c.d, contact_end(sol, *c.d, mo.element), mo);
  }
  return c;
}

void summarise(PlacementResult& p) {
  p.Q1_counts.assign(p.elements.size(), {});
  p.first_counts.assign(p.elements.size(), 0);
  double s4 = 0, s5 = 0, s6 = 0, s7 = 0, st = 0;
  for (const LocationCase& c : p.cases) {
    for (std::size_t i = 0; i < c.Q1.size(); ++i) ++p.Q1_counts[i][c.Q1[i]];
    if (!c.metrics) continue;
    ++p.first_counts[static_cast<std::size_t>(*c.first)];
    ++p.with_impact;
    s4 += std::abs(c.metrics->Q4);
    s5 += std::abs(c.metrics->Q5);
    s6 += c.metrics->Q6;
    s7 += c.metrics->Q7star;
    st += c.d->t_s;
    p.max_Q7star = std::max(p.max_Q7star, c.metrics->Q7star);
  }
  if (p.with_impact) {
    const double n = p.with_impact;
    p.mean_abs_Q4 = s4 / n, p.mean_abs_Q5 = s5 / n, p.mean_Q6 = s6 / n, p.mean_Q7star = s7 / n, p.mean_t_d_s = st / n;
  }
}

}  // namespace

ClearanceLocationResult run_clearance_location(const Scene& scene, const ClearanceLocationOptions& o) {
  o.grid.validate(scene.source);
  if (!scene.ramp) throw InputError(scene.source, "excitation.type", "the clearance-location study needs a ramp excitation");
  if (!(std::isfinite(o.delta_rad) && o.delta_rad > 0.0)) throw InputError("options", "delta", "must be finite and > 0 (rad)");
  if (!(std::isfinite(o.second_delta_rad) && o.second_delta_rad > 0.0))
    throw InputError("options", "second_delta", "must be finite and > 0 (rad)");
  if (o.body < 0 || o.body >= scene.model->n_inertias()) throw InputError("options", "body", "must be an inertia of the scene");
  if (o.threads < 1) throw InputError("options", "threads", "must be >= 1");
  std::string err;
  if (!o.window.IsValid(&err)) throw InputError("metrics", "window", err);

  ClearanceLocationResult out;
  out.grid = o.grid;
  std::vector<Scene> scenes;
  for (const std::vector<int>& els : clearance_placements(*scene.model, o.pairs)) {
    scenes.push_back(placement_scene(scene, els, o.delta_rad, o.second_delta_rad));
    PlacementResult p;
    p.elements = els;
    p.name = placement_name(*scene.model, els);
    out.placements.push_back(std::move(p));
  }
  const std::size_t nk = o.grid.ratios.size(), per = o.grid.Tm_N_m.size() * nk, n = per * scenes.size();
  for (PlacementResult& p : out.placements) p.cases.resize(per);
  std::size_t done = 0;
  parallel_for(
      n, std::min<int>(o.threads, static_cast<int>(std::min<std::size_t>(n, 256))),
      [&](std::size_t i) {
        const std::size_t pi = i / per, ci = i % per;
        const double Tm = o.grid.Tm_N_m[ci / nk], dTm = -o.grid.ratios[ci % nk] * Tm;
        out.placements[pi].cases[ci] = run_location_case(scenes[pi], out.placements[pi].elements, Tm, dTm, o);
      },
      [&](std::size_t) {
        if (o.progress) o.progress(++done, n);
      });
  for (PlacementResult& p : out.placements) summarise(p);
  out.ranking.resize(out.placements.size());
  std::iota(out.ranking.begin(), out.ranking.end(), std::size_t{0});
  std::stable_sort(out.ranking.begin(), out.ranking.end(), [&](std::size_t a, std::size_t b) {
    const PlacementResult &pa = out.placements[a], &pb = out.placements[b];
    if ((pa.with_impact > 0) != (pb.with_impact > 0)) return pa.with_impact > 0;
    return pa.mean_Q7star > pb.mean_Q7star;
  });
  return out;
}

}  // namespace clunk
