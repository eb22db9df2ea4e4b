// The one naming scheme of every CSV column and JSON key that carries a quantity (doc/outputs.md, "Names"):
// QUANTITY_OBJECT_UNIT, the object an inertia or element name of the scene, the unit SI with '_' for a
// product or quotient and a trailing digit for a power (rad_s2 = rad/s^2, N_m = N m, rad2_s4 = rad^2/s^4).
#pragma once

#include <string>

namespace clunk::cli::column {

inline std::string theta(const std::string& inertia) { return "theta_" + inertia + "_rad"; }
inline std::string omega(const std::string& inertia) { return "omega_" + inertia + "_rad_s"; }
inline std::string alpha(const std::string& inertia) { return "alpha_" + inertia + "_rad_s2"; }
inline std::string external_torque(const std::string& inertia) { return "Te_" + inertia + "_N_m"; }
inline std::string psi(const std::string& element) { return "psi_" + element + "_rad"; }
inline std::string psi_dot(const std::string& element) { return "psi_dot_" + element + "_rad_s"; }
inline std::string psi_hat(const std::string& element) { return "psi_hat_" + element + "_rad"; }
inline std::string torque(const std::string& element) { return "torque_" + element + "_N_m"; }

/// Q2-Q7 and Q7* with their units (impulse_metrics.hpp): kinetic energy, acceleration, velocity, torque,
/// acceleration, windowed mean square of an acceleration, and its square root. The sweep table adds the
/// point between name and unit (Q2_d_J).
inline constexpr const char* kQ2 = "Q2_J";
inline constexpr const char* kQ3 = "Q3_rad_s2";
inline constexpr const char* kQ4 = "Q4_rad_s";
inline constexpr const char* kQ5 = "Q5_N_m";
inline constexpr const char* kQ6 = "Q6_rad_s2";
inline constexpr const char* kQ7 = "Q7_rad2_s4";
inline constexpr const char* kQ7star = "Q7star_rad_s2";

}  // namespace clunk::cli::column
