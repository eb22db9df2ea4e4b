// The NVH outputs of a run, exact on the piecewise closed form: each element's torque extremes and its
// overshoot over the final value, each body's jerk extremes, each clearance's first impact.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "clunk/solution/solution.hpp"

namespace clunk {

/// Element e's whole torque over [t_begin, t_end]. The extremes are certified (certified_minimum: no
/// extremum hides between the search's points) within 1e-12 of the largest |torque| at a segment end, and
/// are values the torque takes (at t_max_s, t_min_s). A friction element that slips (+-T_f) throughout the
/// run is certified likewise; one that sticks in any segment has no certified extremes (its friction torque
/// there is a constraint torque, not one of the search's rows): `exact` is false and the extremes are NaN;
/// final_N_m is its whole torque all the same.
struct ElementTorqueExtremes {
  int element = 0;
  bool exact = true;
  double max_N_m = 0.0, t_max_s = 0.0;
  double min_N_m = 0.0, t_min_s = 0.0;
  double final_N_m = 0.0;      ///< the whole torque at t_end (Trajectory::element_torque)
  double overshoot_N_m = 0.0;  ///< max - final (>= 0 within the certificate): a tip-in's overshoot
  double undershoot_N_m = 0.0; ///< final - min: a tip-out's (the overshoot on the negative side)
};

/// Body i's jerk d^3 theta / dt^3 (rad/s^3), exact per piece (the state derivative of alpha; it jumps at
/// events, where both sides are searched). Certified as ElementTorqueExtremes.
struct BodyJerkExtremes {
  int inertia = 0;
  double max_rad_s3 = 0.0, t_max_s = 0.0;
  double min_rad_s3 = 0.0, t_min_s = 0.0;
};

/// A clearance element's first impact: its first event from the gap (0) into contact (+-1) after t_begin.
struct FirstImpact {
  int element = 0;
  std::optional<double> t_s;  ///< none: no impact in the run
  int side = 0;               ///< the contact side entered (+-1), 0 if none
};

/// A vehicle's longitudinal acceleration a = r alpha and jerk r d^3 theta / dt^3 of its body (the inertia
/// carrying the vehicle's mass reflected to the wheel, r the wheel radius): r times the body's certified
/// extremes (r > 0), at their times.
struct VehicleExtremes {
  int body = 0;
  double wheel_radius_m = 0.0;
  double accel_max_m_s2 = 0.0, t_accel_max_s = 0.0;
  double accel_min_m_s2 = 0.0, t_accel_min_s = 0.0;
  double jerk_max_m_s3 = 0.0, t_jerk_max_s = 0.0;
  double jerk_min_m_s3 = 0.0, t_jerk_min_s = 0.0;
};

struct NvhSummary {
  std::vector<ElementTorqueExtremes> elements;  ///< every element, in model order
  std::vector<BodyJerkExtremes> bodies;         ///< every inertia, in model order
  std::vector<FirstImpact> first_impacts;       ///< every clearance element, in model order
};

ElementTorqueExtremes element_torque_extremes(const Solution& sol, int element);
BodyJerkExtremes body_jerk_extremes(const Solution& sol, int inertia);
FirstImpact first_impact(const Solution& sol, int element);
/// Throws std::invalid_argument for a body outside the model or a wheel radius not finite and > 0.
VehicleExtremes vehicle_extremes(const Solution& sol, int body, double wheel_radius_m);
NvhSummary nvh_summary(const Solution& sol);

}  // namespace clunk
