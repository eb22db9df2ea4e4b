#include "clunk/model/spectral_propagator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include "clunk/errors.hpp"
#include "clunk/model/lapack.hpp"
#include "clunk/model/state_space.hpp"

namespace clunk {
namespace {

using cd = std::complex<double>;

}  // namespace

namespace {
// 1/i for the series below (a product instead of a division in each dependent step).
constexpr std::array<double, 19> kInv = {0.0,       1.0,        1.0 / 2,  1.0 / 3,  1.0 / 4,  1.0 / 5,  1.0 / 6,
                                         1.0 / 7,   1.0 / 8,    1.0 / 9,  1.0 / 10, 1.0 / 11, 1.0 / 12, 1.0 / 13,
                                         1.0 / 14,  1.0 / 15,   1.0 / 16, 1.0 / 17, 1.0 / 18};
// e^z - 1 = (e^x - 1) cos y - 2 sin^2(y/2) + i e^x sin y: no cancellation for any z; one sincos of y/2.
// Also gives e^x = |e^z|.
inline double exp_expm1_abs(cd z, cd& ez, cd& em1) {
  const double x = z.real(), y = z.imag();
  double sh = 0.0, ch = 1.0;
  if (y != 0.0) {
    sh = std::sin(0.5 * y);
    ch = std::cos(0.5 * y);
  }
  // One transcendental for e^x and e^x - 1: above x = -1/2 e^x = 1 + expm1(x) (within 1.2 ulp), below it
  // e^x - 1 = exp(x) - 1 lies in (-1, -0.39] (within 2 ulp).
  double ex, xm1;
  if (x > -0.5) {
    xm1 = std::expm1(x);
    ex = 1.0 + xm1;
  } else {
    ex = std::exp(x);
    xm1 = ex - 1.0;
  }
  const double sy = 2.0 * sh * ch, cy = 1.0 - 2.0 * sh * sh;
  ez = cd(ex * cy, ex * sy);
  em1 = cd(xm1 * cy - 2.0 * sh * sh, ex * sy);
  return ex;
}
}  // namespace

void exp_expm1(cd z, cd& ez, cd& em1) { exp_expm1_abs(z, ez, em1); }

// The first divisor of phi2's Horner series, 1/2 (1 + z/3 (1 + z/4 (... (1 + z/top)))), for |z|^2 < r2 < 0.04:
// the first term left out, |z|^(top-1) / (top+1)!, is below 4e-19 of phi2 ~ 1/2 at the top of each range
// (|z| = 0.2: top = 13, 5e-20; 0.1: 12, 3e-21; 0.01: 8, 6e-20; 0.001: 6, 4e-19). Fewer terms for the small
// arguments of short steps: the chain of products of the series is most of phi2's time. From |z| = 0.2 on
// the closed form (e^z - 1 - z)/z^2, whose cancellation costs 2 eps / |z| <= 10 eps (moving the switch there
// from |z| = 0.5 changed no event time of the map or of the example scenes).
inline int phi2_top(double r2) { return r2 < 1e-6 ? 6 : r2 < 1e-4 ? 8 : r2 < 1e-2 ? 12 : 13; }

cd phi2(cd z, cd em1) {
  if (z.imag() == 0.0 && em1.imag() == 0.0) {
    // A real mode in real arithmetic: the same operations on zero imaginary parts, bit for bit.
    const double x = z.real();
    if (x * x < 0.04) {
      double s2 = 1.0;
      for (int i = phi2_top(x * x); i >= 3; --i) s2 = 1.0 + x * (s2 * kInv[static_cast<std::size_t>(i)]);
      return 0.5 * s2;
    }
    const double inv = x / (x * x);
    return (em1.real() - x) * inv * inv;
  }
  if (const double r2 = std::norm(z); r2 < 0.04) {
    cd s2 = 1.0;  // phi2 = (1/2)(1 + z/3 (1 + z/4 (...))); truncation as phi2_top says
    for (int i = phi2_top(r2); i >= 3; --i) s2 = 1.0 + z * (s2 * kInv[static_cast<std::size_t>(i)]);
    return 0.5 * s2;
  }
  const cd inv = std::conj(z) / std::norm(z);
  return (em1 - z) * inv * inv;
}

cd phi3(cd z, cd p2) {
  if (z.imag() == 0.0 && p2.imag() == 0.0) {
    const double x = z.real();
    if (x * x < 0.25) {
      double s3 = 1.0;
      for (int i = 18; i >= 4; --i) s3 = 1.0 + x * (s3 * kInv[static_cast<std::size_t>(i)]);
      return s3 / 6.0;
    }
    return (p2.real() - 0.5) / x;
  }
  if (std::norm(z) < 0.25) {
    cd s3 = 1.0;  // phi3 = (1/6)(1 + z/4 (1 + z/5 (...))); truncation below 0.5^16/19! < 1e-21
    for (int i = 18; i >= 4; --i) s3 = 1.0 + z * (s3 * kInv[static_cast<std::size_t>(i)]);
    return s3 / 6.0;
  }
  return (p2 - 0.5) / z;
}

SpectralPropagator::SpectralPropagator(const Model& model, const Configuration& config, double w0, Method method,
                                       Eigensolver eigensolver)
    : structured_(method == Method::structured ||
                  (method == Method::automatic && 2 * model.n_inertias() >= kStructuredFrom)),
      lapack_(eigensolver == Eigensolver::lapack || (eigensolver == Eigensolver::automatic && structured_ && lapack::available())),
      w0_(w0),
      config_(config) {
  if (lapack_ && !lapack::available())
    throw NumericalError("LAPACK's dgeev was asked for, but OpenBLAS is not available (clunk/model/lapack.hpp)");
  offsets_ = model.offsets(config);
  stuck_ = model.stuck_elements(config);
  if (stuck_.empty()) {
    // Graph components: engaged springs (R), engaged springs or active dampers (S).
    decompose(model.J(), model.stiffness(config), model.damping(config), floating_groups(model, config, false),
              floating_groups(model, config, true), model.describe(config));
  } else {
    reduce_and_decompose(model, config);
  }
  // Whether the conjugate pairs of T's columns are exact (decompose() makes them so; the stuck reduction's
  // products keep them but for a rounding that is checked here, not assumed): then reconstruct() forms a
  // real state's term of each pair once.
  pairs_exact_ = true;
  for (int q = 0; q < ne_ - mr_ - ms_ && pairs_exact_; ++q) {
    if (pair_[static_cast<std::size_t>(q)] != 2) continue;
    const int j = mr_ + ms_ + q;
    pairs_exact_ = T_.col(j) == T_.col(j - 1).conjugate();
  }
  // The rows of the nonlinear elements' twists, which every segment of this configuration watches: kept
  // for a small model (where forming them would be a tenth of a segment's work), formed on demand for a
  // large one (where they would add a tenth to the memory of the cached decompositions).
  if (!structured_) {
    twist_functionals_.resize(static_cast<std::size_t>(model.n_elements()));
    for (int e : model.nonlinear_elements()) twist_functionals_[static_cast<std::size_t>(e)] = form_twist_functional(model, e);
  }
}

Eigen::RowVectorXcd SpectralPropagator::form_twist_functional(const Model& model, int e) const {
  const int n = model.n_inertias();
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(2 * n);
  g.head(n) = model.twist_row(e);
  return functional(g);
}

Eigen::RowVectorXcd SpectralPropagator::twist_functional(const Model& model, int e) const {
  Eigen::RowVectorXcd r;
  twist_functional(model, e, r);
  return r;
}

void SpectralPropagator::twist_functional(const Model& model, int e, Eigen::RowVectorXcd& out) const {
  if (static_cast<std::size_t>(e) < twist_functionals_.size() && twist_functionals_[static_cast<std::size_t>(e)].size() > 0)
    out = twist_functionals_[static_cast<std::size_t>(e)];  // copied into out's storage
  else
    out = form_twist_functional(model, e);
}

void SpectralPropagator::reduce_and_decompose(const Model& model, const Configuration& config) {
  const ConfigurationSystem sys = configuration_system(model, config);
  const std::string& where = sys.where;
  const Eigen::MatrixXd& E = sys.E;
  const Eigen::VectorXd& Jr = sys.J;
  const int n = model.n_inertias();
  const int nr = static_cast<int>(Jr.size());
  decompose(Jr, sys.K, sys.C, sys.R, sys.S, where);

  // Embed: x~ = [E 0; 0 E] T_r c_r + [V; 0] a_c + [0; V] a_v with V = J^-1 G (G^T J^-1 G)^-1, so that
  // G^T V = I and the mass-weighted projection P = Jr^-1 E^T J annihilates V (E^T G = 0). The frozen
  // coordinates are the stuck twists a_c = G^T theta (constant) and their rates a_v = G^T theta_dot / w0 (0).
  const int s = static_cast<int>(stuck_.size());
  const int nc = n_;  // reduced coordinates
  Eigen::MatrixXd G(n, s);
  for (int j = 0; j < s; ++j) G.col(j) = model.twist_row(stuck_[static_cast<std::size_t>(j)]).transpose();
  const Eigen::VectorXd Jinv = model.J().cwiseInverse();
  const Eigen::MatrixXd JG = Jinv.asDiagonal() * G;
  V_ = JG * (G.transpose() * JG).inverse();
  const Eigen::MatrixXd P = Jr.cwiseInverse().asDiagonal() * (E.transpose() * model.J().asDiagonal());
  Eigen::MatrixXcd T = Eigen::MatrixXcd::Zero(2 * n, 2 * n), Ti = Eigen::MatrixXcd::Zero(2 * n, 2 * n);
  T.topLeftCorner(n, nc) = E.cast<cd>() * T_.topRows(nr);
  T.block(n, 0, n, nc) = E.cast<cd>() * T_.bottomRows(nr);
  T.block(0, nc, n, s) = V_.cast<cd>();
  T.block(n, nc + s, n, s) = V_.cast<cd>();
  Ti.topLeftCorner(nc, n) = Tinv_.leftCols(nr) * P.cast<cd>();
  Ti.block(0, n, nc, n) = Tinv_.rightCols(nr) * P.cast<cd>();
  Ti.block(nc, 0, s, n) = G.transpose().cast<cd>();
  Ti.block(nc + s, n, s, n) = G.transpose().cast<cd>();
  T_ = std::move(T);
  Tinv_ = std::move(Ti);
  n_ = 2 * n;
  nf_ = 2 * s;
  const auto norm1 = [](const Eigen::MatrixXcd& M) { return M.cwiseAbs().colwise().sum().maxCoeff(); };
  condition_ = norm1(T_) * norm1(Tinv_);
  if (!std::isfinite(condition_) || condition_ > 1e11)
    throw NumericalError("stuck basis is ill-conditioned (condition " + std::to_string(condition_) + ") in configuration " + where);
  // The friction torque that holds the stuck constraints: lambda = V^T (u + f - K theta - C theta_dot).
  const Eigen::MatrixXd K = model.stiffness(config), C = model.damping(config);
  KV_ = K * V_;
  Eigen::MatrixXd h(s, 2 * n);
  h.leftCols(n) = -(V_.transpose() * K);
  h.rightCols(n) = -w0_ * (V_.transpose() * C);
  stick_rows_ = h.cast<cd>() * T_;
}

namespace {

// The state matrix A~ of one configuration and its products: structured, A~ is sparse (an identity block,
// and K and C with a few entries a row in a chain), so its products with the bases of decompose are sparse
// products, O(nnz n) instead of O(n^3) each.
struct StateOperator {
  const Eigen::MatrixXd& A;
  bool structured;
  Eigen::SparseMatrix<double> As;
  StateOperator(const Eigen::MatrixXd& a, bool s)
      : A(a), structured(s), As(s ? Eigen::SparseMatrix<double>(a.sparseView()) : Eigen::SparseMatrix<double>()) {}
  template <class X>
  Eigen::MatrixXd times(const X& x) const {
    if (structured) return As * x;
    return A * x;
  }
};

// The 1-norm of a basis or residual. Structured: |z| as sqrt(re^2 + im^2) (vectorised; hypot's overflow
// guard is moot for the entries of a basis that passes the check), a fifth of a large decomposition's
// checks; dense: hypot, as always.
double basis_norm1(const Eigen::MatrixXcd& M, bool structured) {
  if (!structured) return M.cwiseAbs().colwise().sum().maxCoeff();
  return (M.real().array().square() + M.imag().array().square()).sqrt().colwise().sum().maxCoeff();
}

// Left generalised null space of A~ (the rigid coordinates R, S) and its annihilator: the QR of L, whose
// Householder reflectors H = H_1 ... H_m give Q, the last n - m columns of H (the complementary invariant
// subspace). Structured, the products with Q are reflector applications, O(n^2 m) with m the (few) rigid
// coordinates. Pre: m = R.cols() + S.cols() > 0.
Eigen::HouseholderQR<Eigen::MatrixXd> rigid_annihilator(const Eigen::VectorXd& J, const Eigen::MatrixXd& C,
                                                        const Eigen::MatrixXd& R, const Eigen::MatrixXd& S, double w0) {
  const auto n = J.size();
  const auto mr = R.cols(), ms = S.cols();
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(2 * n, mr + ms);
  for (Eigen::Index j = 0; j < mr; ++j) {
    L.col(j).head(n) = C * R.col(j);
    L.col(j).tail(n) = w0 * (J.asDiagonal() * R.col(j));
  }
  for (Eigen::Index j = 0; j < ms; ++j) L.col(mr + j).head(n) = J.asDiagonal() * S.col(j);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(L);
}

// The eigenvalues (into lambda) and eigenvectors of A~ on the complement of the m rigid coordinates,
// Q^T A~ Q (none to reduce when m = 0: Q = I), as columns of the full state (Q V). Pre: nm > 0.
Eigen::MatrixXcd modal_eigenbasis(const StateOperator& op, const Eigen::HouseholderQR<Eigen::MatrixXd>& qr, int m,
                                  int nm, bool lapack_solver, const std::string& where, Eigen::VectorXcd& lambda) {
  const auto n2 = op.A.rows();
  Eigen::MatrixXcd modal_basis(n2, nm);
  Eigen::MatrixXd Ar;
  const Eigen::MatrixXd Qd = op.structured ? Eigen::MatrixXd()
                             : m > 0       ? Eigen::MatrixXd(Eigen::MatrixXd(qr.householderQ()).rightCols(nm))
                                           : Eigen::MatrixXd::Identity(n2, n2);
  if (!op.structured) {
    Ar = Qd.transpose() * op.A * Qd;
  } else if (m > 0) {
    // Q^T A Q: the trailing block of H^T (A Q), with A Q a sparse product.
    const Eigen::MatrixXd Q = Eigen::MatrixXd(qr.householderQ()).rightCols(nm);
    Eigen::MatrixXd AQ = op.As * Q;
    AQ.applyOnTheLeft(qr.householderQ().transpose());
    Ar = AQ.bottomRows(nm);
  } else {
    Ar = op.A;
  }
  Eigen::MatrixXcd V;
  if (lapack_solver) {
    if (!lapack::eigen_decomposition(Ar, lambda, V)) throw NumericalError("eigensolver (LAPACK dgeev) failed in configuration " + where);
  } else {
    Eigen::EigenSolver<Eigen::MatrixXd> es(Ar);
    if (es.info() != Eigen::Success) throw NumericalError("eigensolver failed in configuration " + where);
    lambda = es.eigenvalues();
    V = es.eigenvectors();
  }
  // Q V = H [0; V], real and imaginary parts apart (Q real).
  if (!op.structured) {
    modal_basis.real() = Qd * V.real();
    modal_basis.imag() = Qd * V.imag();
  } else if (m > 0) {
    Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n2, nm);
    X.bottomRows(nm) = V.real();
    X.applyOnTheLeft(qr.householderQ());
    modal_basis.real() = X;
    X.topRows(m).setZero();
    X.bottomRows(nm) = V.imag();
    X.applyOnTheLeft(qr.householderQ());
    modal_basis.imag() = X;
  } else {
    modal_basis = std::move(V);
  }
  return modal_basis;
}

// Conjugate pairs (EigenSolver lists them adjacent): the second column made exactly the conjugate of the
// first, so that the coordinates of a real state come in exact conjugate pairs; real modes' columns real.
// Returns the pairing per mode (0 real, 1 first of a pair, 2 its conjugate).
std::vector<std::int8_t> pair_conjugates(const Eigen::VectorXcd& lambda, Eigen::MatrixXcd& modal_basis, const std::string& where) {
  const auto nm = static_cast<int>(lambda.size());
  std::vector<std::int8_t> pair(static_cast<std::size_t>(nm), 0);
  for (int k = 0; k + 1 < nm; ++k) {
    if (lambda(k).imag() != 0.0 && lambda(k + 1) == std::conj(lambda(k)) && pair[static_cast<std::size_t>(k)] == 0) {
      pair[static_cast<std::size_t>(k)] = 1;
      pair[static_cast<std::size_t>(k + 1)] = 2;
      modal_basis.col(k + 1) = modal_basis.col(k).conjugate();
    }
  }
  for (int k = 0; k < nm; ++k)
    if (pair[static_cast<std::size_t>(k)] == 0) {
      if (lambda(k).imag() != 0.0) throw NumericalError("unpaired complex eigenvalue in configuration " + where);
      modal_basis.col(k) = modal_basis.col(k).real().cast<cd>();
    }
  return pair;
}

// Newton refinement of a slow real mode's block, A e2 = l e2 + Rb kappa, Rb^T e2 = 0, |e2| = 1, on the
// bordered system for (d, dkappa, dl), which brings e2 = w/sigma (u's rounding divided by sigma) back to
// rounding level. The bordered matrix is factorised once (partial pivoting: it is regular by construction)
// and reused by each step (a chord iteration: e2 and l move by rounding only, so it converges as fast).
// Structured, it is sparse but for the border e2 (A~ - l I, and R's indicator columns), and a sparse LU
// takes a fraction of the dense one's O(n^3): a floating group's slow mode, several per configuration of a
// chain with open clearances, had cost as much as the eigensolution. False (nothing refined) when the
// sparse factorisation fails: the plain eigenvector is then used, under the checks.
bool refine_slow_mode(const StateOperator& op, const Eigen::MatrixXd& R, const Eigen::MatrixXd& Rb, Eigen::VectorXd& e2,
                      Eigen::VectorXd& kappa, double& l) {
  const auto n2 = static_cast<int>(op.A.rows()), n = n2 / 2, mr = static_cast<int>(R.cols());
  const int nb = n2 + mr + 1;
  Eigen::PartialPivLU<Eigen::MatrixXd> blu;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> slu;
  if (op.structured) {
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(op.As.nonZeros() + 3 * n2 + 2 * n));
    for (int j = 0; j < op.As.outerSize(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator a(op.As, j); a; ++a) entries.emplace_back(a.row(), a.col(), a.value());
    for (int i = 0; i < n2; ++i) {
      entries.emplace_back(i, i, -l);
      entries.emplace_back(i, n2 + mr, -e2(i));
      entries.emplace_back(n2 + mr, i, e2(i));
    }
    for (int j = 0; j < mr; ++j)
      for (int i = 0; i < n; ++i)
        if (R(i, j) != 0.0) {
          entries.emplace_back(i, n2 + j, -R(i, j));
          entries.emplace_back(n2 + j, i, R(i, j));
        }
    Eigen::SparseMatrix<double> Bs(nb, nb);
    Bs.setFromTriplets(entries.begin(), entries.end());  // duplicates (A~'s diagonal, -l) are summed
    slu.compute(Bs);
    if (slu.info() != Eigen::Success) return false;
  } else {
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nb, nb);
    B.topLeftCorner(n2, n2) = op.A - l * Eigen::MatrixXd::Identity(n2, n2);
    B.block(0, n2, n2, mr) = -Rb;
    B.block(0, n2 + mr, n2, 1) = -e2;
    B.block(n2, 0, mr, n2) = Rb.transpose();
    B.block(n2 + mr, 0, 1, n2) = e2.transpose();
    blu.compute(B);
  }
  for (int it = 0; it < 3; ++it) {
    const Eigen::VectorXd res = op.times(e2) - l * e2 - Rb * kappa;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nb);
    rhs.head(n2) = -res;
    const Eigen::VectorXd d = op.structured ? Eigen::VectorXd(slu.solve(rhs)) : Eigen::VectorXd(blu.solve(rhs));
    if (!d.allFinite()) break;
    e2 += d.head(n2);
    kappa += d.segment(n2, mr);
    l += d(n2 + mr);
    const double nu = e2.norm();
    e2 /= nu;
    kappa /= nu;
  }
  return true;
}

