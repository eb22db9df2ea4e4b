// Exact propagation within one contact configuration.
//
// In a configuration the balanced state x~ = [theta; theta_dot/w0] obeys x~' = A~ x~ + b(t) with b affine in
// time on a segment (piecewise-linear torque, constant offsets). A~ may be singular and defective: a body
// group that no engaged spring ties to ground (e.g. J1-J2 while k23 is in its gap) has a rigid-body mode.
// Nothing here inverts A~ or assumes it diagonalisable. Instead the state space is split exactly:
//
//   x~ = T c,   c = [a_r; a_s; xi]
//
// - a_r (m_r): rigid displacement of each stiffness-floating group (null vector r of K, eigenvalue 0);
// - a_s (m_s): rigid velocity of each group that no engaged spring *or active damper* ties to ground
//   (indicator s): with C s = 0 these give Jordan chains [r;0] <- [0;s] of length 2 (the "free-free" case);
// - xi (rest): eigen-coordinates of A~ restricted to the complementary invariant subspace, which is the
//   annihilator of the left generalised null space {[C r; w0 J r], [J s; 0]}. All those eigenvalues are
//   non-zero, and the restriction is diagonalised by Eigen's EigenSolver.
//
// Both null-space bases are known from structure (graph components; for geared twists the null space of
// each component's small block of gains, state_space.hpp), so the zero eigenvalue is never computed
// numerically. Each coordinate then has a closed form for the affine input beta(tau) = b0 + b1 tau:
//   xi_k(tau) = e^{l tau} xi_k0 + (e^{l tau} - 1)/l b0_k + tau^2 phi2(l tau) b1_k   (phi2: exponential
//   a_s(tau)  = a_s0 + tau b0_s + tau^2/2 b1_s                                           integrals, stable
//   a_r(tau)  = a_r0 + tau (b0_r + N a_s0) + tau^2/2 (b1_r + N b0_s) + tau^3/6 N b1_s     near 0)
//               + kappa * integral_0^tau xi_k   (for slow real modes, see below)
// A configuration with stuck friction elements is decomposed in its reduced coordinates (the stuck groups
// merged, Model's friction note) and embedded back: c then ends with frozen coordinates, the stuck twists
// and their rates, constant on a segment (doc/design.md, "Friction").
// with N = w0 R^T S the coupling of the Jordan chains. A real mode whose eigenvector is nearly a rigid
// vector (a group tied to the rest only by a small damper across an open gap: eigenvalues 0 and -c/J_eff
// close together) is replaced by its part orthogonal to the rigid vectors; it then drives the rigid
// coordinate through kappa (an upper-triangular block), so T stays well conditioned. Every value at any tau is exact to rounding error
// and costs O(n) complex exponentials; no step size is involved.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "clunk/model/model.hpp"

