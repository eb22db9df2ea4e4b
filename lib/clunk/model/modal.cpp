#include "clunk/model/modal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <type_traits>

#include "clunk/errors.hpp"
#include "clunk/model/spectral_propagator.hpp"
#include "clunk/model/state_space.hpp"
#include "clunk/util/number_text.hpp"

namespace clunk {
namespace {

template <class V>
V normalise_shape(V v) {
  Eigen::Index imax = 0;
  v.cwiseAbs().maxCoeff(&imax);
  return v / v(imax);
}

}  // namespace

ModalAnalysis analyse_modes(const Model& model, const Configuration& config, std::size_t max_bytes) {
  if (const std::size_t need = SpectralPropagator::memory_bytes(model); need > max_bytes)
    throw NumericalError("decomposition memory cap: the modal analysis of a " + std::to_string(model.n_inertias()) +
                         "-inertia model needs at least " + std::to_string(need) + " bytes, more than max_decomposition_bytes = " +
                         std::to_string(max_bytes));
  ModalAnalysis out;
  const double two_pi = 2.0 * std::numbers::pi;
  // The configuration's own coordinates: the inertia angles, or with stuck friction elements the reduced
  // ones (each stuck group one body); shapes are given in the inertia angles (E q).
  const ConfigurationSystem sys = configuration_system(model, config);
  const int n = static_cast<int>(sys.J.size());
  const auto embed = [&](const auto& v) {
    using V = std::decay_t<decltype(v)>;
    return sys.E.size() == 0 ? V(v) : V(sys.E.template cast<typename V::Scalar>() * v);
  };
  if (n == 0) return out;  // every inertia held by stuck friction to ground: nothing moves, no modes
  const Eigen::MatrixXd& K = sys.K;
  const Eigen::MatrixXd Jm = sys.J.asDiagonal();
  // Rigid modes are known combinatorially (groups that no engaged spring ties to ground): the mr smallest
  // eigenvalues are exactly zero, never decided by a threshold.
  const Eigen::MatrixXd& R = sys.R;
  const int mr = static_cast<int>(R.cols());
  const int mz = mr + static_cast<int>(sys.S.cols());
  const double eps = std::numeric_limits<double>::epsilon();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ges(K, Jm);
  if (ges.info() != Eigen::Success) throw NumericalError("undamped eigenproblem (eq 2) did not converge");
  const Eigen::VectorXd w2s = ges.eigenvalues();
  const double w2max = std::max(0.0, w2s(n - 1));
  // (K, J) resolves w^2 to about eps w2max: a slow mode of a model with very different scales (a tiny
  // inertia) would drown. Without rigid modes the inverse problem (J, K) resolves 1/w^2 to eps / w2min,
  // so each elastic mode comes from the problem that resolves it (split at the geometric mean).
  std::optional<Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>> inv;
  double split = 0.0;
  if (mr == 0 && n > 1) {
    inv.emplace(Jm, K);
    if (inv->info() != Eigen::Success) throw NumericalError("inverse undamped eigenproblem did not converge");
    split = std::sqrt(w2max / inv->eigenvalues()(n - 1));
  }
  for (int r = 0; r < n; ++r) {
    double w2 = r < mr ? 0.0 : w2s(r);
    Eigen::VectorXd shape = r < mr ? Eigen::VectorXd(R.col(r)) : Eigen::VectorXd(ges.eigenvectors().col(r));
    const bool from_inverse = r >= mr && inv && w2 < split;
    if (from_inverse) {
      w2 = 1.0 / inv->eigenvalues()(n - 1 - r);
      shape = inv->eigenvectors().col(n - 1 - r);
    }
    if (r >= mr && !(from_inverse ? std::isfinite(w2) && w2 > 0.0 : w2 > 64.0 * eps * w2max))
      throw NumericalError("undamped mode " + std::to_string(r + 1) + " (w^2 = " + number_text(w2) +
                           " 1/s^2) is below the rounding level of the eigenproblem (" + number_text(64.0 * eps * w2max) +
                           "): the model's scales are too far apart");
    const double w = std::sqrt(w2);
    out.undamped.push_back({w, w / two_pi, normalise_shape(embed(shape))});
  }

  const double w0 = velocity_scale(model);
  Eigen::EigenSolver<Eigen::MatrixXd> es(state_matrix(sys.J, sys.K, sys.C, w0));
  if (es.info() != Eigen::Success) throw NumericalError("damped eigenproblem (eq 3) did not converge");
  const double lscale = std::max(1.0, es.eigenvalues().cwiseAbs().maxCoeff());
  // The mz smallest eigenvalues are the zero ones (rigid displacements and free-free velocity chains).
  std::vector<int> order(static_cast<std::size_t>(2 * n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(es.eigenvalues()(a)) < std::abs(es.eigenvalues()(b)); });
  std::vector<DampedMode> pairs, reals;
  for (int q = 0; q < 2 * n; ++q) {
    const int k = order[static_cast<std::size_t>(q)];
    std::complex<double> l = es.eigenvalues()(k);
    const bool zero = q < mz;
    if (zero && !(std::abs(l) <= 1e-6 * lscale))
      throw NumericalError("damped eigenproblem: a rigid-body eigenvalue came out as " + number_text(std::abs(l)) + " 1/s");
    if (!zero && !(std::abs(l) > 64.0 * eps * lscale))
      throw NumericalError("damped mode with |lambda| = " + number_text(std::abs(l)) +
                           " 1/s is below the rounding level of the eigenproblem (" + number_text(64.0 * eps * lscale) +
                           "): the model's scales are too far apart");
    const bool complex_pair = !zero && std::abs(l.imag()) > 1e-12 * lscale;
    if (complex_pair && l.imag() < 0.0) continue;
    if (!complex_pair) l = {zero ? 0.0 : l.real(), 0.0};
    DampedMode m;
    m.lambda = l;
    m.f_n_Hz = std::abs(l) / two_pi;
    m.f_d_Hz = l.imag() / two_pi;
    m.zeta = std::abs(l) > 0.0 ? -l.real() / std::abs(l) : 0.0;
    m.oscillatory = complex_pair;
    m.shape = normalise_shape(embed(Eigen::VectorXcd(es.eigenvectors().col(k).head(n))));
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