// T^-1 for T = [R 0; 0 S | modal basis], with the structure of T's columns in its rows: real for real
// columns, conjugate in pairs.
Eigen::MatrixXcd basis_inverse(const Eigen::MatrixXcd& T, const std::vector<std::int8_t>& pair, int m, bool structured) {
  const auto nm = static_cast<int>(pair.size());
  Eigen::MatrixXcd Tinv;
  if (structured) {
    // T = Tr D with Tr real (a conjugate pair u, conj(u) of columns becomes Re u, Im u; real columns
    // stay) and D block diagonal ([[1, 1], [i, -i]] per pair), so T^-1 = D^-1 Tr^-1 with
    // D^-1 = [[1, -i], [1, i]]/2 per pair: one real inversion, a quarter of the complex one's work, whose
    // rows come out real for real columns and in exact conjugate pairs.
    Eigen::MatrixXd Tr = T.real();
    for (int k = 0; k < nm; ++k)
      if (pair[static_cast<std::size_t>(k)] == 2) Tr.col(m + k) = T.col(m + k - 1).imag();
    const Eigen::MatrixXd Tri = Eigen::PartialPivLU<Eigen::MatrixXd>(Tr).inverse();
    Tinv.resize(T.rows(), T.cols());
    Tinv.real() = Tri;
    Tinv.imag().setZero();
    for (int k = 0; k < nm; ++k) {
      if (pair[static_cast<std::size_t>(k)] != 1) continue;
      Tinv.row(m + k).real() = 0.5 * Tri.row(m + k);
      Tinv.row(m + k).imag() = -0.5 * Tri.row(m + k + 1);
      Tinv.row(m + k + 1) = Tinv.row(m + k).conjugate();
    }
  } else {
    // Partial pivoting: T's conditioning is checked by decompose, and project_state refines every product.
    Tinv = Eigen::PartialPivLU<Eigen::MatrixXcd>(T).inverse();
    for (int j = 0; j < m; ++j) Tinv.row(j) = Tinv.row(j).real().cast<cd>();
    for (int k = 0; k < nm; ++k) {
      const std::int8_t kind = pair[static_cast<std::size_t>(k)];
      if (kind == 0) Tinv.row(m + k) = Tinv.row(m + k).real().cast<cd>();
      if (kind == 2) Tinv.row(m + k) = Tinv.row(m + k - 1).conjugate();
    }
  }
  return Tinv;
}

