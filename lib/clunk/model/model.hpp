// The torsional model: a set of inertias joined by elements (paper Section 2, eq 1, 5, 6), generalised to
// gear ratios, general twists and multi-piece spring characteristics (doc/design.md, "General elements").
//
// Units (SI, throughout clunk): angles rad, angular velocity rad/s, acceleration rad/s^2, time s,
// inertia kg m^2, stiffness N m/rad, damping N m s/rad, torque N m.
//
// Twist. An element's twist is a linear combination of inertia angles, psi = sum_i g_i theta_i. The plain
// element joins inertia `a` to inertia `b` (or to ground) with psi = theta_a - n theta_b, n = `ratio`
// (1 by default: the paper's elements; a gear mesh with the lash and the mesh stiffness on the `a` side
// otherwise). A `twist` list of (inertia, gain) terms replaces a/b/ratio (differentials, planetary sets).
// By virtual work the element torque T acts on inertia i as -g_i T: K gains k g g^T, C gains c g g^T.
//
// Characteristic. The spring torque is piecewise linear in psi. A linear element has one piece, T = k psi.
// A clearance element (total clearance delta > 0) has three (eq 5), labelled by the contact state:
//   +1  psi >= +delta/2   spring torque k (psi - delta/2)
//    0  |psi| < delta/2   spring torque 0 (in the gap)
//   -1  psi <= -delta/2   spring torque k (psi + delta/2)
// The offsets -/+ k delta/2 are the torque offsets of eq 6. A `curve` element gives points (psi_j, T_j),
// linear between them and extended with the end pieces' slopes; its pieces are labelled alike: 0 is the
// piece that holds psi = 0 (the right one if 0 is a point), +1, +2, ... above it, -1, ... below. A
// clearance is the curve [-delta/2 - 1, -delta/2, delta/2, delta/2 + 1] -> [-k, 0, 0, k]. The damper torque
// c psi_dot acts in every piece (the paper's constant C of eq 1 and 14) unless `damper_in_gap` is false, in
// which case it acts only in pieces of non-zero stiffness; a curve may instead give one damping per piece.
//
// Friction. An element may carry Coulomb friction T_f (N m, `friction`) acting on its twist rate, in parallel
// with its spring and damper (k = 0 makes a pure friction washer). Its friction state is one of
//   +1 slip+  psi_dot > 0, friction torque +T_f (resisting)
//    0 stick  psi_dot = 0, the friction torque is whatever holds the constraint, |T| <= T_f
//   -1 slip-  psi_dot < 0, friction torque -T_f
// While slipping the friction torque is a constant offset like eq 6's; while sticking the twist is a linear
// constraint g . theta = const that removes one degree of freedom (SpectralPropagator reduces the
// configuration exactly). Friction acts on twists of one or two inertias (a brake to ground, a clutch or a
// damper between two shafts, with any ratio), and friction elements may not close a loop (ground counts
// as one node): the stuck constraints are then always independent.
//
// A Model is validated on construction and immutable afterwards (the Pinocchio Model/Data split): every
// per-run buffer and cache lives in the solver's workspace.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace clunk {

/// One boundary witness of a nonlinear element in a state: w = sigma psi + kappa is >= 0 while the state
/// holds and fires (w <= 0) into state `to` at the breakpoint psi = -sigma kappa. A state has one witness per
/// neighbouring piece: the upper breakpoint first (sigma = -1), then the lower (sigma = +1). For a clearance:
/// in contact (+1, -1) one witness watches its own boundary; in the gap (0) two watch both. The one rule of
/// every solver.
struct BoundaryWitness {
  double sigma;         ///< +1 (lower breakpoint) or -1 (upper breakpoint)
  double kappa_rad;     ///< -sigma times the breakpoint
  std::int8_t to;       ///< state entered when it fires
  int boundary;         ///< index of the breakpoint among the element's breakpoints (0 = lowest)
  double value(double psi_rad) const { return sigma * psi_rad + kappa_rad; }
};

/// Name of a friction state: "slip+", "stick", "slip-".
const char* friction_state_name(std::int8_t s);

/// Largest |t| (s) of a run: beyond it double precision cannot resolve event times to 1e-10 s.
inline constexpr double kMaxAbsTime_s = 1e6;

inline constexpr int kGround = -1;

struct Inertia {
  std::string name;
  double J_kg_m2 = 0.0;
};

/// One term g theta_i of a general twist.
struct TwistTerm {
  int inertia = 0;
  double gain = 1.0;
};

/// A piecewise-linear spring characteristic through points (psi_j, T_j), j = 0..m (m >= 1 pieces).
struct SpringCurve {
  std::vector<double> twist_rad;               ///< strictly increasing
  std::vector<double> torque_N_m;              ///< non-decreasing (a spring: no negative stiffness)
  std::vector<double> damping_N_m_s_per_rad;   ///< empty (the element's c), or one per piece
};

