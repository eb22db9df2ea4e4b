// The independent reference of the propagator tests: the matrix exponential of the augmented (Van Loan)
// system, by Eigen's scaling-and-squaring Pade (unsupported/MatrixFunctions).
#pragma once

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

namespace clunk::test {

/// x(tau) for x' = A x + b0 + b1 tau, by expm of [[A, b1, b0], [0, 0, 1], [0, 0, 0]].
inline Eigen::VectorXd van_loan(const Eigen::MatrixXd& A, const Eigen::VectorXd& b0, const Eigen::VectorXd& b1,
                                const Eigen::VectorXd& x0, double tau) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 2, n + 2);
  M.topLeftCorner(n, n) = A;
  M.col(n).head(n) = b1;
  M.col(n + 1).head(n) = b0;
  M(n, n + 1) = 1.0;
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(n + 2);
  y0.head(n) = x0;
  y0(n + 1) = 1.0;
  const Eigen::MatrixXd E = (M * tau).exp();
  return (E * y0).head(n);
}

}  // namespace clunk::test