// |A~ T - T A_bar|_1: A_bar is zero but for the chain couplings N, the slow-mode couplings K and the
// eigenvalues, so T A_bar is formed from those blocks; A real: A T as two real products.
double decomposition_residual(const StateOperator& op, const Eigen::MatrixXcd& T, const Eigen::MatrixXd& N,
                              const Eigen::MatrixXd& K, const Eigen::VectorXcd& lambda, int mr, int ms) {
  const auto n2 = T.rows();
  const int m = mr + ms, nm = static_cast<int>(lambda.size());
  Eigen::MatrixXcd res_mat = Eigen::MatrixXcd::Zero(n2, n2);
  res_mat.real() = op.times(T.real());
  res_mat.imag() = op.times(T.imag());
  if (mr > 0 && ms > 0) res_mat.middleCols(mr, ms) -= T.leftCols(mr) * N.cast<cd>();
  if (mr > 0 && nm > 0) res_mat.rightCols(nm) -= T.leftCols(mr) * K.cast<cd>();
  for (int k = 0; k < nm; ++k) res_mat.col(m + k) -= lambda(k) * T.col(m + k);
  return basis_norm1(res_mat, op.structured);
}

}  // namespace

void SpectralPropagator::decompose(const Eigen::VectorXd& J, const Eigen::MatrixXd& K, const Eigen::MatrixXd& C,
                                   const Eigen::MatrixXd& R, const Eigen::MatrixXd& S, const std::string& where) {
  const double w0 = w0_;
  const int n = static_cast<int>(J.size());
  n_ = 2 * n;
  ne_ = n_;
  if (n == 0) {
    // Nothing moves (stuck friction holds every inertia to ground): no coordinates but the frozen ones.
    mr_ = ms_ = 0;
    T_.resize(0, 0);
    Tinv_.resize(0, 0);
    N_.resize(0, 0);
    K_.resize(0, 0);
    coupled_.resize(0);
    lambda_.resize(0);
    inv_lambda_.resize(0);
    abs_lambda_.resize(0);
    pair_.clear();
    return;
  }
  const Eigen::MatrixXd A = state_matrix(J, K, C, w0);
  const StateOperator op(A, structured_);
  mr_ = static_cast<int>(R.cols());
  ms_ = static_cast<int>(S.cols());
  N_ = w0 * (R.transpose() * S);
  const int m = mr_ + ms_;
  const int nm = n_ - m;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr;
  if (m > 0) qr = rigid_annihilator(J, C, R, S, w0);
  lambda_.resize(nm);
  Eigen::MatrixXcd eigen_basis(n_, nm);
  if (nm > 0) eigen_basis = modal_eigenbasis(op, qr, m, nm, lapack_, where, lambda_);
  pair_ = pair_conjugates(lambda_, eigen_basis, where);
  // A real mode whose eigenvector lies close to the rigid vectors [r; 0] (the slow decay -c/J_eff of a
  // group tied to the rest only by a small damper across an open gap) makes T nearly singular. First
  // attempt (triangular): replace its eigenvector by the refined block of triangular_basis, and T stays
  // well conditioned. When that amplifies the eigenvector's rounding beyond the residual check (c below
  // ~1e-4 of the paper's scale), the plain eigenvectors are used instead, under the condition check.
  std::string failure;
  for (const bool triangular : {true, false}) {
    Eigen::MatrixXcd modal_basis = eigen_basis;
    K_ = Eigen::MatrixXd::Zero(mr_, nm);
    if (triangular && mr_ > 0) triangular_basis(op, R, modal_basis);
    coupled_ = K_.cwiseAbs().colwise().sum().transpose().array() > 0.0;
    if (triangular && !coupled_.any()) continue;  // nothing to change: the plain pass does the work
    T_.resize(n_, n_);
    T_.setZero();
    for (int j = 0; j < mr_; ++j) T_.col(j).head(n) = R.col(j).cast<cd>();
    for (int j = 0; j < ms_; ++j) T_.col(mr_ + j).tail(n) = S.col(j).cast<cd>();
    T_.rightCols(nm) = modal_basis;
    Tinv_ = basis_inverse(T_, pair_, m, structured_);
    failure = check_decomposition(op, where);
    if (failure.empty()) break;
  }
  if (!failure.empty()) throw NumericalError(failure);
  inv_lambda_ = lambda_.cwiseInverse();
  abs_lambda_ = lambda_.cwiseAbs();
  n_evaluated_ = static_cast<int>(std::count_if(pair_.begin(), pair_.end(), [](std::int8_t k) { return k != 2; }));
  max_rate_ = nm > 0 ? lambda_.cwiseAbs().maxCoeff() : 0.0;
}

