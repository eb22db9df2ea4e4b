// Modal analysis of one contact configuration (paper Section 2.3, eq 2 and 3).
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <cstddef>
#include <vector>

#include "clunk/model/model.hpp"

namespace clunk {

struct UndampedMode {
  double omega_rad_s = 0.0;  ///< 0 for a rigid-body mode
  double f_Hz = 0.0;
  Eigen::VectorXd shape;     ///< largest component +1
};

struct DampedMode {
  std::complex<double> lambda;  ///< eigenvalue of eq 3's system matrix, 1/s
  double f_n_Hz = 0.0;          ///< |lambda| / 2 pi
  double f_d_Hz = 0.0;          ///< Im(lambda) / 2 pi (0 for a real eigenvalue)
  double zeta = 0.0;            ///< -Re(lambda) / |lambda| (1 for a real negative eigenvalue, 0 for lambda = 0)
  bool oscillatory = false;     ///< a complex pair (only the member with Im > 0 is listed)
  Eigen::VectorXcd shape;       ///< displacement part, largest component scaled to +1
};

struct ModalAnalysis {
  std::vector<UndampedMode> undamped;  ///< ascending frequency (eq 2: K phi = omega^2 J phi)
  std::vector<DampedMode> damped;      ///< oscillatory pairs then real eigenvalues, each ascending in |lambda|
};

/// Undamped and damped modes of the linear system of a configuration. With stuck friction elements, of
/// the constrained system (each stuck group moves as one body: one mode fewer per stuck element), the
/// shapes in the inertia angles. Throws NumericalError if an eigensolver fails, and before any work if the
/// eigensolvers' memory, at least that of one spectral decomposition of the model (SpectralPropagator::
/// memory_bytes), exceeds `max_bytes` (the exact solver's decomposition cap, SimulationOptions::
/// max_decomposition_bytes, default 256 MiB): their time grows as the cube of the model's size.
ModalAnalysis analyse_modes(const Model& model, const Configuration& config, std::size_t max_bytes = std::size_t{256} << 20);

}  // namespace clunk
