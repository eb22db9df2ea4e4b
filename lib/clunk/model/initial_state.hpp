// Initial states: the static twist of paper eq 9-10, generalised to any number of clearances, the static
// equilibrium of any piecewise-linear model, the steady state of a free one (steady_state below), or a
// given state.
//
// Static twist: theta_bar = K_lin^-1 T(t0) with every clearance element taken as a linear spring (eq 9).
// Then, for each clearance element e with static twist psi_bar_e, every coordinate on the side of e away
// from ground is turned by +-1/2 sign(psi_bar_e) delta_e (eq 10: the coordinates upstream of k23). The
// contact spring torque k (psi - sign delta/2) then equals the linear torque k psi_bar, so the shifted
// state is in equilibrium in its contact configuration. Requires a grounded model (K_lin invertible) and
// clearance elements that are bridges of the element graph (true of any chain).
//
// Any other model (gear ratios, general twists, curves, a clearance that is not such a bridge) gets the
// static equilibrium of its piecewise-linear stiffness (static_equilibrium below): the piece of every
// nonlinear element consistent with K(sigma) theta = T + f(sigma). It is refused (InputError) when there is
// none (a net torque on a group that nothing holds) or when it is not unique (a group floating in a gap).
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>

#include "clunk/model/excitation.hpp"
#include "clunk/model/model.hpp"

namespace clunk {

struct InitialState {
  Eigen::VectorXd theta_rad;
  Eigen::VectorXd omega_rad_s;
  /// Contact states, when known exactly (the static twist knows them); otherwise taken from theta.
  std::optional<Configuration> config;
  /// The constant acceleration of a steady state (rad/s^2 per inertia; zero for a static one); empty when
  /// the state is given.
  Eigen::VectorXd alpha_rad_s2 = {};
};

/// The speed of a steady state's rigid-body motion, given as the angular velocity of one inertia.
struct RigidSpeed {
  int inertia = 0;
  double speed_rad_s = 0.0;
};

/// The static equilibrium under the torques u (N m per inertia) by a finite piecewise-linear search
/// (initial_state.cpp). Throws InputError (field "initial.type") when there is no unique one.
InitialState static_equilibrium(const Model& model, const Eigen::VectorXd& u_N_m, const std::string& source = "initial");

/// Eq 9-10 at time t0 where they apply, else static_equilibrium. Throws InputError (field "initial") if
/// the static problem is not solvable.
InitialState static_initial_state(const Model& model, const Excitation& excitation, double t0_s,
                                  const std::string& source = "initial");

/// The steady state under the constant torques u (N m per inertia): every body has the same constant
/// acceleration along the rigid-body motions (the null space of the linearised stiffness with every friction
/// element stuck: the kinematically consistent motion of gear ratios and general twists), and the twists are
/// constant, those of the springs' equilibrium under the inertial load u - J alpha, found by the same exact
/// piecewise-linear search as the static state. A friction element beside a spring carries no torque; one
/// that alone joins two parts carries what the acceleration needs. The rigid velocity is zero, or that of
/// `speed`. InputError (field "initial.type", or "initial.speed_inertia") when there is no unique one: a
/// friction element must slip, a damper without a spring twists along a rigid motion, a part floats in a gap.
InitialState steady_state(const Model& model, const Eigen::VectorXd& u_N_m, const std::optional<RigidSpeed>& speed,
                          const std::string& source = "initial");

/// The steady state under the torques at t0: on a grounded model (nonsingular linearised stiffness) the
/// static state (static_initial_state) with a zero acceleration, else steady_state.
InitialState steady_initial_state(const Model& model, const Excitation& excitation, double t0_s,
                                  const std::optional<RigidSpeed>& speed, const std::string& source = "initial");

}  // namespace clunk