// Each real mode u with |u - P u| = sigma < 1/2 (P the projection on the rigid vectors Rb = [R; 0]) gets the
// eigenvector e2 = (u - P u)/sigma, refined by refine_slow_mode: the pair then forms an upper-triangular
// block, A e2 = l e2 + (l/sigma) P u, i.e. a_r' gains kappa xi with kappa = l rho/sigma, rho = Rb^T u, set
// into K_ and lambda_.
template <class Op>
void SpectralPropagator::triangular_basis(const Op& op, const Eigen::MatrixXd& R, Eigen::MatrixXcd& modal_basis) {
  const int n = n_ / 2, nm = static_cast<int>(lambda_.size());
  Eigen::MatrixXd Rb = Eigen::MatrixXd::Zero(n_, mr_);
  Rb.topRows(n) = R;
  for (int k = 0; k < nm; ++k) {
    if (pair_[static_cast<std::size_t>(k)] != 0) continue;
    Eigen::VectorXd u = modal_basis.col(k).real();
    u.normalize();
    const Eigen::VectorXd rho = Rb.transpose() * u;
    const Eigen::VectorXd w = u - Rb * rho;
    const double sigma = w.norm();
    if (!(sigma < 0.5) || !(sigma > 0.0)) continue;
    Eigen::VectorXd e2 = w / sigma, kappa = lambda_(k).real() * rho / sigma;
    double l = lambda_(k).real();
    if (!refine_slow_mode(op, R, Rb, e2, kappa, l)) continue;
    lambda_(k) = l;
    modal_basis.col(k) = e2.cast<cd>();
    K_.col(k) = kappa;
  }
}

// The checks of a decomposition (T_, Tinv_, lambda_, N_, K_ set): T well conditioned (condition_ <= 1e11)
// and A~ T = T A_bar to 1e-9 of |A~| |T|. Returns the failure, empty when it passes.
template <class Op>
std::string SpectralPropagator::check_decomposition(const Op& op, const std::string& where) {
  condition_ = basis_norm1(T_, structured_) * basis_norm1(Tinv_, structured_);
  if (!std::isfinite(condition_) || condition_ > 1e11)
    return "modal basis is ill-conditioned (condition " + std::to_string(condition_) + ") in configuration " + where +
           ": near-defective eigenstructure (e.g. a tiny damper across an open clearance)";
  const double resid = decomposition_residual(op, T_, N_, K_, lambda_, mr_, ms_);
  const double scale = op.A.cwiseAbs().colwise().sum().maxCoeff() * basis_norm1(T_, structured_) + 1.0;
  if (!(resid <= 1e-9 * scale)) return "modal decomposition residual " + std::to_string(resid / scale) + " in configuration " + where;
  return {};
}

namespace {
// c += M.middleCols(first, v.size()) (v / divisor) for a complex M and a real v, column by column: a
// complex times a real is two products, where Eigen's complex product would cast v to complex and pay four
// (and allocate).
void add_complex_times_real(const Eigen::MatrixXcd& M, Eigen::Index first, const Eigen::VectorXd& v, double divisor,
                            Eigen::VectorXcd& c) {
  const Eigen::Index rows = M.rows();
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    const double vk = v(k) / divisor;
    if (vk == 0.0) continue;
    const std::complex<double>* col = M.col(first + k).data();
    for (Eigen::Index j = 0; j < rows; ++j) c(j) += col[j] * vk;
  }
}
}  // namespace

