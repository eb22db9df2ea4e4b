#include "clunk/solver/spectral_propagator.hpp"

#include <cmath>
#include <numeric>
#include <vector>

#include "clunk/errors.hpp"
#include "clunk/model/state_space.hpp"

namespace clunk {
namespace {

using cd = std::complex<double>;

// Union-find over inertias 0..n-1 plus ground (index n).
struct Components {
  explicit Components(int n) : parent(static_cast<std::size_t>(n + 1)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  }
  void join(int i, int j) { parent[static_cast<std::size_t>(find(i))] = find(j); }
  std::vector<int> parent;
};

// Indicator vectors (unit norm) of the components that do not contain ground.
Eigen::MatrixXd floating_groups(int n, Components& comp) {
  const int g = comp.find(n);
  std::vector<int> roots;
  for (int i = 0; i < n; ++i) {
    const int r = comp.find(i);
    if (r != g && std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
  }
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(roots.size()));
  for (int i = 0; i < n; ++i)
    for (std::size_t j = 0; j < roots.size(); ++j)
      if (comp.find(i) == roots[j]) R(i, static_cast<Eigen::Index>(j)) = 1.0;
  for (Eigen::Index j = 0; j < R.cols(); ++j) R.col(j).normalize();
  return R;
}

}  // namespace

void phi12(cd z, cd& ez, cd& p1, cd& p2) {
  ez = std::exp(z);
  if (std::abs(z) < 1.0) {
    // phi1 = sum z^k/(k+1)!, phi2 = sum z^k/(k+2)!; 1/19! < 1e-17.
    cd term = 1.0, s1 = 0.0, s2 = 0.0;  // term = z^k / (k+1)!
    for (int k = 0; k < 18; ++k) {
      s1 += term;
      const cd t2 = term / static_cast<double>(k + 2);  // z^k/(k+2)!
      s2 += t2;
      term = t2 * z;
    }
    p1 = s1;
    p2 = s2;
  } else {
    p1 = (ez - 1.0) / z;
    p2 = (ez - 1.0 - z) / (z * z);
  }
}

SpectralPropagator::SpectralPropagator(const Model& model, const Configuration& config, double w0)
    : w0_(w0), config_(config) {
  const int n = model.n_inertias();
  n_ = 2 * n;
  offsets_ = model.offsets(config);
  const Eigen::MatrixXd A = state_matrix(model, config, w0);
  const Eigen::MatrixXd K = model.stiffness(config);
  const Eigen::MatrixXd C = model.damping(config);

  // Graph components: engaged springs (R), engaged springs or active dampers (S).
  Components ck(n), ckc(n);
  for (int e = 0; e < model.n_elements(); ++e) {
    const Element& el = model.element(e);
    const int b = el.b == kGround ? n : el.b;
    const std::int8_t s = config.state[static_cast<std::size_t>(e)];
    const bool spring = el.k_N_m_per_rad > 0.0 && (!el.has_clearance() || s != 0);
    const bool damper = el.c_N_m_s_per_rad > 0.0 && (!el.has_clearance() || el.damper_in_gap || s != 0);
    if (spring) ck.join(el.a, b);
    if (spring || damper) ckc.join(el.a, b);
  }
  const Eigen::MatrixXd R = floating_groups(n, ck);
  const Eigen::MatrixXd S = floating_groups(n, ckc);
  mr_ = static_cast<int>(R.cols());
  ms_ = static_cast<int>(S.cols());
  N_ = w0 * (R.transpose() * S);

  // Left generalised null space of A~ and its annihilator (the complementary invariant subspace).
  const int m = mr_ + ms_;
  const int nm = n_ - m;
  Eigen::MatrixXd Q;
  if (m > 0) {
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n_, m);
    for (int j = 0; j < mr_; ++j) {
      L.col(j).head(n) = C * R.col(j);
      L.col(j).tail(n) = w0 * (model.J().asDiagonal() * R.col(j));
    }
    for (int j = 0; j < ms_; ++j) L.col(mr_ + j).head(n) = model.J().asDiagonal() * S.col(j);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(L);
    const Eigen::MatrixXd Qfull = qr.householderQ();
    Q = Qfull.rightCols(nm);
  } else {
    Q = Eigen::MatrixXd::Identity(n_, n_);
  }

