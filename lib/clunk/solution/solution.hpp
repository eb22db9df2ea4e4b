// The result of a simulation: the piecewise-exact trajectory as segments, and the events between them.
//
// A segment is one contact configuration under one affine piece of the excitation; its state is exactly
// evaluable at any t in [t_begin, t_end] (no interpolation). At a segment boundary the displacement and
// velocity are continuous; accelerations and element torques take the right limit (the later segment).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "clunk/model/model.hpp"
#include "clunk/model/spectral_propagator.hpp"

namespace clunk {

/// A change of state of one element: of its contact state (a clearance: -1 contact on the negative side,
/// 0 in the gap, +1 contact on the positive side; a curve: its piece label) or, with `friction`, of its
/// friction state (kSlipNegative, kStick, kSlipPositive).
struct Event {
  double t_s = 0.0;
  int element = 0;
  std::int8_t from = 0;
  std::int8_t to = 0;
  bool friction = false;
  /// For a gap exit (from == 0) of the clearance SimulationOptions::visit_depth_element, recorded by the
  /// solver's own scan: the smallest s psi (rad) over the gap visit this event ends, s = +-1 the side the
  /// visit was entered from, certified within 1e-12 of the clearance (the deepest excursion from that side's
  /// boundary, as certified_minimum gives it). NaN otherwise: not asked for, another element, a visit entered
  /// from the centre (a run that starts in the gap) or one with no segment (entered and left at one instant).
  double visit_extreme_rad = std::numeric_limits<double>::quiet_NaN();
};

struct Segment {
  double t_begin_s = 0.0;
  double t_end_s = 0.0;
  std::shared_ptr<const SpectralPropagator> propagator;
  ModalCoeffs coeffs;
  Eigen::VectorXd u0_N_m;    ///< external torque at t_begin (right limit)
  Eigen::VectorXd u1_N_m_s;  ///< its slope on the segment
};

/// Dynamic state at one instant.
struct State {
  Eigen::VectorXd theta_rad;
  Eigen::VectorXd omega_rad_s;
  Eigen::VectorXd alpha_rad_s2;
};

/// Why a run ended (as Drake's ReturnReason, Ceres' TerminationType). A run that returns a result reached
/// its end time: every cap (event storm, scan limit, decomposition memory, the BDF's step and storage limits)
/// and every numerical trouble (a non-finite state, a failed step) stops the run with a NumericalError
/// instead, and there is no result to describe.
enum class Termination {
  reached_end_time,
};

/// The words of the outputs' "termination" field: "reached end time".
const char* to_string(Termination termination);

/// Why and how a run ended, with its counters (in the manner of Ceres' Solver::Summary).
struct SolverSummary {
  std::string solver = "exact";
  Termination termination = Termination::reached_end_time;
  std::size_t segments = 0;
  std::size_t events = 0;
  std::size_t configurations = 0;   ///< spectral decompositions computed (cache misses)
  std::size_t cache_hits = 0;       ///< decompositions found in the workspace's cache (or taken back, simulate.hpp)
  std::size_t cache_evictions = 0;  ///< least recently used decompositions evicted from the cache during the run
  std::size_t decomposition_bytes = 0;  ///< memory the workspace's cached decompositions hold at the end (bytes)
  std::size_t peak_decomposition_bytes = 0;  ///< the most they held during the run (bytes, <= the bound)
  /// Memory of the distinct decompositions this Solution's segments hold (bytes): what the result keeps alive,
  /// whatever the cache bound.
  std::size_t solution_decomposition_bytes = 0;
  std::size_t evaluations = 0;      ///< exact state evaluations during event location
  std::size_t root_iterations = 0;  ///< Brent iterations
  std::size_t scan_intervals = 0;
  /// The run's work cap (SimulationOptions::max_scan_intervals). The analyses of the solution (metrics,
  /// studies: clunk/metrics/signals.hpp) scan within what the run left of it.
  std::size_t max_scan_intervals = 20000000;
  /// Tangencies the event search could not certify at its depth guard (a touch within ~1e-16 s of the
  /// boundary; no crossing was taken there). 0 in every run we know of; reported so that it is never silent.
  std::size_t unresolved_tangencies = 0;
  double max_condition = 1.0;       ///< worst condition number of a modal basis used (accuracy ~ eps x this)
  double wall_time_s = 0.0;
};

/// What every solver's result offers, so that comparisons, studies and tests serve the exact solver and the
/// BDF alike: the events, the state at any t in [t_begin, t_end] and the run's summary.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual const Model& model() const = 0;
  virtual const std::vector<Event>& events() const = 0;
  virtual const SolverSummary& summary() const = 0;
  virtual double t_begin() const = 0;
  virtual double t_end() const = 0;
  /// State at t (for the exact solver the right limit at an event; for the BDF interpolated between steps).
  virtual State state(double t_s) const = 0;
  /// The configuration at t: every element's contact or piece state and friction state (for the exact
  /// solver the right limit at an event).
  virtual Configuration configuration_at(double t_s) const = 0;
  /// External torque vector at t, N m.
  virtual Eigen::VectorXd torque(double t_s) const = 0;
  /// Friction torque of element e at t (N m, Model::friction_torque): +-T_f while slipping, the constraint
  /// torque that holds it while stuck (|T| <= T_f), 0 for an element without friction.
  virtual double friction_torque(int element, double t_s) const = 0;
  /// The whole torque element e transmits at t (N m): spring + damper (eq 14 for k23) + friction.
  double element_torque(int element, double t_s) const;

