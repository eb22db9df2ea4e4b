// The impulsive-source metrics Q2-Q7 at one impact (paper Section 4.2-4.3, eq 11-18).
//
// For the impact of clearance element e = (a, b) at t_p on side s, and a body of interest i:
//  Q2 (eq 11)  |1/2 J_a wa^2 sign(wa) - 1/2 J_b wb^2 sign(wb)| at t_p (velocities are continuous).
//  Q3 (eq 12)  theta_ddot_a - theta_ddot_b just before t_p (left limit: the in-gap accelerations).
//  Q4 (eq 13)  theta_dot_i(t_peak) - theta_dot_i(t_p): t_peak is the first peak of the impulse response *in
//              the sense of the impact*: the first time after t_p at which theta_ddot_i turns from the
//              impulse's sense to the opposite one. (The contact torque starts at zero at the boundary, so the
//              literal first extremum is often a trivial one microseconds later, driven by the in-gap
//              acceleration; it is skipped.) The sense on body i is +s for i = b, -s for i = a (the contact
//              torque has the sign s and acts as +T on b, -T on a), and +s for any other body.
//  Q5 (eq 14-15) T_e(t_peak) - T_e(t_p) for the element torque T_e = spring + damper, t_peak the first time
//              dT_e/dt turns from sense s to -s.
//  For Q4 and Q5 the search ends where the contact ends (the next gap entry of e): a response interrupted
//  there, as at a shallow secondary impact, takes its peak at the end of contact and is flagged.
//  Q6 (eq 16)  max - min of the first two peaks of theta_ddot_i after t_p: the first peak in the sense of
//              the impact (the jerk turns from sense to opposite), then the first opposite peak after it,
//              both within the Q7 window (skipping, as for Q4, trivial extrema just after a shallow impact).
//  Q7 (eq 17-18) (1/(tw1 + tw2)) * integral over [t_p, t_p + tw1 + tw2] of (theta_ddot_i w)^2, w = 1 on
//              [t_p, t_p + tw1), exp(xi (t - t_p - tw1)) after, xi = ln(0.1)/tw2 so that w = 0.1 at
//              t_p + tw1 + tw2. (The paper prints xi = ln(0.1/tw2), a misprint: that value is positive for
//              tw2 = 0.002 s and the window would grow.) In closed form on the exact segments (below).
//  Q7* = sqrt(Q7).
#pragma once

#include "clunk/metrics/impacts.hpp"
#include "clunk/solution/solution.hpp"

namespace clunk {

/// Window of eq 17.
struct Window {
  double tw1_s = 0.002;
  double tw2_s = 0.002;
  double xi_per_s() const;
  double weight(double dt_s) const;  ///< w at t_p + dt
  bool IsValid(std::string* error) const;
};

struct MetricOptions {
  int element = 1;  ///< clearance element
  int body = 2;     ///< body of interest (J3 in the paper)
  Window window;
};

struct ImpactMetrics {
  double Q2 = 0, Q3 = 0, Q4 = 0, Q5 = 0, Q6 = 0, Q7 = 0, Q7star = 0;
  double t_peak_Q4_s = 0, t_peak_Q5_s = 0, t_max_Q6_s = 0, t_min_Q6_s = 0;
  bool interrupted_Q4 = false, interrupted_Q5 = false, interrupted_Q6 = false;
};

/// Q2-Q7 at impact `im`. `t_contact_end_s` is the next gap entry of the element (or the end of the run).
ImpactMetrics impact_metrics(const Solution& sol, const Impact& im, double t_contact_end_s, const MetricOptions& opt);

/// The time of the gap entry that ends the contact begun at impact `im` (or the end of the solution).
double contact_end(const Solution& sol, const Impact& im, int element);

/// Windowed mean square of f over [t_p, t_p + tw1 + tw2] (eq 18), f given per segment of `sol`.
double windowed_mean_square(const Solution& sol, const std::function<double(std::size_t, double)>& f, double t_p_s,
                            const Window& w);

/// Q7 of body i's acceleration in closed form. On a piece of a segment (u in [0, h] from its start tau_a)
/// theta_ddot_i = sum_q E_q e^{l_q u} + F + G u exactly: the modal coordinates give
/// xi'(tau_a + u) = e^{l u} (xi'(tau_a) + b1/l) - b1/l, the free rigid velocities b0 + b1 tau (rigid
/// displacements and frozen twists carry no velocity). The weight is W0 e^{xi u}, so the integral of the
/// square is a finite sum over mode pairs of integral_0^h u^m e^{s u} du = h^(m+1) psi_m(s h), m <= 2,
/// psi_m(z) = integral_0^1 x^m e^{z x} dx (series for |z| < 1, the stable upward recurrence beyond). A piece
/// whose rounding estimate (64 eps (sum |terms|)^2 h W0^2) exceeds 1e-11 of its value (cancellation: a
/// slow mode under a ramp, b1/l large) is integrated by adaptive quadrature instead.
double windowed_mean_square_acceleration(const Solution& sol, int body, double t_p_s, const Window& w);

}  // namespace clunk