  Eigen::MatrixXcd modal_basis(n_, nm);
  lambda_.resize(nm);
  if (nm > 0) {
    const Eigen::MatrixXd Ar = Q.transpose() * A * Q;
    Eigen::EigenSolver<Eigen::MatrixXd> es(Ar);
    if (es.info() != Eigen::Success)
      throw NumericalError("eigensolver failed in configuration " + model.describe(config));
    lambda_ = es.eigenvalues();
    modal_basis = Q.cast<cd>() * es.eigenvectors();
  }

  T_.resize(n_, n_);
  T_.setZero();
  for (int j = 0; j < mr_; ++j) T_.col(j).head(n) = R.col(j).cast<cd>();
  for (int j = 0; j < ms_; ++j) T_.col(mr_ + j).tail(n) = S.col(j).cast<cd>();
  T_.rightCols(nm) = modal_basis;
  Eigen::FullPivLU<Eigen::MatrixXcd> lu(T_);
  Tinv_ = lu.inverse();
  const auto norm1 = [](const Eigen::MatrixXcd& M) { return M.cwiseAbs().colwise().sum().maxCoeff(); };
  condition_ = norm1(T_) * norm1(Tinv_);
  if (!std::isfinite(condition_) || condition_ > 1e11)
    throw NumericalError("modal basis is ill-conditioned (condition " + std::to_string(condition_) +
                         ") in configuration " + model.describe(config) +
                         ": near-defective eigenstructure (e.g. a tiny damper across an open clearance)");

  // Verify A~ T = T diag-with-chains: the decomposition must reproduce A~ to rounding error.
  Eigen::MatrixXcd Abar = Eigen::MatrixXcd::Zero(n_, n_);
  Abar.block(0, mr_, mr_, ms_) = N_.cast<cd>();
  for (int k = 0; k < nm; ++k) Abar(m + k, m + k) = lambda_(k);
  const double resid = norm1(A.cast<cd>() * T_ - T_ * Abar);
  const double scale = norm1(A.cast<cd>()) * norm1(T_) + 1.0;
  if (!(resid <= 1e-9 * scale))
    throw NumericalError("modal decomposition residual " + std::to_string(resid / scale) + " in configuration " +
                         model.describe(config));
  max_rate_ = nm > 0 ? lambda_.cwiseAbs().maxCoeff() : 0.0;
}

Eigen::VectorXcd SpectralPropagator::project_state(const Eigen::VectorXd& x) const { return Tinv_ * x.cast<cd>(); }

Eigen::VectorXcd SpectralPropagator::project_accel(const Eigen::VectorXd& accel) const {
  const int n = n_ / 2;
  return Tinv_.rightCols(n) * (accel / w0_).cast<cd>();
}

void SpectralPropagator::derivative(const ModalCoeffs& k, double tau, const Eigen::VectorXcd& c,
                                    Eigen::VectorXcd& cdot) const {
  const int m = mr_ + ms_;
  cdot.resize(n_);
  for (int j = m; j < n_; ++j) cdot(j) = lambda_(j - m) * c(j) + k.b0(j) + tau * k.b1(j);
  for (int j = mr_; j < m; ++j) cdot(j) = k.b0(j) + tau * k.b1(j);
  for (int i = 0; i < mr_; ++i) {
    cd v = k.b0(i) + tau * k.b1(i);
    for (int j = 0; j < ms_; ++j) v += N_(i, j) * c(mr_ + j);
    cdot(i) = v;
  }
}