struct Element {
  std::string name;
  int a = 0;                   ///< inertia index (the twist's `from`)
  int b = kGround;             ///< inertia index, or kGround
  double k_N_m_per_rad = 0.0;
  double c_N_m_s_per_rad = 0.0;
  double clearance_rad = 0.0;  ///< total clearance delta; 0 means a linear element
  bool damper_in_gap = true;
  double ratio = 1.0;          ///< psi = theta_a - ratio theta_b
  std::vector<TwistTerm> twist = {};  ///< if not empty: psi = sum gain theta_inertia (replaces a, b, ratio)
  std::optional<SpringCurve> curve = std::nullopt;  ///< if set: the spring characteristic (replaces k, clearance)
  double friction_N_m = 0.0;   ///< Coulomb friction torque T_f on the twist rate; 0 means none
  bool has_clearance() const { return clearance_rad > 0.0; }
  bool has_friction() const { return friction_N_m > 0.0; }
};

/// One linear piece of a characteristic: spring torque T = torque + slope (psi - anchor).
struct Piece {
  double slope_N_m_per_rad = 0.0;
  double anchor_rad = 0.0;
  double torque_N_m = 0.0;
  double damping_N_m_s_per_rad = 0.0;
  double spring_torque(double psi_rad) const { return torque_N_m + slope_N_m_per_rad * (psi_rad - anchor_rad); }
  /// The constant part of the spring torque, T - slope psi (N m).
  double offset_N_m() const { return torque_N_m - slope_N_m_per_rad * anchor_rad; }
};

/// Friction states (see above).
inline constexpr std::int8_t kSlipNegative = -1, kStick = 0, kSlipPositive = 1;

/// Contact state of every element: the signed piece label of each nonlinear element (see above: -1, 0,
/// +1 for a clearance); linear elements have one piece and their entry is ignored (all_contact sets +1).
/// `friction` holds the friction state of every element (entries of elements without friction are 0); it
/// is empty for a model without friction, and an empty one reads as every friction element stuck.
struct Configuration {
  std::vector<std::int8_t> state;
  std::vector<std::int8_t> friction = {};
  bool operator==(const Configuration&) const = default;
};

class Model {
 public:
  /// Validates and builds. Throws InputError naming `source` and the field ("element.k23.k").
  Model(std::vector<Inertia> inertias, std::vector<Element> elements, const std::string& source = "model");

  int n_inertias() const { return static_cast<int>(inertias_.size()); }
  int n_elements() const { return static_cast<int>(elements_.size()); }
  const std::vector<Inertia>& inertias() const { return inertias_; }
  const std::vector<Element>& elements() const { return elements_; }
  const Element& element(int e) const { return elements_[static_cast<std::size_t>(e)]; }
  /// Indices of the elements that have a clearance, in element order (the elements the clunk metrics,
  /// maps and phase planes are about).
  const std::vector<int>& clearance_elements() const { return clearance_elements_; }
  /// Indices of the elements with more than one piece (clearances and curves), in element order: the
  /// elements whose state the solvers track.
  const std::vector<int>& nonlinear_elements() const { return nonlinear_elements_; }
  /// Indices of the elements with friction, in element order.
  const std::vector<int>& friction_elements() const { return friction_elements_; }
  /// Friction state of element e in `config` (kStick for an empty friction vector).
  static std::int8_t friction_state(const Configuration& config, int e) {
    return config.friction.empty() ? kStick : config.friction[static_cast<std::size_t>(e)];
  }
  /// The friction elements stuck in `config`, in element order.
  std::vector<int> stuck_elements(const Configuration& config) const;
  /// Whether every element is a plain one (psi = theta_a - theta_b or theta_a, no ratio): the paper's kind.
  bool plain() const { return plain_; }
  /// The largest angle (rad) at which a twist still resolves a millionth of the smallest clearance (of 1 rad
  /// without clearances): |theta| eps <= 1e-6 delta_min. Beyond it a run is meaningless: the scene refuses
  /// such initial angles, and the solver stops with a NumericalError if the motion reaches them.
  double max_resolvable_angle_rad() const;

  std::optional<int> find_inertia(const std::string& name) const;
  std::optional<int> find_element(const std::string& name) const;

  /// Diagonal inertia matrix entries J (kg m^2).
  const Eigen::VectorXd& J() const { return J_; }
  /// Stiffness matrix of a contact configuration (clearance elements in the gap contribute nothing).
  Eigen::MatrixXd stiffness(const Configuration& config) const;
  /// Damping matrix of a configuration.
  Eigen::MatrixXd damping(const Configuration& config) const;
  /// Constant torque vector of the piece offsets in a configuration (eq 6) and of the slipping friction
  /// elements (-g T_f in slip+, +g T_f in slip-), N m.
  Eigen::VectorXd offsets(const Configuration& config) const;
  /// The linearised system: every element with its stiffest piece, clearances engaged with zero
  /// clearance (eq 9's K).
  Eigen::MatrixXd linearised_stiffness() const;

