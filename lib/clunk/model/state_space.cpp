#include "clunk/model/state_space.hpp"

#include <cmath>

namespace clunk {

Eigen::MatrixXd state_matrix(const Model& model, const Configuration& config, double w0) {
  const int n = model.n_inertias();
  const Eigen::VectorXd Jinv = model.J().cwiseInverse();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n) = w0 * Eigen::MatrixXd::Identity(n, n);
  A.bottomLeftCorner(n, n) = -(Jinv.asDiagonal() * model.stiffness(config)) / w0;
  A.bottomRightCorner(n, n) = -(Jinv.asDiagonal() * model.damping(config));
  return A;
}

double velocity_scale(const Model& model) {
  const Eigen::MatrixXd K = model.linearised_stiffness();
  double w2 = 0.0;
  for (int i = 0; i < model.n_inertias(); ++i) w2 = std::max(w2, K(i, i) / model.J()(i));
  return w2 > 0.0 ? std::sqrt(w2) : 1.0;
}

}  // namespace clunk
