// The torsional model: a set of inertias joined by elements (paper Section 2, eq 1, 5, 6).
//
// Units (SI, throughout clunk): angles rad, angular velocity rad/s, acceleration rad/s^2, time s,
// inertia kg m^2, stiffness N m/rad, damping N m s/rad, torque N m.
//
// An element joins inertia `a` to inertia `b` (or to ground). Its relative twist is psi = theta_a - theta_b
// (theta_ground = 0). An element with total clearance delta > 0 has three contact states (eq 5):
//   +1  psi >= +delta/2   spring torque k (psi - delta/2)
//    0  |psi| < delta/2   spring torque 0 (in the gap)
//   -1  psi <= -delta/2   spring torque k (psi + delta/2)
// The offsets -/+ k delta/2 are the torque offsets of eq 6. The damper torque c psi_dot acts in every state
// (the paper's constant C of eq 1 and 14) unless `damper_in_gap` is false, in which case it acts only in
// contact. The element torque is spring + damper; it acts as -T on `a` and +T on `b`.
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

/// One boundary witness of a clearance element in a contact state: w = sigma psi + kappa is >= 0 while the
/// state holds and fires (w <= 0) into state `to` at the boundary psi = boundary delta/2. In contact (+1, -1)
/// one witness watches its own boundary; in the gap (0) two watch both. The one rule of every solver.
struct BoundaryWitness {
  double sigma;         ///< +1 or -1
  double kappa_rad;     ///< +-delta/2
  std::int8_t to;       ///< state entered when it fires
  int boundary;         ///< +1: psi = +delta/2, -1: psi = -delta/2
  double value(double psi_rad) const { return sigma * psi_rad + kappa_rad; }
};
/// The witnesses of a clearance element of total clearance delta in state s (one, or two in the gap).
inline std::vector<BoundaryWitness> boundary_witnesses(double delta_rad, std::int8_t s) {
  const double half = 0.5 * delta_rad;
  if (s == 1) return {{1.0, -half, 0, 1}};    // psi - d/2 >= 0
  if (s == -1) return {{-1.0, -half, 0, -1}};  // -psi - d/2 >= 0
  return {{-1.0, half, 1, 1}, {1.0, half, -1, -1}};  // d/2 - psi >= 0 (leaves to +1); psi + d/2 >= 0
}

/// Largest |t| (s) of a run: beyond it double precision cannot resolve event times to 1e-10 s.
inline constexpr double kMaxAbsTime_s = 1e6;

inline constexpr int kGround = -1;

struct Inertia {
  std::string name;
  double J_kg_m2 = 0.0;
};

struct Element {
  std::string name;
  int a = 0;                   ///< inertia index
  int b = kGround;             ///< inertia index, or kGround
  double k_N_m_per_rad = 0.0;
  double c_N_m_s_per_rad = 0.0;
  double clearance_rad = 0.0;  ///< total clearance delta; 0 means a linear element
  bool damper_in_gap = true;
  bool has_clearance() const { return clearance_rad > 0.0; }
};

/// Contact state of every element: -1, 0 or +1 for clearance elements (see above); linear elements are
/// always +1 ("engaged") and their entry is ignored.
struct Configuration {
  std::vector<std::int8_t> state;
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
  /// Indices of the elements that have a clearance, in element order.
  const std::vector<int>& clearance_elements() const { return clearance_elements_; }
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
  /// Constant torque vector of the clearance offsets in a configuration (eq 6), N m.
  Eigen::VectorXd offsets(const Configuration& config) const;
  /// The linearised system: every clearance element engaged with zero clearance (eq 9's K).
  Eigen::MatrixXd linearised_stiffness() const;

  /// All clearance elements in contact on the positive side (the "all contact" configuration).
  Configuration all_contact() const;
  /// Contact state that a twist psi implies for element e (|psi| >= delta/2 is contact, eq 5).
  std::int8_t state_for_twist(int e, double psi_rad) const;
  /// Configuration implied by a displacement vector.
  Configuration configuration_for(const Eigen::VectorXd& theta_rad) const;
  /// A compact key for a configuration (base-3 over clearance elements).
  std::uint64_t key(const Configuration& config) const;

  /// Relative twist psi of element e for displacement theta.
  double twist(int e, const Eigen::VectorXd& theta) const;
  /// Spring torque of element e in state s at twist psi.
  double spring_torque(int e, std::int8_t s, double psi_rad) const;
  /// Damper torque of element e in state s at twist rate psi_dot.
  double damper_torque(int e, std::int8_t s, double psi_dot_rad_s) const;
  /// Element torque (spring + damper, N m) of element e in state s at angles theta and rates omega.
  double element_torque(int e, std::int8_t s, const Eigen::VectorXd& theta_rad, const Eigen::VectorXd& omega_rad_s) const;
  /// Potential energy stored in element e in state s at twist psi (J).
  double spring_energy(int e, std::int8_t s, double psi_rad) const;

  /// Whether the spring / damper of element e acts in state s.
  bool spring_active(int e, std::int8_t s) const;
  bool damper_active(int e, std::int8_t s) const;

  /// Human-readable name of a configuration, e.g. "k23=+1 k45=0"; "linear" when there is no clearance.
  std::string describe(const Configuration& config) const;

 private:

  std::vector<Inertia> inertias_;
  std::vector<Element> elements_;
  std::vector<int> clearance_elements_;
  Eigen::VectorXd J_;
};

}  // namespace clunk
