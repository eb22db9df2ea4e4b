// Phase-plane analysis of controlled impacts (paper Section 6, Figs. 14-16, Table 5, eq 20).
//
// Sub-system A (J1, J2) moves rigidly under a constant torque Te into sub-system B (J3..J5, at rest) so that,
// at constant relative acceleration, it reaches the boundary psi23 = -delta/2 at a chosen impact velocity
// psi_dot_d. For a case (alpha, beta) with psi(0) = -alpha, psi_dot(0) = beta:
//   psi_ddot(0) = (-psi_dot_d^2 + beta^2) / (delta - 2 alpha)                        (eq 20)
//   Te = (J1 + J2) psi_ddot(0),  theta2(0) = -alpha,  theta1(0) = (Te - J1 psi_ddot(0))/k12 - alpha,
//   theta_dot1(0) = theta_dot2(0) = beta, theta3..5 = 0 at rest.
// The model runs as it is (the damper c23 across the gap acts, which the paper's formulation neglects), so
// the impact velocity actually reached differs slightly from psi_dot_d and is reported.
// Reported per case: the impact time and velocity, the in-gap psi_ddot just before impact, gamma (the angle
// between the phase trajectory's tangent (psi_dot, psi_ddot) at impact and the boundary, eq. "gamma" of
// Table 5: gamma = atan2(|psi_dot|, s psi_ddot) for the contact side s), gamma* for an axis scale, and
// psi_hat (the maximum twist after impact: the first extremum of psi in the sense of the impact).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "clunk/scene/scene.hpp"

namespace clunk {

struct ControlledCase {
  double alpha_rad = 0.0, beta_rad_s = 0.0;
};

/// Table 5's eleven cases.
std::vector<ControlledCase> table5_cases();

struct ControlledResult {
  ControlledCase input;
  double psi_ddot0_rad_s2 = 0.0, Te_N_m = 0.0;  ///< eq 20 and the torque
  double t_impact_s = 0.0, impact_velocity_rad_s = 0.0, psi_ddot_impact_rad_s2 = 0.0;
  double gamma_deg = 0.0, gamma_star_deg = 0.0;
  double psi_hat_rad = 0.0, t_psi_hat_s = 0.0;
  bool impacted = false;
  /// (t, psi, psi_dot) from t = 0 to twice the time of psi_hat, 1000 samples (Fig. 15).
  std::vector<std::array<double, 3>> trajectory;
};

struct ControlledOptions {
  int element = 1;               ///< the clearance between A and B (k23)
  double impact_velocity_rad_s = -1.0;  ///< psi_dot_d
  double t_end_s = 0.05;
  /// gamma* = angle as seen on a figure whose psi_dot axis is `axis_scale` times denser than its psi axis
  /// per unit length; the paper's Fig. 15 corresponds to about 2.9e3 (its case 1: tan 49.0 deg x 2500).
  double axis_scale = 2876.0;
};

/// Runs the cases on the scene's model (the paper's by default). Throws InputError if the model is not a
/// chain J1-J2 | clearance | rest, or a case puts psi(0) outside the clearance.
std::vector<ControlledResult> run_controlled_impacts(const Scene& scene, const std::vector<ControlledCase>& cases,
                                                     const ControlledOptions& options);

}  // namespace clunk