namespace clunk {

/// Segment-local coefficients in the coordinates c (all complex; rigid parts have zero imaginary part).
struct ModalCoeffs {
  Eigen::VectorXcd c0;  ///< c at the segment start
  Eigen::VectorXcd b0;  ///< projected input at the segment start
  Eigen::VectorXcd b1;  ///< projected input slope
};

/// The exponentials of one local time for each evaluated modal coordinate (a conjugate pair counts once,
/// in the order of the coordinates): all that a functional of the state needs there besides powers of tau
/// (SpectralPropagator::RowKernel).
struct ModalPoint {
  struct Mode {
    std::complex<double> ez;   ///< e^z, z = lambda tau
    std::complex<double> em1;  ///< e^z - 1 (no cancellation near 0)
    std::complex<double> p2;   ///< phi2(z), where the input slope or a rigid coupling needs it (else 0)
    std::complex<double> p3;   ///< phi3(z), for a coupled mode (else 0)
    double ex;                 ///< e^{Re z} = |e^z| (for the derivative bounds)
  };
  double tau = 0.0;
  std::vector<Mode> modes;
  int steps = 0;  ///< products since the exponentials were last computed afresh (SpectralPropagator::step)
};

/// A real functional f(tau) = Re(r c(tau)) of the state on one segment, folded to one coefficient per
/// exponential (the witness kernel): with z = lambda tau for each evaluated mode,
///   f   = Re sum [v0 e^z + v1 (e^z - 1) + v2 tau^2 phi2(z) + v3 tau^3 phi3(z)] + a0 + a1 tau + a2 tau^2 + a3 tau^3
///   f'  = Re sum [d0 e^z + d1 (e^z - 1) + d2 tau^2 phi2(z)]                  + a1 + 2 a2 tau + 3 a3 tau^2
///   f'' = Re sum [k0 e^z + k1 (e^z - 1)]                                      + 2 a2 + 6 a3 tau
/// exactly, where a conjugate pair counts once (r_q + conj(r_q+1) on the first coordinate) and the rigid
/// coordinates' polynomials and their couplings to slow modes (D = sum_i r_i K_iq) are folded in. f, f', f''
/// at a point cost O(modes) products and no exponential beyond the point's. The bounds of the second and
/// third derivatives on an interval (derivative_bounds) split f'' as the modal coordinates' own part,
/// Re sum r G e^z (G = xi''(0), and xi'' = G e^z grows by e^{Re lambda s}), and the rigid coordinates' part
/// R(tau) = Re sum D xi'(tau) + 2 a2 + 6 a3 tau, bounded by |R(tau0)| + h max|R'| with
/// R' = Re sum D G e^z + 6 a3: the whole-state bound's construction, with each sum over coordinates taken
/// before the modulus (never looser).
struct RowKernel {
  struct Term {
    std::complex<double> v0, v1, v2, v3, d0, d1, d2, k0, k1;
    std::complex<double> r0, r1;  ///< R's modal part: Re sum [r0 e^z + r1 (e^z - 1)] = Re sum D xi'
    double gA;  ///< |r G|: the modal coordinate's own f''
    double gB;  ///< |D G|: R' of the rigid coordinates it drives
    double g3;  ///< |(r lambda + D) G|: its part of the third derivative
    double re_lambda;
    /// A mode that drives no rigid coordinate (D = 0): f'' = Re(k0 e^z) exactly, so its part of f is
    /// Re(u e^z) plus an affine function of tau, u = k0 / lambda^2, and of f' Re(ul e^z), ul = k0 / lambda.
    /// abs_lambda = |lambda| (0 for a coupled mode, which is never bounded by its amplitude).
    std::complex<double> u, ul;
    double abs_lambda;
  };
  std::vector<Term> terms;  ///< one per evaluated mode, in ModalPoint's order
  double a0 = 0.0, a1 = 0.0, a2 = 0.0, a3 = 0.0;
  bool slope = false;  ///< some v2, v3 or d2 is non-zero (the point's phi2/phi3 are read)
};

/// f, f' and f'' of a kernel at one point, in one pass.
struct KernelValues {
  double f = 0.0, d = 0.0, c = 0.0;
};

class SpectralPropagator {
 public:
  /// How the decomposition's O(n^3) products and T^-1 are formed. `dense`: dense products with A~ and the
  /// projector Q, T^-1 by a complex LU (the method of small models, unchanged to the last bit).
  /// `structured`: sparse products with A~, Q applied as its Householder reflectors, T^-1 by one real
  /// inversion (doc/design.md); the same checks, different rounding. `automatic`: structured from
  /// kStructuredFrom state coordinates (2n) on.
  enum class Method { automatic, dense, structured };
  static constexpr int kStructuredFrom = 64;
  /// The eigensolver of the modal part. `eigen`: Eigen's EigenSolver (Francis double-shift QR).
  /// `lapack`: LAPACK's dgeev from OpenBLAS (clunk/model/lapack.hpp: multishift QR with aggressive early
  /// deflation and blocked updates, 2-2.5x faster from 2n = 200). `automatic`: dgeev when the structured
  /// method is in effect and OpenBLAS is available, else Eigen (small models: unchanged to the last bit).
  enum class Eigensolver { automatic, eigen, lapack };

  /// Decomposes configuration `config` of `model` with velocity scale w0 (rad/s). Throws NumericalError
  /// if the decomposition is ill-conditioned (condition number of T above 1e11) or inaccurate, or if
  /// Eigensolver::lapack is asked for and OpenBLAS is not available.
  SpectralPropagator(const Model& model, const Configuration& config, double w0_rad_s, Method method = Method::automatic,
                     Eigensolver eigensolver = Eigensolver::automatic);

