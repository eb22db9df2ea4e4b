#include "clunk/simulation.hpp"

namespace clunk {

SimulationOptions simulation_options(const Scene& scene, const SimulationOverrides& ov) {
  SimulationOptions o;
  o.t_begin_s = scene.t_begin_s;
  o.t_end_s = ov.t_end_s.value_or(scene.t_end_s);
  if (ov.max_scan_intervals) o.max_scan_intervals = *ov.max_scan_intervals;
  if (ov.max_decomposition_bytes) o.max_decomposition_bytes = *ov.max_decomposition_bytes;
  if (ov.event_time_tol_s) o.event_time_tol_s = *ov.event_time_tol_s;
  if (ov.scan_step_s) o.scan_step_s = *ov.scan_step_s;
  if (ov.visit_depth_element) o.visit_depth_element = *ov.visit_depth_element;
  return o;
}

Solution simulate(const Scene& scene, const SimulationOverrides& overrides, Workspace* workspace) {
  return simulate(scene.model, scene.excitation, scene.initial_state(), simulation_options(scene, overrides), workspace);
}

}  // namespace clunk