Eigen::VectorXcd SpectralPropagator::project_state(const Eigen::VectorXd& x) const {
  Eigen::VectorXcd c;
  Eigen::VectorXd residual;
  project_state(x, c, residual);
  return c;
}

void SpectralPropagator::project_state(const Eigen::VectorXd& x, Eigen::VectorXcd& c, Eigen::VectorXd& residual) const {
  // One step of iterative refinement: the plain product's error is ~cond(T) eps, and it would be paid at
  // every contact switch (an energy drift growing with the number of events); refined, it is ~eps.
  // x is real, and so is T c but for rounding (T's columns and c's coordinates come in conjugate pairs):
  // the residual is taken on the real part alone, which keeps c's pairs exactly conjugate.
  c.setZero(x.size());
  add_complex_times_real(Tinv_, 0, x, 1.0, c);
  reconstruct(c, residual);  // then x - Re(T c), in place
  residual = x - residual;
  add_complex_times_real(Tinv_, 0, residual, 1.0, c);
  // Stuck: the rates of the stuck twists are zero by the constraint (at the stick event they are zero to
  // the event tolerance; the mass-weighted projection removes what is left, conserving momentum).
  if (nf_ > 0) c.tail(nf_ / 2).setZero();
}

Eigen::VectorXcd SpectralPropagator::project_accel(const Eigen::VectorXd& accel) const {
  Eigen::VectorXcd c;
  project_accel(accel, c);
  return c;
}

void SpectralPropagator::project_accel(const Eigen::VectorXd& accel, Eigen::VectorXcd& c) const {
  const int n = n_ / 2;
  c.setZero(n_);
  add_complex_times_real(Tinv_, n, accel, w0_, c);
  if (nf_ > 0) c.tail(nf_).setZero();  // the stuck twists do not move: their input is taken by the constraint
}

Eigen::VectorXd SpectralPropagator::frozen_torque(const Eigen::VectorXcd& c) const {
  return -(KV_ * c.segment(ne_, nf_ / 2).real());
}

double SpectralPropagator::constraint_torque(int j, const Eigen::VectorXcd& c, const Eigen::VectorXd& u_N_m) const {
  return real_dot(stick_rows_.row(j), c) + V_.col(j).dot(u_N_m + offsets_);
}

void SpectralPropagator::derivative(const ModalCoeffs& k, double tau, const Eigen::VectorXcd& c,
                                    Eigen::VectorXcd& cdot) const {
  const int m = mr_ + ms_;
  cdot.resize(n_);
  for (int j = m; j < ne_; ++j) cdot(j) = lambda_(j - m) * c(j) + k.b0(j) + tau * k.b1(j);
  for (int j = ne_; j < n_; ++j) cdot(j) = 0.0;
  for (int j = mr_; j < m; ++j) cdot(j) = k.b0(j) + tau * k.b1(j);
  for (int i = 0; i < mr_; ++i) {
    cd v = k.b0(i) + tau * k.b1(i);
    for (int j = 0; j < ms_; ++j) v += N_(i, j) * c(mr_ + j);
    for (int q = 0; q < ne_ - m; ++q)
      if (coupled_(q)) v += K_(i, q) * c(m + q);
    cdot(i) = v;
  }
}

void SpectralPropagator::exponentials(const ModalCoeffs& k, double tau, ModalPoint& pt) const {
  const int m = mr_ + ms_, nm = ne_ - m;
  pt.tau = tau;
  pt.steps = 0;
  pt.modes.resize(static_cast<std::size_t>(n_evaluated_));
  ModalPoint::Mode* out = pt.modes.data();
  if (tau == 0.0) {
    // A segment's start (each segment's first sample, a state at an event): the values the general path
    // gives at z = 0, bit for bit (e^0 = 1, e^0 - 1 = z's real part, a zero of lambda's sign; phi2 = 1/2
    // and phi3 = 1/6 from their series' first terms), without the transcendentals.
    for (int q = 0; q < nm; ++q) {
      if (pair_[static_cast<std::size_t>(q)] == 2) continue;
      const int j = m + q;
      ModalPoint::Mode& md = *out++;
      md.ex = 1.0;
      md.ez = cd(1.0, 0.0);
      md.em1 = cd(lambda_(q).real() * tau, 0.0);
      const bool need2 = k.b1(j) != 0.0 || coupled_(q);
      md.p2 = need2 ? cd(0.5) : cd(0.0);
      md.p3 = coupled_(q) && k.b1(j) != 0.0 ? cd(1.0 / 6.0) : cd(0.0);
    }
    return;
  }
  for (int q = 0; q < nm; ++q) {
    if (pair_[static_cast<std::size_t>(q)] == 2) continue;  // the conjugate of the previous coordinate
    const int j = m + q;
    const cd z = lambda_(q) * tau;
    ModalPoint::Mode& md = *out++;
    md.ex = exp_expm1_abs(z, md.ez, md.em1);
    // Only coupled modes (always real) read phi3; phi2 also where the input has a slope.
    const bool need2 = k.b1(j) != 0.0 || coupled_(q);
    md.p2 = need2 ? phi2(z, md.em1) : cd(0.0);
    md.p3 = coupled_(q) && k.b1(j) != 0.0 ? phi3(z, md.p2) : cd(0.0);  // it multiplies b1 alone
  }
}

template <class ModeFactors>
void SpectralPropagator::fill_factors(double h, ModalPoint& f, const ModeFactors& mode) const {
  const int nm = ne_ - mr_ - ms_;
  f.tau = h;
  f.steps = 0;
  f.modes.resize(static_cast<std::size_t>(n_evaluated_));
  ModalPoint::Mode* out = f.modes.data();
  for (int q = 0; q < nm; ++q) {
    if (pair_[static_cast<std::size_t>(q)] == 2) continue;
    ModalPoint::Mode& md = *out++;
    mode(lambda_(q) * h, md);
    md.p2 = md.p3 = 0.0;
  }
}

void SpectralPropagator::step_factors(double h, ModalPoint& f) const {
  fill_factors(h, f, [](cd z, ModalPoint::Mode& md) { md.ex = exp_expm1_abs(z, md.ez, md.em1); });
}

bool SpectralPropagator::short_step_factors(double h, ModalPoint& f) const {
  const double r = max_rate_ * std::abs(h);
  if (!(r <= 1e-2)) return false;
  // e^z - 1 = z (1 + z/2 (1 + z/3 (...))) to z^top / top!: the first term left out, |z|^(top+1) / (top+1)!,
  // is below 2e-18 of e^z - 1 ~ z, with top set by each mode's own |z| (the root cuts' later steps are far
  // shorter than a scan's, and the slow modes' |z| far smaller): |z| <= 3e-9: top = 2 (1.5e-18); 3e-6: 3
  // (1.1e-18); 1e-4: 4 (8.3e-19); 1e-3: 5 (1.4e-18); 4e-3: 6 (8.1e-19); 1e-2: 8 (2.8e-22).
  fill_factors(h, f, [](cd z, ModalPoint::Mode& md) {
    const double r2 = std::norm(z);
    const int top = r2 <= 9e-18 ? 2 : r2 <= 9e-12 ? 3 : r2 <= 1e-8 ? 4 : r2 <= 1e-6 ? 5 : r2 <= 1.6e-5 ? 6 : 8;
    const double x = z.real();
    cd s = 1.0;
    double sx = 1.0;
    for (int i = top; i >= 2; --i) {
      s = 1.0 + z * (s * kInv[static_cast<std::size_t>(i)]);
      sx = 1.0 + x * (sx * kInv[static_cast<std::size_t>(i)]);
    }
    md.em1 = z * s;
    md.ez = 1.0 + md.em1;
    md.ex = 1.0 + x * sx;
  });
  return true;
}