  int n_state() const { return n_; }
  int n_rigid() const { return mr_; }
  int n_free() const { return ms_; }
  int n_modal() const { return ne_ - mr_ - ms_; }
  /// The modal coordinate conjugate to modal coordinate q (0 <= q < n_modal()): q itself for a real
  /// eigenvalue, else the other of its pair (their eigenvalues, and the coefficients of a real state, are
  /// each other's conjugates).
  int conjugate_of(int q) const {
    const std::int8_t k = pair_[static_cast<std::size_t>(q)];
    return k == 1 ? q + 1 : k == 2 ? q - 1 : q;
  }
  /// Frozen coordinates of a stuck configuration: the stuck twists and their rates (2 per stuck element).
  int n_frozen() const { return nf_; }
  /// The stuck friction elements of this configuration, in element order (empty: nothing stuck).
  const std::vector<int>& stuck() const { return stuck_; }
  /// The constant torque (N m per inertia) that the stuck twists a_c of coordinates c exert through the
  /// springs, -K V a_c: part of a stuck segment's constant input. Only for n_frozen() > 0.
  Eigen::VectorXd frozen_torque(const Eigen::VectorXcd& c) const;
  /// The friction torque (N m) that holds stuck element stuck()[j] at coordinates c under external torque
  /// u: lambda = V^T (u + f - K theta - C theta_dot), V = J^-1 G (G^T J^-1 G)^-1. Linear in c and u, so it
  /// is a witness like any other (Re(stick_row(j) c) plus an affine function of time).
  double constraint_torque(int j, const Eigen::VectorXcd& c, const Eigen::VectorXd& u_N_m) const;
  const Eigen::RowVectorXcd stick_row(int j) const { return stick_rows_.row(j); }
  /// Row j of V^T (N m of friction per N m of external torque on each inertia).
  Eigen::RowVectorXd stick_input(int j) const { return V_.col(j).transpose(); }
  double w0() const { return w0_; }
  const Configuration& config() const { return config_; }
  /// Constant clearance offset torques of this configuration (eq 6), N m.
  const Eigen::VectorXd& offsets() const { return offsets_; }
  /// Eigenvalues of the modal part (1/s).
  const Eigen::VectorXcd& eigenvalues() const { return lambda_; }
  /// Largest |lambda| (1/s); 0 if the configuration is purely rigid.
  double max_rate() const { return max_rate_; }
  /// 1-norm condition number of the basis T.
  double condition() const { return condition_; }
  /// Whether LAPACK's dgeev (not Eigen's EigenSolver) computed the eigensolution.
  bool used_lapack() const { return lapack_; }
  /// Memory a decomposition of `model` holds (bytes): the complex bases T and T^-1 (2n x 2n each for n
  /// inertias) dominate; the couplings and per-mode vectors are bounded by the same again over 2n; and, for a
  /// small model, one row of 2n for each nonlinear element's twist (twist_functional).
  static std::size_t memory_bytes(const Model& model) {
    const std::size_t m = 2 * static_cast<std::size_t>(model.n_inertias());
    const std::size_t rows = m < kStructuredFrom ? model.nonlinear_elements().size() : 0;
    return 2 * m * m * sizeof(std::complex<double>) + m * m * sizeof(double) + 8 * m * sizeof(std::complex<double>) +
           rows * (m * sizeof(std::complex<double>) + 32) + 256;
  }

  /// Coordinates of a balanced state.
  Eigen::VectorXcd project_state(const Eigen::VectorXd& x_scaled) const;
  /// Coordinates of the input [0; accel/w0], accel = J^-1 (torque) in rad/s^2.
  Eigen::VectorXcd project_accel(const Eigen::VectorXd& accel_rad_s2) const;
  /// The same into c, bit for bit (no allocation once c, and project_state's scratch vector `residual`,
  /// have the state's size).
  void project_state(const Eigen::VectorXd& x_scaled, Eigen::VectorXcd& c, Eigen::VectorXd& residual) const;
  void project_accel(const Eigen::VectorXd& accel_rad_s2, Eigen::VectorXcd& c) const;

