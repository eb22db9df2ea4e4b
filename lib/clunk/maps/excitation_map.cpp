#include "clunk/maps/excitation_map.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <utility>

#include "clunk/errors.hpp"
#include "clunk/metrics/impacts_internal.hpp"
#include "clunk/metrics/impulse_metrics_internal.hpp"
#include "clunk/solver/event_locator.hpp"
#include "clunk/util/workers.hpp"

namespace clunk {

void MapGrid::validate(const std::string& source) const {
  if (Tm_N_m.empty()) throw InputError(source, "map.Tm", "needs at least one value");
  if (ratios.empty()) throw InputError(source, "map.ratio", "needs at least one value");
  for (std::size_t j = 0; j < Tm_N_m.size(); ++j)
    if (!std::isfinite(Tm_N_m[j]) || Tm_N_m[j] == 0.0)
      throw InputError(source, "map.Tm[" + std::to_string(j + 1) + "]", "must be finite and non-zero");
  for (std::size_t k = 0; k < ratios.size(); ++k)
    if (!std::isfinite(ratios[k])) throw InputError(source, "map.ratio[" + std::to_string(k + 1) + "]", "must be finite");
  if (Tm_N_m.size() * ratios.size() > 10000)
    throw InputError(source, "map", "too large: " + std::to_string(Tm_N_m.size() * ratios.size()) + " cases (at most 10000)");
}

MapGrid paper_map_grid() {
  return {{40.0, 60.0, 80.0, 100.0, 120.0}, {1.0 / 1.4, 1.0 / 1.3, 1.0 / 1.2, 1.0 / 1.1, 1.0, 1.1, 1.2, 1.3, 1.4}};
}

double metric_value(const ImpactMetrics& m, const std::string& name) {
  if (name == "Q2") return m.Q2;
  if (name == "Q3") return m.Q3;
  if (name == "Q4") return m.Q4;
  if (name == "Q5") return m.Q5;
  if (name == "Q6") return m.Q6;
  if (name == "Q7") return m.Q7;
  if (name == "Q7*") return m.Q7star;
  throw InputError("metrics", "name", "unknown metric '" + name + "'");
}

std::vector<double> MapResult::normalised(const std::string& point, const std::string& metric) const {
  std::vector<double> v(cases.size(), std::numeric_limits<double>::quiet_NaN());
  double extreme = 0.0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    auto it = cases[i].metrics.find(point);
    if (it == cases[i].metrics.end()) continue;
    v[i] = metric_value(it->second, metric);
    if (std::abs(v[i]) > std::abs(extreme)) extreme = v[i];
  }
  for (double& x : v)
    if (!std::isnan(x)) x = extreme != 0.0 ? x / extreme : 0.0;
  return v;
}

namespace {

MapCase run_case(const Scene& scene, const MapGrid& grid, std::size_t index, const MapOptions& opt, Workspace& ws) {
  MapCase c;
  const std::size_t nk = grid.ratios.size();
  c.j = static_cast<int>(index / nk) + 1;
  c.k = static_cast<int>(index % nk) + 1;
  c.Tm_N_m = grid.Tm_N_m[index / nk];
  c.dTm_N_m = -grid.ratios[index % nk] * c.Tm_N_m;
  const Scene sc = scene.with_ramp(c.Tm_N_m, c.dTm_N_m);
  const auto t0 = std::chrono::steady_clock::now();
  SimulationOptions so = opt.simulation;
  // The impact analysis reads the visits' depths (a non-clearance element is refused by it, as before).
  if (opt.impacts.element >= 0 && opt.impacts.element < sc.model->n_elements() &&
      sc.model->element(opt.impacts.element).has_clearance())
    so.visit_depth_element = opt.impacts.element;
  Solution sol = simulate(sc.model, sc.excitation, sc.initial_state(), so, &ws);
  c.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.events = sol.events().size();
  CaseAnalysis a = analyse_case(sol, opt.impacts, opt.metrics);
  c.impacts = std::move(a.impacts);
  c.metrics = std::move(a.metrics);
  ws.recycle(std::move(sol));  // the next case fills this one's segments
  return c;
}

}  // namespace

CaseAnalysis analyse_case(const Solution& sol, const ImpactOptions& impacts, const MetricOptions& metrics) {
  CaseAnalysis a;
  EventLocator loc;  // one for every search of the case: its step factors serve them all
  StateRowCache rows;  // and the rows of the peaks' derivatives, per configuration
  a.impacts = analyse_impacts(sol, impacts, loc);
  for (const Impact& im : a.impacts.impacts)
    if (!im.label.empty())
      a.metrics[im.label] = impact_metrics(sol, im, contact_end(sol, im, impacts.element), metrics, loc, rows);
  return a;
}

MapResult run_map(const Scene& scene, const MapGrid& grid, const MapOptions& opt) {
  grid.validate(scene.source);
  if (!scene.ramp) throw InputError(scene.source, "excitation.type", "a map needs a ramp excitation");
  std::string err;
  if (!opt.metrics.window.IsValid(&err)) throw InputError("metrics", "window", err);
  if (opt.threads < 1) throw InputError("options", "threads", "must be >= 1");
  MapResult out;
  out.grid = grid;
  const std::size_t n = grid.Tm_N_m.size() * grid.ratios.size();
  out.cases.resize(n);
  // The workers' caches share the decomposition cap (each at least one decomposition, which a run needs):
  // a map holds no more cached decompositions than one run may. Only the time depends on the bound.
  const int threads = std::min<int>(opt.threads, static_cast<int>(n));
  MapOptions shared = opt;
  shared.simulation.max_decomposition_bytes =
      std::max(opt.simulation.max_decomposition_bytes / static_cast<std::size_t>(std::max(threads, 1)),
               std::min(opt.simulation.max_decomposition_bytes, SpectralPropagator::memory_bytes(*scene.model)));
  std::size_t done = 0;
  parallel_for(
      n, threads, [&] { return Workspace(*scene.model); },
      [&](std::size_t i, Workspace& ws) { out.cases[i] = run_case(scene, grid, i, shared, ws); },
      [&](std::size_t) {
        if (opt.progress) opt.progress(++done, n);
      });

  // Table 4: mean over the cases where the point exists of Q^_r / Q^_q.
  const std::array<const char*, 5> names{"Q4", "Q5", "Q6", "Q7", "Q7*"};
  for (const char* p : kMapPoints) {
    DeviationTable t;
    std::map<std::string, std::vector<double>> norm;
    for (const char* q : names) norm[q] = out.normalised(p, q);
    for (const MapCase& c : out.cases) t.cases += c.metrics.count(p) ? 1 : 0;
    for (std::size_t r = 1; r < names.size(); ++r)
      for (std::size_t q = 0; q < r; ++q) {
        double sum = 0.0;
        int count = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const double a = norm[names[r]][i], b = norm[names[q]][i];
          if (std::isnan(a) || std::isnan(b) || b == 0.0) continue;
          sum += a / b;
          ++count;
        }
        t.value[std::string(names[r]) + "/" + names[q]] = count ? sum / count : std::numeric_limits<double>::quiet_NaN();
      }
    out.deviations[p] = t;
  }
  return out;
}

}  // namespace clunk