void SpectralPropagator::step(const ModalCoeffs& k, const ModalPoint& from, const ModalPoint& f, double tau,
                              ModalPoint& to) const {
  const int m = mr_ + ms_, nm = ne_ - m;
  to.tau = tau;
  to.steps = from.steps + 1;
  to.modes.resize(static_cast<std::size_t>(n_evaluated_));
  const ModalPoint::Mode* a = from.modes.data();
  const ModalPoint::Mode* g = f.modes.data();
  ModalPoint::Mode* out = to.modes.data();
  for (int q = 0; q < nm; ++q) {
    if (pair_[static_cast<std::size_t>(q)] == 2) continue;
    const int j = m + q;
    ModalPoint::Mode& md = *out++;
    if (g->ez.imag() == 0.0) {  // a real mode in real arithmetic
      md.ez = a->ez.real() * g->ez.real();
      md.em1 = a->em1.real() * g->ez.real() + g->em1.real();
    } else {
      md.ez = a->ez * g->ez;
      md.em1 = a->em1 * g->ez + g->em1;
    }
    md.ex = a->ex * g->ex;
    ++a;
    ++g;
    const bool need2 = k.b1(j) != 0.0 || coupled_(q);
    if (!need2) {
      md.p2 = md.p3 = 0.0;
      continue;
    }
    const cd z = lambda_(q) * tau;
    md.p2 = phi2(z, md.em1);
    md.p3 = coupled_(q) && k.b1(j) != 0.0 ? phi3(z, md.p2) : cd(0.0);
  }
}

void SpectralPropagator::evaluate(const ModalCoeffs& k, double tau, Eigen::VectorXcd& c, Eigen::VectorXcd& cdot) const {
  ModalPoint pt;
  exponentials(k, tau, pt);
  evaluate(k, pt, c, cdot);
}

void SpectralPropagator::evaluate(const ModalCoeffs& k, const ModalPoint& pt, Eigen::VectorXcd& c,
                                  Eigen::VectorXcd& cdot, bool with_rate) const {
  const int m = mr_ + ms_;
  const double tau = pt.tau;
  c.resize(n_);
  cdot.resize(n_);
  const ModalPoint::Mode* md = pt.modes.data();
  for (int j = m; j < ne_; ++j) {
    const int q = j - m;
    const std::int8_t kind = pair_[static_cast<std::size_t>(q)];
    if (kind == 2) {
      c(j) = std::conj(c(j - 1));
      continue;
    }
    // xi = e^z xi0 + (e^z - 1)/l b0 + tau^2 phi2(z) b1, z = l tau (l != 0 in the modal part).
    const cd ez = md->ez, em1 = md->em1, p2 = md->p2;
    cd v = ez * k.c0(j) + em1 * inv_lambda_(q) * k.b0(j);
    if (k.b1(j) != 0.0) v += tau * tau * p2 * k.b1(j);
    if (coupled_(q)) {
      // integral of xi over [0, tau] for the rigid coordinates it drives (see the constructor)
      // kept in cdot until derivative() below overwrites it: no shared scratch, no allocation
      cdot(j) = em1 * inv_lambda_(q) * k.c0(j) + tau * tau * p2 * k.b0(j) + tau * tau * tau * md->p3 * k.b1(j);
    }
    c(j) = v;
    ++md;
  }
  for (int j = ne_; j < n_; ++j) c(j) = k.c0(j);
  const double t2 = 0.5 * tau * tau, t3 = tau * tau * tau / 6.0;
  for (int j = mr_; j < m; ++j) c(j) = k.c0(j) + tau * k.b0(j) + t2 * k.b1(j);
  for (int i = 0; i < mr_; ++i) {
    cd v = k.c0(i) + tau * k.b0(i) + t2 * k.b1(i);
    for (int j = 0; j < ms_; ++j)
      v += N_(i, j) * (tau * k.c0(mr_ + j) + t2 * k.b0(mr_ + j) + t3 * k.b1(mr_ + j));
    for (int q = 0; q < ne_ - m; ++q)
      if (coupled_(q)) v += K_(i, q) * cdot(m + q);
    c(i) = v;
  }
  if (with_rate) derivative(k, tau, c, cdot);
}

void SpectralPropagator::row_kernel(const Eigen::RowVectorXcd& r, const ModalCoeffs& k, RowKernel& f) const {
  const int m = mr_ + ms_, nm = ne_ - m;
  f.terms.resize(static_cast<std::size_t>(n_evaluated_));
  // Polynomial part: free velocities a_s = c0 + tau b0 + tau^2/2 b1; rigid displacements
  // a_r = c0 + tau b0 + tau^2/2 b1 + N (tau c0_s + tau^2/2 b0_s + tau^3/6 b1_s); frozen coordinates constant.
  cd p0 = 0.0, p1 = 0.0, p2 = 0.0, p3 = 0.0;
  for (int i = 0; i < mr_; ++i) {
    p0 += r(i) * k.c0(i);
    p1 += r(i) * k.b0(i);
    p2 += 0.5 * r(i) * k.b1(i);
  }
  for (int j = 0; j < ms_; ++j) {
    const int s = mr_ + j;
    cd rn = 0.0;  // what the free coordinate feeds into the rigid ones through N, seen by r
    for (int i = 0; i < mr_; ++i) rn += r(i) * N_(i, j);
    p0 += r(s) * k.c0(s);
    p1 += r(s) * k.b0(s) + rn * k.c0(s);
    p2 += 0.5 * (r(s) * k.b1(s) + rn * k.b0(s));
    p3 += rn * k.b1(s) / 6.0;
  }
  for (int j = ne_; j < n_; ++j) p0 += r(j) * k.c0(j);
  f.a0 = p0.real();
  f.a1 = p1.real();
  f.a2 = p2.real();
  f.a3 = p3.real();
  f.slope = false;
  RowKernel::Term* t = f.terms.data();
  for (int q = 0; q < nm; ++q) {
    const std::int8_t kind = pair_[static_cast<std::size_t>(q)];
    if (kind == 2) continue;
    const int j = m + q;
    // The row on this coordinate, its conjugate partner folded in: Re(r2 conj(c)) = Re(conj(r2) c).
    const cd rt = kind == 1 ? r(j) + std::conj(r(j + 1)) : r(j);
    // What the rigid coordinates take of this (real, slow) mode through K: sum_i r_i K_iq times its integral.
    cd D = 0.0;
    if (coupled_(q))
      for (int i = 0; i < mr_; ++i) D += r(i) * K_(i, q);
    const cd l = lambda_(q), il = inv_lambda_(q);
    const cd c0 = k.c0(j), b0 = k.b0(j), b1 = k.b1(j);
    const cd B0 = b0 * il, B1 = b1 * il, H = l * c0 + b0, G = l * H + b1;
    // xi = e^z c0 + (e^z - 1) B0 + tau^2 phi2 b1; xi' = e^z H + (e^z - 1) B1; xi'' = e^z G;
    // integral of xi = (e^z - 1) c0 / l + tau^2 phi2 b0 + tau^3 phi3 b1.
    t->v0 = rt * c0;
    t->v1 = rt * B0 + D * c0 * il;
    t->v2 = rt * b1 + D * b0;
    t->v3 = D * b1;
    t->d0 = rt * H + D * c0;
    t->d1 = rt * B1 + D * B0;
    t->d2 = D * b1;
    t->k0 = rt * G + D * H;
    t->k1 = D * B1;
    f.slope = f.slope || t->v2 != 0.0 || t->v3 != 0.0 || t->d2 != 0.0;
    t->r0 = D * H;
    t->r1 = D * B1;
    t->gA = std::sqrt(std::norm(rt * G));
    t->gB = std::sqrt(std::norm(D * G));
    t->g3 = std::sqrt(std::norm((rt * l + D) * G));
    t->re_lambda = l.real();
    const bool uncoupled = D == 0.0;
    t->ul = uncoupled ? t->k0 * il : cd(0.0);
    t->u = t->ul * il;
    t->abs_lambda = uncoupled ? abs_lambda_(q) : 0.0;
    ++t;
  }
}