  /// c(tau) and c'(tau).
  void evaluate(const ModalCoeffs& k, double tau_s, Eigen::VectorXcd& c, Eigen::VectorXcd& cdot) const;
  /// The same from the exponentials of pt (exponentials(k, tau, pt)): bit for bit evaluate's result. Without
  /// `with_rate`, c alone (cdot is scratch).
  void evaluate(const ModalCoeffs& k, const ModalPoint& pt, Eigen::VectorXcd& c, Eigen::VectorXcd& cdot,
                bool with_rate = true) const;
  /// The exponentials of every modal coordinate at tau (no allocation once pt has the segment's size).
  void exponentials(const ModalCoeffs& k, double tau_s, ModalPoint& pt) const;
  /// The factors that step a point by h: e^{lambda h}, e^{lambda h} - 1 and e^{Re lambda h} of each
  /// evaluated mode (in a ModalPoint at tau = h, without phi2, phi3).
  void step_factors(double h_s, ModalPoint& f) const;
  /// The same for a short step, |lambda h| <= 1e-2 for every mode (max_rate() |h|), by the exponential's
  /// series (no transcendentals; the first term left out below 2e-18 of e^{lambda h} - 1); false, f
  /// untouched, for a longer one.
  bool short_step_factors(double h_s, ModalPoint& f) const;
  /// The exponentials at `from.tau` + h (f = step_factors(h)), labelled tau (the caller's fl(from.tau + h)):
  /// e^{z+zh} = e^z e^{zh} and e^{z+zh} - 1 = (e^z - 1) e^{zh} + (e^{zh} - 1), products instead of
  /// transcendentals, each adding a rounding or two to the point's. phi2 and phi3 are formed at tau as in
  /// exponentials().
  void step(const ModalCoeffs& k, const ModalPoint& from, const ModalPoint& f, double tau_s, ModalPoint& to) const;
  /// The closed form of Re(r c(tau)) on the segment of coefficients k (see RowKernel).
  void row_kernel(const Eigen::RowVectorXcd& r, const ModalCoeffs& k, RowKernel& out) const;
  /// f of a kernel at a point.
  static double kernel_value(const RowKernel& f, const ModalPoint& pt);
  /// f, f' and f'' at once.
  static KernelValues kernel_values(const RowKernel& f, const ModalPoint& pt);
  /// Rigorous bounds M2 and M3 on the second and third derivatives of f on [pt.tau, pt.tau + h].
  static void derivative_bounds(const RowKernel& f, const ModalPoint& pt, double h_s, double& M2, double& M3);
  /// f split on [a.tau, a.tau + h] (b at its end) into its fast modes F, those with |lambda| h > min_rate_h
  /// that drive no rigid coordinate, and the rest g = f - sum_F Re(u e^z): g's values f - fast at a and b
  /// (fast[0..2] at a, fast[3..5] at b: the fast part's f, f', f''), bounds M2, M3 on g'' and g''', and
  /// amplitude >= |sum_F Re(u e^z)| on the interval, and the rounding of g's values as it enters the
  /// bounds. False (nothing written) if F is empty.
  struct FastSplit {
    double fast[6];
    double M2, M3, amplitude, rounding;
  };
  static bool fast_split(const RowKernel& f, const ModalPoint& a, const ModalPoint& b, double h_s, double min_rate_h,
                         FastSplit& out);
  /// c'(tau) from c(tau) (cheap: no exponentials).
  void derivative(const ModalCoeffs& k, double tau_s, const Eigen::VectorXcd& c, Eigen::VectorXcd& cdot) const;
  /// c''(tau) from c'(tau).
  void second_derivative(const ModalCoeffs& k, const Eigen::VectorXcd& cdot, Eigen::VectorXcd& cddot) const;
  /// c^(k+1) from c^(k) for k >= 2, where the affine input has dropped out: modal coordinates lambda c,
  /// free-free velocities 0, rigid displacements N c_s + K c_modal. Gives every higher derivative of a
  /// witness at a point (the boundary rule of simulate.hpp).
  void next_derivative(const Eigen::VectorXcd& ck, Eigen::VectorXcd& ck1) const;
  /// |lambda| of the n-th slowest oscillatory mode (a conjugate pair counts once), n >= 1; the largest
  /// |lambda| if there are fewer.
  double oscillatory_rate(int n) const;
  /// x~ = Re(T c).
  Eigen::VectorXd reconstruct(const Eigen::VectorXcd& c) const;
  /// The same into x (no allocation once x has the state's size).
  void reconstruct(const Eigen::VectorXcd& c, Eigen::VectorXd& x) const;
  /// The row p with g . x~ = Re(p c) for a real functional g on the balanced state.
  Eigen::RowVectorXcd functional(const Eigen::RowVectorXd& g) const;
  /// functional() of nonlinear element e's twist (rad) of `model` (the one decomposed): computed with the
  /// decomposition of a small model (Method::dense), formed on each call for a large one.
  Eigen::RowVectorXcd twist_functional(const Model& model, int e) const;
  /// The same into out (no allocation once out has the size of a row).
  void twist_functional(const Model& model, int e, Eigen::RowVectorXcd& out) const;
  /// A row on c' as one on c: Re(r c'(tau)) = Re(P c(tau)) + k0 + k1 tau exactly on the segment of
  /// coefficients k, since c' = A_bar c + b0 + tau b1 coordinate by coordinate (modal: lambda c; free: the
  /// input only; rigid: the input, N c_free and K c_modal; frozen: 0). Returns P; k0, k1 in r's unit.
  Eigen::RowVectorXcd derivative_row(const Eigen::RowVectorXcd& r, const ModalCoeffs& k, double& k0, double& k1) const;
  /// derivative_row's k0 and k1 alone (P depends on the configuration only, k0 and k1 on the segment).
  void input_terms(const Eigen::RowVectorXcd& r, const ModalCoeffs& k, double& k0, double& k1) const;

