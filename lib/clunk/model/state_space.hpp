// First-order form of eq 1 for one contact configuration (paper eq 3).
//
// State x = [theta; theta_dot] (rad, rad/s). Within a configuration
//   J theta_ddot + C theta_dot + K theta = u(t) + f        (f: clearance offsets, eq 6)
// so x_dot = A x + [0; J^-1 (u + f)] with A = [[0, I], [-J^-1 K, -J^-1 C]].
//
// The solver works in the balanced state x~ = [theta; theta_dot / w0] with the velocity scale w0 (rad/s),
// which makes both blocks of A of one magnitude (w0 near the fastest linearised frequency):
//   A~ = [[0, w0 I], [-J^-1 K / w0, -J^-1 C]].
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "clunk/model/model.hpp"

namespace clunk {

/// A~ for a configuration (w0 = 1 gives the unscaled A of eq 3).
Eigen::MatrixXd state_matrix(const Model& model, const Configuration& config, double w0_rad_s = 1.0);

/// The same from the diagonal inertias J, stiffness K and damping C (a reduced, stuck configuration).
Eigen::MatrixXd state_matrix(const Eigen::VectorXd& J_kg_m2, const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, double w0_rad_s);

/// An orthonormal basis (one column each) of the null space of the engaged springs' twist rows
/// (`with_dampers`: of the engaged springs' and active dampers' rows): the rigid displacements of a
/// configuration. For plain elements these are the indicator vectors (unit norm) of the groups of inertias
/// that no engaged spring (nor active damper) ties to ground, known combinatorially; for geared and general
/// twists, per component of the element graph, the null space of its small block of gains (an SVD whose
/// zero singular values are structural: the gains are the scene's numbers), checked against every row. So
/// the zero eigenvalues of a configuration are never decided by a threshold on a computed matrix.
Eigen::MatrixXd floating_groups(const Model& model, const Configuration& config, bool with_dampers);

/// The null space of sparse twist rows over n coordinates (each row one or more (coordinate, gain) terms),
/// as floating_groups computes it; `plain`: every row is theta_a - theta_b or theta_a. `where` names the
/// configuration in a NumericalError.
Eigen::MatrixXd null_space_of_rows(int n, const std::vector<std::vector<TwistTerm>>& rows, bool plain, const std::string& where);

/// The linear system of a configuration in its own coordinates. Without stuck friction elements these
/// are the inertia angles (E empty, J, K, C of the model, R and S = floating_groups). With stuck elements
/// (model.hpp, "Friction") the reduced coordinates q with theta = E q + const: each stuck constraint g .
/// theta = psi_s merges the inertias it ties (a weighted union-find over the stuck elements, which Model
/// keeps a forest), so E has one entry per row and E^T J E is diagonal (J); K and C are built from the
/// other elements' rows g E, a term whose gains cancel (an element across a stuck group) dropped as a
/// structural zero; R and S are their null spaces (null_space_of_rows).
struct ConfigurationSystem {
  Eigen::MatrixXd E;   ///< n x nr embedding; empty for the identity
  Eigen::VectorXd J;   ///< diagonal inertias, kg m^2
  Eigen::MatrixXd K, C;
  Eigen::MatrixXd R, S;
  std::string where;   ///< the configuration's description, for messages
};
ConfigurationSystem configuration_system(const Model& model, const Configuration& config);

/// A velocity scale for the balanced state: sqrt(max_i sum_e k_e / J_i) over the linearised model, or 1.
double velocity_scale(const Model& model);

}  // namespace clunk