namespace {
inline double re_mul(cd a, cd b) { return a.real() * b.real() - a.imag() * b.imag(); }
}  // namespace

KernelValues SpectralPropagator::kernel_values(const RowKernel& f, const ModalPoint& pt) {
  const double tau = pt.tau;
  const std::size_t n = f.terms.size();
  const RowKernel::Term* t = f.terms.data();
  const ModalPoint::Mode* md = pt.modes.data();
  double s0 = 0.0, s1 = 0.0, s2 = 0.0;
  for (std::size_t e = 0; e < n; ++e) {
    const cd ez = md[e].ez, em1 = md[e].em1;
    s0 += re_mul(t[e].v0, ez) + re_mul(t[e].v1, em1);
    s1 += re_mul(t[e].d0, ez) + re_mul(t[e].d1, em1);
    s2 += re_mul(t[e].k0, ez) + re_mul(t[e].k1, em1);
  }
  if (f.slope) {
    double v2 = 0.0, v3 = 0.0, d2 = 0.0;
    for (std::size_t e = 0; e < n; ++e) {
      v2 += re_mul(t[e].v2, md[e].p2);
      v3 += re_mul(t[e].v3, md[e].p3);
      d2 += re_mul(t[e].d2, md[e].p2);
    }
    s0 += tau * tau * (v2 + tau * v3);
    s1 += tau * tau * d2;
  }
  return {s0 + (f.a0 + tau * (f.a1 + tau * (f.a2 + tau * f.a3))), s1 + (f.a1 + tau * (2.0 * f.a2 + tau * 3.0 * f.a3)),
          s2 + (2.0 * f.a2 + 6.0 * f.a3 * tau)};
}

// Brent reads f alone: kernel_values's operations for it, in its order (the same bits).
double SpectralPropagator::kernel_value(const RowKernel& f, const ModalPoint& pt) {
  const double tau = pt.tau;
  const std::size_t n = f.terms.size();
  const RowKernel::Term* t = f.terms.data();
  const ModalPoint::Mode* md = pt.modes.data();
  double s = 0.0;
  for (std::size_t e = 0; e < n; ++e) s += re_mul(t[e].v0, md[e].ez) + re_mul(t[e].v1, md[e].em1);
  if (f.slope) {
    double v2 = 0.0, v3 = 0.0;
    for (std::size_t e = 0; e < n; ++e) {
      v2 += re_mul(t[e].v2, md[e].p2);
      v3 += re_mul(t[e].v3, md[e].p3);
    }
    s += tau * tau * (v2 + tau * v3);
  }
  return s + (f.a0 + tau * (f.a1 + tau * (f.a2 + tau * f.a3)));
}

void SpectralPropagator::derivative_bounds(const RowKernel& f, const ModalPoint& pt, double h, double& M2, double& M3) {
  // On [tau0, tau0 + h] with s = tau - tau0: |e^{z(tau)}| <= e^{Re z(tau0)} e^{max(0, Re lambda) h}. The
  // modal part of f'' is Re sum r G e^z; the rigid part R(tau) is at most |R(tau0)| + h max |R'| with
  // R' = Re sum D G e^z + 6 a3; the third derivative is Re sum (r lambda + D) G e^z + 6 a3 (RowKernel).
  const std::size_t n = f.terms.size();
  const RowKernel::Term* t = f.terms.data();
  const ModalPoint::Mode* md = pt.modes.data();
  double own = 0.0, grow = 0.0, s3 = 0.0, R = 0.0;
  for (std::size_t e = 0; e < n; ++e) {
    const double a = (t[e].re_lambda > 0.0 ? std::exp(t[e].re_lambda * h) : 1.0) * md[e].ex;
    own += t[e].gA * a;
    grow += t[e].gB * a;
    s3 += t[e].g3 * a;
    R += re_mul(t[e].r0, md[e].ez) + re_mul(t[e].r1, md[e].em1);
  }
  const double u1 = 6.0 * f.a3;
  R += 2.0 * f.a2 + u1 * pt.tau;
  M2 = own + std::abs(R) + h * (grow + std::abs(u1));
  M3 = s3 + std::abs(u1);
  // Rounding in the bound itself: a relative margin.
  M2 *= 1.0 + 1e-12;
  M3 *= 1.0 + 1e-12;
}

bool SpectralPropagator::fast_split(const RowKernel& f, const ModalPoint& a, const ModalPoint& b, double h,
                                    double min_rate_h, FastSplit& out) {
  // As derivative_bounds, with the fast modes' terms left out of M2 and M3 and bounded instead by their
  // amplitude: |Re(u e^z)| <= |u| e^{Re z(a)} e^{max(0, Re lambda) h} on the interval.
  const std::size_t n = f.terms.size();
  const RowKernel::Term* t = f.terms.data();
  const ModalPoint::Mode* ma = a.modes.data();
  const ModalPoint::Mode* mb = b.modes.data();
  double own = 0.0, grow = 0.0, s3 = 0.0, R = 0.0, amp = 0.0;
  double fa = 0.0, da = 0.0, ca = 0.0, fb = 0.0, db = 0.0, cb = 0.0, rnd = 0.0;
  bool any = false;
  for (std::size_t e = 0; e < n; ++e) {
    const double g = (t[e].re_lambda > 0.0 ? std::exp(t[e].re_lambda * h) : 1.0) * ma[e].ex;
    if (t[e].abs_lambda * h > min_rate_h) {
      any = true;
      fa += re_mul(t[e].u, ma[e].ez);
      da += re_mul(t[e].ul, ma[e].ez);
      ca += re_mul(t[e].k0, ma[e].ez);
      fb += re_mul(t[e].u, mb[e].ez);
      db += re_mul(t[e].ul, mb[e].ez);
      cb += re_mul(t[e].k0, mb[e].ez);
      const double size = std::sqrt(std::norm(t[e].u)), lh = t[e].abs_lambda * h, ends = ma[e].ex + mb[e].ex;
      amp += size * g;
      rnd += size * (1.0 + lh * (1.0 + lh)) * ends;
      continue;
    }
    own += t[e].gA * g;
    grow += t[e].gB * g;
    s3 += t[e].g3 * g;
    R += re_mul(t[e].r0, ma[e].ez) + re_mul(t[e].r1, ma[e].em1);
  }
  if (!any) return false;
  const double u1 = 6.0 * f.a3;
  R += 2.0 * f.a2 + u1 * a.tau;
  out.M2 = (own + std::abs(R) + h * (grow + std::abs(u1))) * (1.0 + 1e-12);
  out.M3 = (s3 + std::abs(u1)) * (1.0 + 1e-12);
  out.amplitude = amp * (1.0 + 1e-12);
  out.fast[0] = fa;
  out.fast[1] = da;
  out.fast[2] = ca;
  out.fast[3] = fb;
  out.fast[4] = db;
  out.fast[5] = cb;
  // The fast part's values are subtracted from f's, which hold them: their rounding (|u|, |u lambda| and
  // |u lambda^2| at each end), as it enters the bounds (times 1, h and h^2).
  out.rounding = 64.0 * std::numeric_limits<double>::epsilon() * rnd;
  return true;
}

