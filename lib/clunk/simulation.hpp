// The scene-level API: a scene's settings plus overrides give the analysis options, and simulate(scene)
// runs the exact solver on them. Every command, study and binding builds its options here, so a scene means
// the same run everywhere.
#pragma once

#include <cstddef>
#include <optional>

#include "clunk/scene/scene.hpp"
#include "clunk/solution/solution.hpp"
#include "clunk/solver/simulate.hpp"

namespace clunk {

/// What a caller may change of a scene's run without editing the scene (scene values themselves are changed
/// with with_parameters, clunk/scene/parameters.hpp). Unset fields keep the scene's value or the option's
/// default.
struct SimulationOverrides {
  std::optional<double> t_end_s;                    ///< instead of the scene's time.t_end
  std::optional<std::size_t> max_scan_intervals;    ///< SimulationOptions::max_scan_intervals
  std::optional<std::size_t> max_decomposition_bytes;  ///< SimulationOptions::max_decomposition_bytes
  std::optional<double> event_time_tol_s;           ///< SimulationOptions::event_time_tol_s
  std::optional<double> scan_step_s;                ///< SimulationOptions::scan_step_s
  std::optional<int> visit_depth_element;           ///< SimulationOptions::visit_depth_element
};

/// The exact solver's options for `scene`: its time span, with `overrides` applied. Not validated here:
/// simulate() checks them (SimulationOptions::IsValid) and throws InputError naming the option.
SimulationOptions simulation_options(const Scene& scene, const SimulationOverrides& overrides = {});

/// Runs the exact solver on `scene` from its initial state with simulation_options(scene, overrides).
/// Throws as clunk::simulate.
Solution simulate(const Scene& scene, const SimulationOverrides& overrides = {}, Workspace* workspace = nullptr);

}  // namespace clunk
