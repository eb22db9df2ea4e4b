// Impact severity against the phase of the lowest mode at the linear system's zero crossing (the
// paper's Section 5.4 question: "impact response magnitudes versus the phase at zero crossings for both
// ramp-down and ramp-up transients").
//
// Linear reference. The scene with every clearance closed (delta = 0, each clearance element a linear
// spring; a static initial state is then eq 9 without eq 10's shift), solved by the exact solver. As
// delta -> 0 the clearance scene converges to it, so its zero crossings are where the clearance would open
// and close if the gap took no time (the paper's "points of zero crossing for the linear system").
//
// Zero crossing. A time where the element's twist psi_e (equivalently its spring torque k psi_e) changes
// sign. The damper torque c psi_dot is left out on purpose: a clearance opens and closes on the twist
// (|psi| = delta/2, eq 5), not on the total torque; the two crossings differ by about c/k (3e-7 s for k23).
// Crossings are located by the exact solver's certified event search (EventLocator) on the witness
// sign(psi) * psi, so none is missed; after a crossing the search resumes 1e-9 s later.
//
// Phase. On a segment of the linear solution (one affine piece p0 + p1 tau of the excitation) every modal
// coordinate of the exact solution is (spectral_propagator.hpp)
//   xi_k(tau) = e^{l tau} h_k - b0_k/l - b1_k/l^2 - b1_k tau/l,   h_k = xi_k(0) + b0_k/l + b1_k/l^2,
// i.e. a free transient h_k e^{l tau} on top of the part that follows the affine torque. For the oscillatory
// mode m (eigenvalues l, conj l, Im l > 0, modes counted from the slowest by |l|) the transient's share of
// the twist is Re z(t), with the phasor
//   z(t) = p_k h_k e^{l tau} + conj(p_k' h_k' e^{conj(l) tau}),   psi_e = Re(p c) (p: the twist functional),
// so Re z = A e^{Re(l) t} cos(Im(l) t + phi0): z rotates at the damped frequency and |z| is the mode's
// envelope in rad. The phase at a crossing of direction s (s = -1: psi goes from + to -, a tip-out; +1: from
// - to +) is
//   phi = arg(-s z)  in (-180, 180] degrees,
// measured so that it does not depend on the direction:
//   phi =   0: the mode sits at its extreme on the side the twist is leaving (its velocity is zero: a peak);
//   phi = +90: the mode moves with the crossing at its full rate (it adds |z| Im(l) to |psi_dot|);
//   phi = 180: the mode sits at its extreme on the side being entered (a trough);
//   phi = -90: the mode moves against the crossing at its full rate.
// During a ramp the "transient" is taken about the ramp's own affine part, after the ramp about the final
// static state: the transient is a pure decaying sinusoid on each piece, and the ramp corner tb restarts it
// (the paper: "not a pure decaying sinusoid until the ramp-down is complete").
//
// The map. For each direction (tip-out: Tm > 0 ramping down by dTm = -r Tm with r > 0 (eq 8); tip-in: the
// same with Tm < 0, so the torque ramps up through zero), each |Tm|, ratio and ramp time tb - ta (ta as in
// the scene), the clearance scene is simulated exactly, its first primary impact d found (metrics/impacts.hpp)
// and Q2-Q7 evaluated there; the linear reference of the same case gives the first crossing after ta and its
// phase. Cases run on threads with a workspace each and are stored by index: the result does not depend on
// the thread count.
#pragma once

#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "clunk/metrics/impacts.hpp"
#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solution/solution.hpp"

