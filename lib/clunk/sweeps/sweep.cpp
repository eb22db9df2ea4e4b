// Running a sweep: one exact simulation and its metrics per case, on threads, rows by case index.
#include "clunk/sweeps/sweep.hpp"
#include "clunk/analysis.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>

#include "clunk/errors.hpp"
#include "clunk/util/workers.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/signals.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/simulation.hpp"
#include "clunk/solver/simulate.hpp"

namespace clunk {
namespace {

const char* const kTextColumns[] = {"error", "Q1", "peak_alpha_body", "termination"};
const char* const kIntegerColumns[] = {"case",     "events",         "primaries",   "secondaries",
                                       "single_sided", "segments",   "configurations", "evaluations",
                                       "root_iterations", "scan_intervals"};

// Metric columns at a point: name stem and unit suffix.
struct MetricColumn {
  const char* metric;  // as metric_value() names it
  const char* stem;
  const char* unit;
};
const MetricColumn kMetricColumns[] = {{"Q2", "Q2", "J"},         {"Q3", "Q3", "rad_s2"},     {"Q4", "Q4", "rad_s"},
                                       {"Q5", "Q5", "N_m"},       {"Q6", "Q6", "rad_s2"},     {"Q7", "Q7", "rad2_s4"},
                                       {"Q7*", "Q7star", "rad_s2"}};

// The largest |theta_ddot| of any body over the run, and that body: for each body the larger of the
// certified maximum and minus the certified minimum (certified_minimum on +-theta_ddot: the event search's
// certificate, no extremum can hide between samples), within 1e-12 of the largest value at a segment end.
std::pair<double, int> peak_alpha(const Solution& sol) {
  const int n = sol.model().n_inertias();
  double scale = 0.0;
  for (const Segment& sg : sol.segments())
    for (const double t : {sg.t_begin_s, sg.t_end_s})
      scale = std::max(scale, sol.state(t).alpha_rad_s2.cwiseAbs().maxCoeff());
  const double eps = 1e-12 * std::max(scale, std::numeric_limits<double>::min());
  double best = 0.0;
  int body = 0;
  for (int i = 0; i < n; ++i) {
    const Quantity q{Quantity::Kind::alpha, i};
    for (const double sign : {1.0, -1.0}) {
      const double v = -certified_minimum(sol, q, sign, sol.t_begin(), sol.t_end(), eps);
      if (v > best) best = v, body = i;
    }
  }
  return {best, body};
}

struct Layout {
  std::size_t params, error, first_output;
};
Layout layout(const Design& d) { return {1, 1 + d.paths.size(), 2 + d.paths.size()}; }


}  // namespace

ColumnType column_type(const std::string& name) {
  for (const char* c : kTextColumns)
    if (name == c) return ColumnType::text;
  for (const char* c : kIntegerColumns)
    if (name == c) return ColumnType::integer;
  return ColumnType::real;
}

std::vector<Column> sweep_columns(const Design& design) {
  std::vector<std::string> names{"case"};
  for (const std::string& p : design.paths) names.push_back(p);
  for (const char* c : {"error", "events", "Q1", "primaries", "secondaries", "single_sided"}) names.emplace_back(c);
  for (const char* p : kMapPoints) names.push_back(std::string("t_") + p + "_s");
  for (const char* p : kMapPoints)
    for (const MetricColumn& m : kMetricColumns) names.push_back(std::string(m.stem) + "_" + p + "_" + m.unit);
  for (const char* c : {"peak_alpha_rad_s2", "peak_alpha_body", "dissipated_J", "termination", "segments",
                        "configurations", "evaluations", "root_iterations", "scan_intervals", "max_condition"})
    names.emplace_back(c);
  std::vector<Column> cols;
  for (std::size_t i = 0; i < names.size(); ++i)
    cols.push_back({names[i], i >= 1 && i <= design.paths.size() ? ColumnType::real : column_type(names[i])});
  return cols;
}

Row run_sweep_case(const Scene& scene, const Design& design, std::size_t index) {
  const Layout L = layout(design);
  const std::size_t ncols = sweep_columns(design).size();
  Row row(ncols);
  row[0] = static_cast<std::int64_t>(index);
  std::vector<ParameterAssignment> assignments;
  for (std::size_t p = 0; p < design.paths.size(); ++p) {
    row[L.params + p] = design.cases[index][p];
    assignments.emplace_back(design.paths[p], design.cases[index][p]);
  }
  try {
    const int element = metric_element(scene);
    const Scene sc = with_parameters(scene, assignments);
    SimulationOverrides ov;
    // The impact analysis reads the visits' depths (a non-clearance element is refused by it, as before).
    if (sc.model->element(element).has_clearance()) ov.visit_depth_element = element;
    const Solution sol = simulate(sc, ov);
    AnalysisOverrides ao;
    ao.element = element;
    const AnalysisOptions an = analysis_options(sc, ao);
    const CaseAnalysis a = analyse_case(sol, an.impacts, an.metrics);
    const EnergyBalance eb = energy_balance(sol);
    const auto [peak, body] = peak_alpha(sol);

    std::size_t c = L.first_output;
    row[c++] = static_cast<std::int64_t>(sol.events().size());
    row[c++] = a.impacts.Q1;
    row[c++] = static_cast<std::int64_t>(a.impacts.primaries);
    row[c++] = static_cast<std::int64_t>(a.impacts.secondaries);
    row[c++] = static_cast<std::int64_t>(a.impacts.single_sided);
    for (const char* p : kMapPoints) {
      const Impact* im = a.impacts.at(p);
      if (im) row[c] = im->t_s;
      ++c;
    }
    for (const char* p : kMapPoints) {
      const auto it = a.metrics.find(p);
      for (const MetricColumn& m : kMetricColumns) {
        if (it != a.metrics.end()) row[c] = metric_value(it->second, m.metric);
        ++c;
      }
    }
    row[c++] = peak;
    row[c++] = sc.model->inertias()[static_cast<std::size_t>(body)].name;
    row[c++] = eb.dissipated_J;
    const SolverSummary& s = sol.summary();
    row[c++] = std::string(to_string(s.termination));
    for (std::size_t v : {s.segments, s.configurations, s.evaluations, s.root_iterations, s.scan_intervals})
      row[c++] = static_cast<std::int64_t>(v);
    row[c++] = s.max_condition;
  } catch (const std::exception& e) {
    for (std::size_t c = L.first_output; c < ncols; ++c) row[c] = std::monostate{};
    row[L.error] = std::string(e.what());
  }
  return row;
}

SweepTable run_sweep(const Scene& scene, const Design& design, const SweepOptions& opt) {
  validate_design(scene, design, "design");
  (void)metric_element(scene);
  if (opt.threads < 1) throw InputError("options", "threads", "must be >= 1");
  if (opt.shard.count == 0 || opt.shard.index >= opt.shard.count) throw InputError("options", "shard", "needs 0 <= i < N");
  for (const auto& [i, r] : opt.done)
    if (i >= design.size() || !opt.shard.contains(i))
      throw InputError("options", "done", "case " + std::to_string(i) + " is not a case of the shard");
  SweepTable out;
  out.columns = sweep_columns(design);
  out.identity = {design_fingerprint(scene, design), opt.shard, design.size()};
  std::vector<std::size_t> todo;  // the shard's cases not done yet, ascending
  std::size_t total = 0;
  for (std::size_t i = opt.shard.index; i < design.size(); i += opt.shard.count) {
    ++total;
    if (!opt.done.count(i)) todo.push_back(i);
  }
  if (opt.max_new_cases > 0 && todo.size() > opt.max_new_cases) todo.resize(opt.max_new_cases);
  std::vector<Row> computed(todo.size());
  std::vector<char> have(todo.size(), 0);
  std::size_t done_count = opt.done.size();
  if (opt.progress) opt.progress(done_count, total);
  // The caller's callbacks (writing the journal) run one at a time; one that fails stops the sweep.
  parallel_for(
      todo.size(), std::min<int>(opt.threads, static_cast<int>(std::min<std::size_t>(todo.size(), 1024))),
      [&](std::size_t k) { computed[k] = run_sweep_case(scene, design, todo[k]); },
      [&](std::size_t k) {
        if (opt.on_row) opt.on_row(todo[k], computed[k]);
        ++done_count;
        if (opt.progress) opt.progress(done_count, total);
        have[k] = 1;
      });
  // Rows in case order: the reused ones and the computed ones.
  std::size_t k = 0;
  for (std::size_t i = opt.shard.index; i < design.size(); i += opt.shard.count) {
    const auto d = opt.done.find(i);
    if (d != opt.done.end()) out.rows.push_back(d->second);
    else if (k < todo.size() && todo[k] == i && have[k]) out.rows.push_back(std::move(computed[k++]));
  }
  return out;
}

}  // namespace clunk