  /// Every clearance element in contact on the positive side, every curve in its piece 0, every friction
  /// element stuck (the "all contact" configuration).
  Configuration all_contact() const;
  /// State that a twist psi implies for element e (|psi| >= delta/2 is contact, eq 5; a breakpoint
  /// belongs to the piece further from piece 0).
  std::int8_t state_for_twist(int e, double psi_rad) const;
  /// Configuration implied by a displacement vector.
  Configuration configuration_for(const Eigen::VectorXd& theta_rad) const;
  /// A compact key for a configuration (mixed radix over the nonlinear elements, base 3 for clearances,
  /// then base 3 over the friction states).
  std::uint64_t key(const Configuration& config) const;

  /// The twist terms (inertia, gain) of element e; a grounded side has no term.
  const std::vector<TwistTerm>& terms(int e) const { return terms_[static_cast<std::size_t>(e)]; }
  /// The twist row g of element e (length n_inertias): psi = g . theta.
  Eigen::RowVectorXd twist_row(int e) const;
  /// Relative twist psi of element e for displacement theta (or its rate for a velocity vector).
  double twist(int e, const Eigen::VectorXd& theta) const;
  /// The pieces of element e (one for a linear element) and the breakpoints between them (rad).
  const std::vector<Piece>& pieces(int e) const { return pieces_[static_cast<std::size_t>(e)]; }
  const std::vector<double>& breakpoints(int e) const { return breaks_[static_cast<std::size_t>(e)]; }
  /// Lowest and highest state label of element e (0 and 0 for a linear element).
  int min_state(int e) const { return -zero_[static_cast<std::size_t>(e)]; }
  int max_state(int e) const;
  /// The piece of element e in state s.
  const Piece& piece(int e, std::int8_t s) const;
  /// The witnesses of element e in state s (one or two; none for a linear element).
  std::vector<BoundaryWitness> witnesses(int e, std::int8_t s) const;
  /// The same into out (at most two: the piece's upper and lower breakpoints); returns how many.
  int witnesses(int e, std::int8_t s, BoundaryWitness (&out)[2]) const;
  /// Spring torque of element e in state s at twist psi.
  double spring_torque(int e, std::int8_t s, double psi_rad) const;
  /// Damper torque of element e in state s at twist rate psi_dot.
  double damper_torque(int e, std::int8_t s, double psi_dot_rad_s) const;
  /// Spring + damper torque (N m) of element e in state s at angles theta and rates omega: the element
  /// torque without its friction (the whole torque is this + friction_torque).
  double element_torque(int e, std::int8_t s, const Eigen::VectorXd& theta_rad, const Eigen::VectorXd& omega_rad_s) const;
  /// The one rule of every solver's friction torque of element e in friction state s (see "Friction"):
  /// +T_f in slip+, -T_f in slip-, `constraint_torque_N_m` (the torque that holds it) while stuck, 0 for an
  /// element without friction.
  double friction_torque(int e, std::int8_t s, double constraint_torque_N_m) const;
  /// The map L (s x n, rows in stuck_elements(config) order; 0 rows if none is stuck) from the load
  /// F = u + f - K theta - C theta_dot of `config` (N m per inertia) to the constraint torques lambda = L F
  /// that hold its stuck friction elements: L = (G^T J^-1 G)^-1 G^T J^-1, G the stuck twist rows as columns
  /// (theta_ddot = J^-1 (F - G lambda) keeps G^T theta_dot constant).
  Eigen::MatrixXd stuck_constraint_map(const Configuration& config) const;
  /// Potential energy stored in element e in state s at twist psi (J): the integral of the spring torque
  /// from psi = 0 (a clearance: from its gap), continuous across breakpoints.
  double spring_energy(int e, std::int8_t s, double psi_rad) const;

  /// Whether the spring / damper of element e acts in state s.
  bool spring_active(int e, std::int8_t s) const;
  bool damper_active(int e, std::int8_t s) const;

  /// What the model made of its input that changes no result but the labels: each curve point between two
  /// pieces of one slope (to rounding) is no state change, and its pieces are merged into one (the states
  /// are labelled from the merged pieces). One line per point, naming its field.
  const std::vector<std::string>& notes() const { return notes_; }

  /// Human-readable name of a configuration, e.g. "k23=+1 k45=0 fric=stick"; "linear" when there is
  /// neither a nonlinear element nor friction.
  std::string describe(const Configuration& config) const;

 private:
  std::vector<Inertia> inertias_;
  std::vector<Element> elements_;
  std::vector<int> clearance_elements_, nonlinear_elements_, friction_elements_;
  std::vector<std::vector<TwistTerm>> terms_;
  std::vector<std::vector<Piece>> pieces_;
  std::vector<std::vector<double>> breaks_;
  std::vector<std::vector<double>> energy_at_anchor_;  ///< potential energy at each piece's anchor (J)
  std::vector<int> zero_;                              ///< index of piece 0 among the element's pieces
  std::vector<std::string> notes_;
  bool plain_ = true;
  Eigen::VectorXd J_;
};

}  // namespace clunk