void SpectralPropagator::second_derivative(const ModalCoeffs& k, const Eigen::VectorXcd& cdot,
                                           Eigen::VectorXcd& cddot) const {
  const int m = mr_ + ms_;
  cddot.resize(n_);
  for (int j = m; j < ne_; ++j) cddot(j) = lambda_(j - m) * cdot(j) + k.b1(j);
  for (int j = ne_; j < n_; ++j) cddot(j) = 0.0;
  for (int j = mr_; j < m; ++j) cddot(j) = k.b1(j);
  for (int i = 0; i < mr_; ++i) {
    cd v = k.b1(i);
    for (int j = 0; j < ms_; ++j) v += N_(i, j) * cdot(mr_ + j);
    for (int q = 0; q < ne_ - m; ++q)
      if (coupled_(q)) v += K_(i, q) * cdot(m + q);
    cddot(i) = v;
  }
}

void SpectralPropagator::next_derivative(const Eigen::VectorXcd& ck, Eigen::VectorXcd& ck1) const {
  const int m = mr_ + ms_;
  ck1.resize(n_);
  for (int j = m; j < ne_; ++j) ck1(j) = lambda_(j - m) * ck(j);
  for (int j = ne_; j < n_; ++j) ck1(j) = 0.0;
  for (int j = mr_; j < m; ++j) ck1(j) = 0.0;
  for (int i = 0; i < mr_; ++i) {
    cd v = 0.0;
    for (int j = 0; j < ms_; ++j) v += N_(i, j) * ck(mr_ + j);
    for (int q = 0; q < ne_ - m; ++q)
      if (coupled_(q)) v += K_(i, q) * ck(m + q);
    ck1(i) = v;
  }
}

double SpectralPropagator::oscillatory_rate(int n) const {
  if (n <= 1) {  // the slowest: a minimum, without the list (the impact analysis asks at every gap entry)
    double slowest = std::numeric_limits<double>::infinity();
    for (int q = 0; q < n_modal(); ++q)
      if (pair_[static_cast<std::size_t>(q)] == 1) slowest = std::min(slowest, abs_lambda_(q));
    return std::isinf(slowest) ? max_rate_ : slowest;
  }
  std::vector<double> rates;
  for (int q = 0; q < n_modal(); ++q)
    if (pair_[static_cast<std::size_t>(q)] == 1) rates.push_back(abs_lambda_(q));
  if (rates.empty()) return max_rate_;
  std::sort(rates.begin(), rates.end());
  return rates[static_cast<std::size_t>(std::clamp(n, 1, static_cast<int>(rates.size())) - 1)];
}

Eigen::VectorXd SpectralPropagator::reconstruct(const Eigen::VectorXcd& c) const {
  Eigen::VectorXd x;
  reconstruct(c, x);
  return x;
}

void SpectralPropagator::reconstruct(const Eigen::VectorXcd& c, Eigen::VectorXd& x) const {
  // Re(T c) term by term: two products per entry, where the complex product would form the imaginary part
  // too and drop it.
  // The second of an exact conjugate pair of columns, on the conjugate of the first's coordinate (a real
  // state's), adds the same term as the first: it is formed once and added twice, bit for bit.
  x.setZero(T_.rows());
  const Eigen::Index rows = T_.rows();
  const int m = mr_ + ms_;
  double* xv = x.data();
  for (Eigen::Index j = 0; j < T_.cols(); ++j) {
    const double cr = c(j).real(), ci = c(j).imag();
    const cd* col = T_.col(j).data();
    if (pairs_exact_ && j >= m && j + 1 < ne_ && pair_[static_cast<std::size_t>(j - m)] == 1 && c(j + 1) == std::conj(c(j))) {
      for (Eigen::Index i = 0; i < rows; ++i) {
        const double t = col[i].real() * cr - col[i].imag() * ci;
        xv[i] += t;
        xv[i] += t;
      }
      ++j;
      continue;
    }
    for (Eigen::Index i = 0; i < rows; ++i) xv[i] += col[i].real() * cr - col[i].imag() * ci;
  }
}

Eigen::RowVectorXcd SpectralPropagator::functional(const Eigen::RowVectorXd& g) const { return g.cast<cd>() * T_; }

Eigen::RowVectorXcd SpectralPropagator::derivative_row(const Eigen::RowVectorXcd& r, const ModalCoeffs& k, double& k0,
                                                       double& k1) const {
  // The transpose of derivative(): column k of A_bar collects what coordinate k feeds.
  const int m = mr_ + ms_;
  Eigen::RowVectorXcd P = Eigen::RowVectorXcd::Zero(n_);
  input_terms(r, k, k0, k1);
  for (int q = 0; q < ne_ - m; ++q) P(m + q) = r(m + q) * lambda_(q);
  for (int i = 0; i < mr_; ++i) {
    for (int j = 0; j < ms_; ++j) P(mr_ + j) += r(i) * N_(i, j);
    for (int q = 0; q < ne_ - m; ++q)
      if (coupled_(q)) P(m + q) += r(i) * K_(i, q);
  }
  return P;
}

void SpectralPropagator::input_terms(const Eigen::RowVectorXcd& r, const ModalCoeffs& k, double& k0, double& k1) const {
  cd s0 = 0.0, s1 = 0.0;
  for (int j = 0; j < ne_; ++j) {  // frozen coordinates have c' = 0: no input term
    s0 += r(j) * k.b0(j);
    s1 += r(j) * k.b1(j);
  }
  k0 = s0.real();
  k1 = s1.real();
}

void SpectralPropagator::derivative_bounds(const Eigen::RowVectorXcd& p, const ModalCoeffs& k,
                                           const Eigen::VectorXcd& cddot, double h, double& M2, double& M3) const {
  // Modal coordinates: differentiating xi' = l xi + b0 + b1 tau twice gives (xi'')' = l xi'', so
  // xi''(tau0 + s) = e^{l s} xi''(tau0): |xi''| <= e^{max(0, Re l) h} |xi''(tau0)| on the interval and
  // |xi^(3)| <= |l| times that. Tight: a mode at rest under a constant load contributes nothing.
  const int m = mr_ + ms_;
  M2 = 0.0;
  M3 = 0.0;
  for (int j = m; j < ne_; ++j) {
    const double pj = std::sqrt(std::norm(p(j)));
    if (pj == 0.0) continue;
    const double re = lambda_(j - m).real();
    const double a2 = (re > 0.0 ? std::exp(re * h) : 1.0) * std::sqrt(std::norm(cddot(j)));
    M2 += pj * a2;
    M3 += pj * abs_lambda_(j - m) * a2;
  }
  // Rigid chains: a_s'' = b1_s (constant); a_r'' = N a_s' + b1_r grows by N b1_s per unit time.
  for (int i = 0; i < mr_; ++i) {
    const double pi = std::abs(p(i));
    if (pi == 0.0) continue;
    double d3 = 0.0;
    for (int j = 0; j < ms_; ++j) d3 += std::abs(N_(i, j)) * std::abs(k.b1(mr_ + j));
    // a coupled slow mode adds kappa xi'' to a_r''', with |xi''| <= e^{max(0, Re l) h} |xi''(tau0)|
    for (int q = 0; q < ne_ - m; ++q)
      if (coupled_(q)) {
        const double re = lambda_(q).real();
        d3 += std::abs(K_(i, q)) * (re > 0.0 ? std::exp(re * h) : 1.0) * std::sqrt(std::norm(cddot(m + q)));
      }
    M2 += pi * (std::abs(cddot(i)) + d3 * h);
    M3 += pi * d3;
  }
  for (int j = mr_; j < m; ++j) M2 += std::abs(p(j)) * std::abs(k.b1(j));
  // Rounding in the bound itself: a relative margin.
  M2 *= 1.0 + 1e-12;
  M3 *= 1.0 + 1e-12;
}

}  // namespace clunk