namespace clunk {

/// A copy of the scene whose model has clearance_rad[e] at element e (a rebuilt, validated Model; the
/// excitation, initial-state rule, time span and metric settings stay, so a static initial state follows
/// the new clearances). InputError (from Model) for a clearance the model refuses.
Scene with_clearances(const Scene& scene, const std::vector<double>& clearance_rad);
/// The scene with every clearance closed (delta = 0): the linear reference.
Scene linear_reference_scene(const Scene& scene);

/// One oscillatory mode's free transient in the twist of an element at one time (see above).
struct ModeTransient {
  std::complex<double> z;            ///< phasor: Re z is the mode's share of psi_e (rad)
  std::complex<double> lambda;       ///< eigenvalue, Im > 0 (1/s)
  double psi_dot_rad_s = 0.0;        ///< d/dt Re z: the mode's share of the twist rate
};

/// The transient of oscillatory mode `mode` (1 = slowest by |lambda|) of the configuration that `sol` is in
/// at t, in element `element`'s twist, from the exact modal solution of the segment holding t. Throws
/// InputError if the configuration has fewer oscillatory modes.
ModeTransient mode_transient(const Solution& sol, int element, int mode, double t_s);

struct ZeroCrossing {
  double t_s = 0.0;
  int direction = 0;                 ///< -1: psi from + to -, +1: from - to +
  double phase_deg = 0.0;            ///< arg(-direction z), (-180, 180]
  double amplitude_rad = 0.0;        ///< |z|
  double psi_dot_rad_s = 0.0;        ///< total twist rate at the crossing
  double mode_psi_dot_rad_s = 0.0;   ///< the mode's share of it
  bool during_ramp = false;          ///< the crossing lies on a piece where the torque changes
};

/// The zero crossings of element `element`'s twist in (t_from, sol.t_end()], at most `max_count`, with the
/// phase of `mode` at each. `sol` should be a run without clearance events (a linear reference).
std::vector<ZeroCrossing> zero_crossings(const Solution& sol, int element, int mode, double t_from_s,
                                         std::size_t max_count = 1000);

struct ZeroCrossingGrid {
  std::vector<double> Tm_N_m;        ///< |Tm| > 0; the direction gives the sign
  std::vector<double> ratios;        ///< r > 0: dTm = -r Tm (eq 8's convention, as `clunk map`)
  std::vector<double> ramp_times_s;  ///< tb - ta > 0
  bool tip_out = true, tip_in = true;
  std::size_t size() const;
  /// Non-empty, finite, Tm > 0, ratio > 0, ramp time > 0, at least one direction, at most 10^6 cases.
  /// Throws InputError naming `source` and the field.
  void validate(const std::string& source) const;
};

/// Tm = 40, 45.33, ..., 120 N m (16), ratio 1/1.4 ... 1.4 (25, linear), ramp time 5 ... 100 ms (25,
/// linear): 10^4 cases per direction.
ZeroCrossingGrid default_zero_crossing_grid();

struct ZeroCrossingOptions {
  int element = 1;                   ///< clearance element
  int mode = 1;                      ///< oscillatory mode of the linear reference, 1 = slowest
  ImpactOptions impacts;             ///< element set from `element`
  MetricOptions metrics;             ///< element set from `element`
  int threads = 1;
  /// Called after each case with (done, total), one call at a time.
  std::function<void(std::size_t, std::size_t)> progress;
};

struct ZeroCrossingCase {
  int direction = -1;                ///< -1 tip-out (ramp-down), +1 tip-in (ramp-up)
  double Tm_N_m = 0.0, dTm_N_m = 0.0, ramp_time_s = 0.0;
  std::optional<ZeroCrossing> crossing;  ///< first crossing of the linear reference after ta
  std::optional<Impact> d;               ///< first primary impact of the clearance scene
  std::optional<ImpactMetrics> metrics;  ///< Q2-Q7 at d
  std::size_t events = 0;
};

struct ZeroCrossingMap {
  ZeroCrossingGrid grid;
  double mode_f_Hz = 0.0, mode_zeta = 0.0;  ///< the chosen mode of the linear reference
  /// Index: direction (tip-out first), then Tm, ratio, ramp time (slowest to fastest).
  std::vector<ZeroCrossingCase> cases;
};

/// Runs the map. Throws InputError if the scene's excitation is not a single ramp, the element has no
/// clearance or the grid is bad; NumericalError as the solver.
ZeroCrossingMap run_zero_crossing_map(const Scene& scene, const ZeroCrossingGrid& grid, const ZeroCrossingOptions& options);

/// Summary of one direction of the map for the written finding (doc/open-questions.md).
struct PhaseBin {
  double lo_deg = 0.0, hi_deg = 0.0;
  int cases = 0;
  double median_Q4 = 0.0, median_Q7star = 0.0;  ///< normalised by the direction's largest |value|
  double median_Q7star_cell = 0.0;  ///< Q7* normalised by the largest of its (Tm, ratio) cell over the ramp times
  double median_mode_share = 0.0;   ///< the mode's share of the crossing rate, mode_psi_dot / psi_dot
};
struct RampRow {
  double ramp_time_s = 0.0;
  int cases = 0;                    ///< with a crossing and an impact
  double mean_phase_deg = 0.0;      ///< circular mean
  double median_Q7star_cell = 0.0;  ///< as PhaseBin
};
struct ZeroCrossingSummary {
  int direction = -1;
  int cases = 0, with_crossing = 0, with_impact = 0;
  std::vector<PhaseBin> bins;        ///< 12 bins of 30 degrees from -180
  int mildest_bin = -1, harshest_bin = -1;  ///< by median_Q7star_cell, among bins with >= 10 cases
  std::vector<RampRow> ramps;        ///< one per ramp time of the grid
  /// Over the (Tm, ratio) cells: max / min of Q7* across ramp times (cells with an impact at every ramp time).
  double ramp_effect_median = 0.0, ramp_effect_max = 0.0;
  /// Pearson correlation over cases with an impact of log Q7* with log |psi_dot| of the crossing, and of
  /// Q7* normalised per (Tm, ratio) cell with cos(phase) and sin(phase).
  double corr_log_rate = 0.0, corr_cos_phase = 0.0, corr_sin_phase = 0.0;
  /// The same with both Q7* and |psi_dot| normalised by the largest of their (Tm, ratio) cell.
  double corr_cell_rate = 0.0;
  /// t_d - t0 over the cases with a crossing and an impact (s): the time the clearance adds.
  double gap_time_min_s = 0.0, gap_time_median_s = 0.0, gap_time_max_s = 0.0;
};
ZeroCrossingSummary summarise(const ZeroCrossingMap& map, int direction);

}  // namespace clunk
