#include "clunk/model/modal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "clunk/errors.hpp"
#include "clunk/model/state_space.hpp"

namespace clunk {
namespace {

template <class V>
V normalise_shape(V v) {
  Eigen::Index imax = 0;
  v.cwiseAbs().maxCoeff(&imax);
  return v / v(imax);
}

}  // namespace

ModalAnalysis analyse_modes(const Model& model, const Configuration& config) {
  const int n = model.n_inertias();
  ModalAnalysis out;
  const double two_pi = 2.0 * std::numbers::pi;

  const Eigen::MatrixXd K = model.stiffness(config);
  const Eigen::MatrixXd Jm = model.J().asDiagonal();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(K, Jm);
  if (ges.info() != Eigen::Success) throw NumericalError("undamped eigenproblem (eq 2) did not converge");
  const double scale = std::max(1.0, ges.eigenvalues().cwiseAbs().maxCoeff());
  for (int r = 0; r < n; ++r) {
    double w2 = ges.eigenvalues()(r);
    if (std::abs(w2) <= 1e-12 * scale) w2 = 0.0;
    if (w2 < 0.0) throw NumericalError("negative eigenvalue of the stiffness problem");
    const double w = std::sqrt(w2);
    out.undamped.push_back({w, w / two_pi, normalise_shape(Eigen::VectorXd(ges.eigenvectors().col(r)))});
  }

  const double w0 = velocity_scale(model);
  Eigen::EigenSolver<Eigen::MatrixXd> es(state_matrix(model, config, w0));
  if (es.info() != Eigen::Success) throw NumericalError("damped eigenproblem (eq 3) did not converge");
  const double lscale = std::max(1.0, es.eigenvalues().cwiseAbs().maxCoeff());
  std::vector<DampedMode> pairs, reals;
  for (int k = 0; k < 2 * n; ++k) {
    std::complex<double> l = es.eigenvalues()(k);
    const bool complex_pair = std::abs(l.imag()) > 1e-12 * lscale;
    if (complex_pair && l.imag() < 0.0) continue;
    if (!complex_pair) l = {l.real(), 0.0};
    if (std::abs(l) <= 1e-12 * lscale) l = 0.0;
    DampedMode m;
    m.lambda = l;
    m.f_n_Hz = std::abs(l) / two_pi;
    m.f_d_Hz = l.imag() / two_pi;
    m.zeta = std::abs(l) > 0.0 ? -l.real() / std::abs(l) : 0.0;
    m.oscillatory = complex_pair;
    m.shape = normalise_shape(Eigen::VectorXcd(es.eigenvectors().col(k).head(n)));
    (complex_pair ? pairs : reals).push_back(m);
  }
  auto by_mag = [](const DampedMode& a, const DampedMode& b) { return std::abs(a.lambda) < std::abs(b.lambda); };
  std::sort(pairs.begin(), pairs.end(), by_mag);
  std::sort(reals.begin(), reals.end(), by_mag);
  out.damped = pairs;
  out.damped.insert(out.damped.end(), reals.begin(), reals.end());
  return out;
}

}  // namespace clunk