 protected:
  Trajectory() = default;
  Trajectory(const Trajectory&) = default;
  Trajectory(Trajectory&&) = default;
  Trajectory& operator=(const Trajectory&) = default;
  Trajectory& operator=(Trajectory&&) = default;
};

class Workspace;

/// The exact solver's result.
class Solution final : public Trajectory {
 public:
  Solution(std::shared_ptr<const Model> model, std::vector<Segment> segments, std::vector<Event> events,
           SolverSummary summary);

  const Model& model() const override { return *model_; }
  const std::vector<Segment>& segments() const { return segments_; }
  const std::vector<Event>& events() const override { return events_; }
  const SolverSummary& summary() const override { return summary_; }
  double t_begin() const override { return segments_.front().t_begin_s; }
  double t_end() const override { return segments_.back().t_end_s; }

  /// Index of the segment that holds t (the later one at a boundary). Throws std::out_of_range outside.
  std::size_t segment_index(double t_s) const;
  /// Index of the segment that ends at or after t (the earlier one at a boundary).
  std::size_t segment_index_left(double t_s) const;
  State state(double t_s) const override;
  /// Left limit at t (accelerations of the segment that ends at t: e.g. the in-gap values just before an
  /// impact, eq 12).
  State state_left(double t_s) const;
  /// State of segment `index` at t (t may be any time; the segment's closed form is used).
  State state_in(std::size_t index, double t_s) const;
  const Configuration& configuration(double t_s) const;
  Configuration configuration_at(double t_s) const override { return configuration(t_s); }
  Eigen::VectorXd torque(double t_s) const override;
  double twist(int element, double t_s) const;
  /// While stuck, the constraint torque of the segment's modal coordinates (SpectralPropagator::constraint_torque).
  double friction_torque(int element, double t_s) const override;

 private:
  friend class Workspace;  // Workspace::recycle takes the segments' storage back
  std::shared_ptr<const Model> model_;
  std::vector<Segment> segments_;
  std::vector<Event> events_;
  SolverSummary summary_;
};

/// Energy balance of a solution (J): work of the external torques, dissipation in the dampers and the
/// friction elements, and the
/// kinetic and potential energy at the start and end. Integrals by adaptive Gauss-Kronrod quadrature on
/// each exact segment (relative accuracy ~1e-12).
struct EnergyBalance {
  double work_in_J = 0.0;
  double dissipated_J = 0.0;  ///< in the dampers
  double friction_J = 0.0;    ///< in the friction elements: T_f |psi(t1) - psi(t0)| per slipping segment, exact
  double kinetic_begin_J = 0.0, kinetic_end_J = 0.0;
  double potential_begin_J = 0.0, potential_end_J = 0.0;
  /// work_in - (delta kinetic + delta potential + dissipated)
  double residual_J() const {
    return work_in_J - (kinetic_end_J - kinetic_begin_J + potential_end_J - potential_begin_J + dissipated_J + friction_J);
  }
};
EnergyBalance energy_balance(const Solution& solution);

/// Kinetic and potential energy of a state in a configuration (J).
double kinetic_energy(const Model& model, const Eigen::VectorXd& omega_rad_s);
double potential_energy(const Model& model, const Configuration& config, const Eigen::VectorXd& theta_rad);

}  // namespace clunk
