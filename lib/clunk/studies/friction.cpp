#include "clunk/studies/friction.hpp"
#include "clunk/analysis.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>

#include "clunk/errors.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "clunk/metrics/signals.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/simulation.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/util/workers.hpp"

namespace clunk {
namespace {

constexpr double kLocked_N_m = 1e12;    // a T_f no torque of a real scene reaches: the element never slips
constexpr double kLockSample_s = 1e-5;  // the sampling of the locked element's torque

Scene with_friction(const Scene& scene, const std::string& element, double friction) {
  return with_parameters(scene, {{"element." + element + ".friction", friction}});
}

}  // namespace

FrictionStudy run_friction_study(const Scene& scene, const FrictionStudyOptions& o) {
  const Model& model = *scene.model;
  if (o.element < 0 || o.element >= model.n_elements()) throw InputError(scene.source, "element", "no such element");
  if (model.clearance_elements().empty()) throw InputError(scene.source, "element", "the scene has no clearance whose impacts to measure");
  for (double f : o.friction_N_m)
    if (!std::isfinite(f) || f < 0.0)
      throw InputError(scene.source, "friction", "must be finite and >= 0, got " + shortest_number_text(f));
  FrictionStudy out;
  out.element = model.element(o.element).name;
  const int clearance = metric_element(scene);
  const Element& ce = model.element(clearance);
  const int body = metric_body(scene, clearance);
  out.metrics_element = ce.name;
  out.body = model.inertias()[static_cast<std::size_t>(body)].name;

  {  // the locked reference
    const Scene locked = with_friction(scene, out.element, kLocked_N_m);
    const Solution sol = simulate(locked);
    // The samples count against the run's work cap as the analyses' scan intervals do (signals.hpp).
    const double samples = std::floor((sol.t_end() - sol.t_begin()) / kLockSample_s) + 1.0;
    if (samples > static_cast<double>(analysis_scan_budget(sol)))
      throw NumericalError("scan limit: the locked element's torque sampled every " + number_text(kLockSample_s) + " s over " +
                           number_text(sol.t_end() - sol.t_begin()) + " s needs " + number_text(samples) + " samples, more than the " +
                           std::to_string(analysis_scan_budget(sol)) + " scan intervals the run left of max_scan_intervals = " +
                           std::to_string(sol.summary().max_scan_intervals));
    for (double t = sol.t_begin();; t += kLockSample_s) {
      const double tt = std::min(t, sol.t_end());
      out.lock_torque_N_m = std::max(out.lock_torque_N_m, std::abs(sol.friction_torque(o.element, tt)));
      if (tt >= sol.t_end()) break;
    }
  }

  out.cases.resize(o.friction_N_m.size());
  std::size_t done = 0;
  parallel_for(
      out.cases.size(), o.threads,
      [&](std::size_t i) {
        FrictionCase c;
        c.friction_N_m = o.friction_N_m[i];
        const Scene sc = with_friction(scene, out.element, c.friction_N_m);
        SimulationOverrides ov;  // the impact analysis below reads the visits' depths
        if (ce.has_clearance()) ov.visit_depth_element = clearance;
        const Solution sol = simulate(sc, ov);
        c.events = sol.events().size();
        for (const Event& e : sol.events()) {
          if (!e.friction || e.element != o.element) continue;
          if (e.from == kStick) ++c.breakaways;
          if (e.to == kStick) ++c.sticks;
        }
        for (std::size_t s = 0; s < sol.segments().size(); ++s) {
          const Segment& seg = sol.segments()[s];
          if (Model::friction_state(seg.propagator->config(), o.element) == kStick) continue;
          const double a = sol.model().twist(o.element, sol.state_in(s, seg.t_begin_s).theta_rad);
          const double b = sol.model().twist(o.element, sol.state_in(s, seg.t_end_s).theta_rad);
          c.friction_work_J += c.friction_N_m * std::abs(b - a);
        }
        const AnalysisOptions an = analysis_options(sc);
        const CaseAnalysis a = analyse_case(sol, an.impacts, an.metrics);
        c.Q1 = a.impacts.Q1;
        if (const Impact* d = a.impacts.at("d")) {
          c.d = *d;
          if (const auto it = a.metrics.find("d"); it != a.metrics.end()) c.metrics = it->second;
        }
        for (const Event& e : sol.events())
          if (e.friction && e.element == o.element && e.from == kStick && (!c.d || e.t_s < c.d->t_s)) ++c.breakaways_before_d;
        out.cases[i] = std::move(c);
      },
      [&](std::size_t) {
        if (o.progress) o.progress(++done, out.cases.size());
      });
  return out;
}

}  // namespace clunk