void SpectralPropagator::evaluate(const ModalCoeffs& k, double tau, Eigen::VectorXcd& c, Eigen::VectorXcd& cdot) const {
  const int m = mr_ + ms_;
  c.resize(n_);
  for (int j = m; j < n_; ++j) {
    cd ez, p1, p2;
    phi12(lambda_(j - m) * tau, ez, p1, p2);
    c(j) = ez * k.c0(j) + tau * p1 * k.b0(j) + tau * tau * p2 * k.b1(j);
  }
  const double t2 = 0.5 * tau * tau, t3 = tau * tau * tau / 6.0;
  for (int j = mr_; j < m; ++j) c(j) = k.c0(j) + tau * k.b0(j) + t2 * k.b1(j);
  for (int i = 0; i < mr_; ++i) {
    cd v = k.c0(i) + tau * k.b0(i) + t2 * k.b1(i);
    for (int j = 0; j < ms_; ++j)
      v += N_(i, j) * (tau * k.c0(mr_ + j) + t2 * k.b0(mr_ + j) + t3 * k.b1(mr_ + j));
    c(i) = v;
  }
  derivative(k, tau, c, cdot);
}

void SpectralPropagator::second_derivative(const ModalCoeffs& k, const Eigen::VectorXcd& cdot,
                                           Eigen::VectorXcd& cddot) const {
  const int m = mr_ + ms_;
  cddot.resize(n_);
  for (int j = m; j < n_; ++j) cddot(j) = lambda_(j - m) * cdot(j) + k.b1(j);
  for (int j = mr_; j < m; ++j) cddot(j) = k.b1(j);
  for (int i = 0; i < mr_; ++i) {
    cd v = k.b1(i);
    for (int j = 0; j < ms_; ++j) v += N_(i, j) * cdot(mr_ + j);
    cddot(i) = v;
  }
}

Eigen::VectorXd SpectralPropagator::reconstruct(const Eigen::VectorXcd& c) const { return (T_ * c).real(); }

Eigen::RowVectorXcd SpectralPropagator::functional(const Eigen::RowVectorXd& g) const { return g.cast<cd>() * T_; }

void SpectralPropagator::derivative_bounds(const Eigen::RowVectorXcd& p, const ModalCoeffs& k,
                                           const Eigen::VectorXcd& c, double tau0, double h, double& M2,
                                           double& M3) const {
  const int m = mr_ + ms_;
  M2 = 0.0;
  M3 = 0.0;
  for (int j = m; j < n_; ++j) {
    const double pj = std::abs(p(j));
    if (pj == 0.0) continue;
    const cd l = lambda_(j - m);
    const double al = std::abs(l);
    const double bb = std::abs(k.b0(j) + tau0 * k.b1(j));  // |beta(tau0)|
    const double b1 = std::abs(k.b1(j));
    const double growth = std::exp(std::max(0.0, l.real()) * h);
    const double bxi = growth * (std::abs(c(j)) + bb * h + 0.5 * b1 * h * h);  // >= |xi| on the interval
    const double bbeta = bb + b1 * h;                                          // >= |beta| on the interval
    M2 += pj * (al * al * bxi + al * bbeta + b1);
    M3 += pj * (al * al * al * bxi + al * al * bbeta + al * b1);
  }
  for (int i = 0; i < mr_; ++i) {
    const double pi = std::abs(p(i));
    if (pi == 0.0) continue;
    double d2 = std::abs(k.b1(i)), d3 = 0.0;
    for (int j = 0; j < ms_; ++j) {
      const double nij = std::abs(N_(i, j));
      d2 += nij * (std::abs(k.b0(mr_ + j) + tau0 * k.b1(mr_ + j)) + std::abs(k.b1(mr_ + j)) * h);
      d3 += nij * std::abs(k.b1(mr_ + j));
    }
    M2 += pi * d2;
    M3 += pi * d3;
  }
  for (int j = mr_; j < m; ++j) M2 += std::abs(p(j)) * std::abs(k.b1(j));
  // Rounding in the bound itself: a relative margin.
  M2 *= 1.0 + 1e-12;
  M3 *= 1.0 + 1e-12;
}

}  // namespace clunk