  /// Rigorous bounds M2 >= |d^2/dtau^2 Re(p c)| and M3 >= |d^3/dtau^3 Re(p c)| on [tau0, tau0 + h], given
  /// c'' at tau0, from the whole state. The event search now uses the kernel's bounds (below); this one is
  /// their reference (tests/test_propagator.cpp: the kernel's are never looser).
  void derivative_bounds(const Eigen::RowVectorXcd& p, const ModalCoeffs& k, const Eigen::VectorXcd& cddot_tau0,
                         double h_s, double& M2, double& M3) const;

 private:
  /// Fills f with each evaluated mode's factors of a step h, mode(lambda h, its Mode) giving ez, em1 and ex.
  template <class ModeFactors>
  void fill_factors(double h_s, ModalPoint& f, const ModeFactors& mode) const;
  void decompose(const Eigen::VectorXd& J, const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::MatrixXd& R,
                 const Eigen::MatrixXd& S, const std::string& where);
  void reduce_and_decompose(const Model& model, const Configuration& config);
  // Phases of decompose (spectral_propagator.cpp; Op: its state operator).
  template <class Op>
  void triangular_basis(const Op& op, const Eigen::MatrixXd& R, Eigen::MatrixXcd& modal_basis);
  template <class Op>
  std::string check_decomposition(const Op& op, const std::string& where);

  bool structured_ = false;  ///< Method::structured in effect
  bool lapack_ = false;      ///< dgeev in effect
  bool pairs_exact_ = false;  ///< T's conjugate pairs of columns exact (the constructor checks)
  int n_ = 0, mr_ = 0, ms_ = 0;
  int ne_ = 0;  ///< end of the modal coordinates; [ne_, n_) are the frozen ones (stuck twists, then rates)
  int nf_ = 0;
  std::vector<int> stuck_;
  Eigen::MatrixXd V_, KV_;
  Eigen::MatrixXcd stick_rows_;
  double w0_ = 1.0;
  Configuration config_;
  Eigen::VectorXd offsets_;
  Eigen::VectorXcd lambda_;
  Eigen::VectorXcd inv_lambda_;
  Eigen::VectorXd abs_lambda_;
  /// Per modal coordinate: 0 real eigenvalue, 1 first of a conjugate pair, 2 its conjugate (c = conj of
  /// the previous coordinate for every real state, so it is not evaluated separately).
  std::vector<std::int8_t> pair_;
  int n_evaluated_ = 0;  ///< modal coordinates that are not the conjugate of the previous one
  Eigen::MatrixXd N_;        ///< m_r x m_s chain coupling
  Eigen::MatrixXd K_;        ///< m_r x n_modal coupling of slow real modes into the rigid coordinates
  Eigen::Array<bool, Eigen::Dynamic, 1> coupled_;  ///< modal coordinates with a non-zero column of K_
  Eigen::MatrixXcd T_, Tinv_;
  std::vector<Eigen::RowVectorXcd> twist_functionals_;  ///< by element (empty for the linear ones, and when structured)
  Eigen::RowVectorXcd form_twist_functional(const Model& model, int e) const;
  double max_rate_ = 0.0;
  double condition_ = 1.0;
};

/// Re(p c) for a row p from SpectralPropagator::functional and coordinates c.
inline double real_dot(const Eigen::RowVectorXcd& p, const Eigen::VectorXcd& c) { return (p * c).value().real(); }

/// e^z and e^z - 1, both to full relative accuracy for every z (no cancellation near 0).
void exp_expm1(std::complex<double> z, std::complex<double>& ez, std::complex<double>& em1);
/// phi2(z) = (e^z - 1 - z)/z^2 given em1 = e^z - 1: series for |z| < 1/5, closed form beyond.
std::complex<double> phi2(std::complex<double> z, std::complex<double> em1);
/// phi3(z) = (e^z - 1 - z - z^2/2)/z^3 given phi2(z): series for |z| < 1/2, (phi2 - 1/2)/z beyond.
std::complex<double> phi3(std::complex<double> z, std::complex<double> p2);

}  // namespace clunk
