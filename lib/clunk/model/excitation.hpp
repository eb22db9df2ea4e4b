// Piecewise-linear external torques (paper eq 4 and any table of breakpoints).
//
// Each channel drives one inertia with a torque T(t) (N m) given by breakpoints (t_k, T_k), t in s, linear
// between breakpoints and constant outside them. Two breakpoints at the same time make a jump; at the jump
// time the torque takes the later value (right limit). The solver starts a new segment at every breakpoint,
// so within a segment each torque is exactly affine in time.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace clunk {

struct Breakpoint {
  double t_s;
  double torque_N_m;
};

struct TorqueChannel {
  int inertia = 0;
  std::vector<Breakpoint> points;  ///< non-decreasing in t; at least one
};

class Excitation {
 public:
  Excitation() = default;
  /// Validates (finite values, non-decreasing times, inertia within n_inertias). Throws InputError.
  Excitation(std::vector<TorqueChannel> channels, int n_inertias, const std::string& source = "excitation");

  /// The paper's ramp (eq 4): Tm until ta, linear to Tm + dTm at tb, constant after.
  static Excitation ramp(int inertia, int n_inertias, double Tm_N_m, double dTm_N_m, double ta_s, double tb_s,
                         const std::string& source = "excitation");
  /// A constant torque on one inertia.
  static Excitation constant(int inertia, int n_inertias, double T_N_m);

  const std::vector<TorqueChannel>& channels() const { return channels_; }
  int n_inertias() const { return n_; }

  /// Torque vector at t (right limit at a jump), N m.
  Eigen::VectorXd torque(double t_s) const;
  /// Right derivative dT/dt at t, N m/s.
  Eigen::VectorXd slope(double t_s) const;
  /// Every breakpoint time, sorted and unique.
  std::vector<double> breakpoints() const;
  /// The affine piece of every channel that holds just after breakpoint time `piece_start_s` (any time
  /// before the first breakpoint selects the constant lead-in), evaluated at t_s: u0 = its value at t_s (N m),
  /// u1 = its slope (N m/s). The piece is chosen by the exact breakpoint value, never by re-evaluating at a
  /// rounded time, so a segment that starts an ulp before or after its breakpoint still gets the right piece.
  void affine_on_piece(double piece_start_s, double t_s, Eigen::VectorXd& u0, Eigen::VectorXd& u1) const;

 private:
  std::vector<TorqueChannel> channels_;
  int n_ = 0;
};

}  // namespace clunk
