// Stability where methods fail: scenes in which classical step-based methods are known to struggle, each
// run by the exact solver and by the BDF in both event modes at the paper's setting (rtol 1e-3, atol 1e-6,
// hmax 4e-5 s), the outcome measured against the exact solution. `clunk stability` prints the matrix.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clunk/scene/scene.hpp"

namespace clunk {

/// One case of the matrix: a scene (run by the scene-level simulate, clunk/simulation.hpp) with a short
/// name and what makes it hard.
struct StabilityScene {
  std::string name, what;
  Scene scene;
};

/// The scenes of the matrix (issue "cross-check", section "Stability where methods fail").
std::vector<StabilityScene> stability_scenes();

struct StabilityOutcome {
  std::string scene, method;
  bool failed = false;          ///< threw (step limit, GSL failure, event storm)
  std::string failure;
  std::size_t events = 0, missing = 0, spurious = 0;
  double worst_event_error_s = 0.0;
  double max_theta_error_rad = 0.0;  ///< against the exact solution on a 10 kHz grid (compare_trajectories)
  double energy_residual_rel = 0.0;  ///< exact solver only: energy balance residual / dissipated
  double wall_time_s = 0.0;
  std::size_t steps = 0;                  ///< BDF only: accepted steps
  std::size_t friction_sign_changes = 0;  ///< BDF step-over only: flips of a friction torque between evaluations
  std::string verdict;          ///< one line: "ok", or how it fails
};

/// Runs every scene with every method. `max_bdf_steps` bounds a BDF run (a "time-out").
std::vector<StabilityOutcome> run_stability_matrix(std::size_t max_bdf_steps = 2'000'000);

}  // namespace clunk
