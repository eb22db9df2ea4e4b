// The paper's convergence studies (Section 3.4, Tables 1-2) with the exact solver's value as the truth.
//
// At M(5,9) (Tm = 120 N m, dTm = -1.4 Tm, the text's value; the Fig. 5 caption's -Tm/1.4 does not give
// Fig. 5: see doc/paper.md) the quantity is the minimum peak of theta_ddot_3 following the first primary
// impact d. For the BDF it is read as the paper read ODE15S output: the smallest theta_ddot_3 over the
// accepted steps in (t_d, t_d + 0.5 ms], t_d its own first primary impact (step-over events). For the
// exact solver it is the first minimum of theta_ddot_3 after d, a root of the exact jerk.
#pragma once

#include <string>
#include <vector>

#include "clunk/scene/scene.hpp"
#include "clunk/solver/bdf.hpp"

namespace clunk {

struct ConvergenceRow {
  double rtol = 0.0, atol = 0.0, hmax_s = 0.0;
  double peak_rad_s2 = 0.0;  ///< theta_ddot_s
  double gamma_percent = 0.0;  ///< the paper's Gamma_s = 100 (theta_s / theta_n - 1), against the study's last case
  double true_error_percent = 0.0;  ///< 100 (theta_s / theta_exact - 1)
  std::size_t steps = 0;
  double wall_time_s = 0.0;
};

struct ConvergenceStudy {
  std::string name;
  std::vector<ConvergenceRow> rows;
};

struct ConvergenceResult {
  double Tm_N_m = 120.0, dTm_N_m = -168.0;
  double exact_peak_rad_s2 = 0.0, exact_peak_time_s = 0.0, exact_t_d_s = 0.0;
  ConvergenceStudy study1, study2;
};

/// Study I: rtol 1e-3 ... 6.25e-5, atol = rtol/1000, hmax 4e-5 s. Study II: hmax 1.6e-4 ... 1.25e-6 s, rtol 1e-3.
ConvergenceResult run_convergence(const Scene& scene, double Tm_N_m = 120.0, double dTm_N_m = -168.0);

/// The paper's Tables 1-2 (theta_ddot_s, rad/s^2).
inline const std::vector<double> kPaperTable1{-4400, -4385, -4385, -4382, -4384};
inline const std::vector<double> kPaperTable2{-4365, -4450, -4400, -4386, -4346, -4378, -4391, -4361};

}  // namespace clunk
