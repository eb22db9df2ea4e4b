// Cross-check backend: GSL's variable-order BDF (gsl_odeiv2_step_msbdf) with the analytic Jacobian, the
// counterpart of MATLAB's ODE15S that the paper used (Section 3.4).
//
// Two event modes:
//  - step_over: the paper's usage. The right-hand side is eq 1 with the clearance state taken from psi at
//    every evaluation (a discontinuous right-hand side); only hmax keeps the solver near the corners.
//    Events are read from sign changes between accepted steps (time by linear interpolation of psi).
//  - located:   the right-hand side uses the current contact state (smooth); after each step the witnesses
//    of the exact solver are checked on the cubic Hermite interpolant of the step, where each is a cubic in
//    t (so a crossing that enters and leaves within the step is found too), the earliest crossing is
//    located (Brent), the integration is redone from the step start exactly to it, the state switches and
//    the multistep history restarts. A clearance or curve that switches is put exactly on its breakpoint
//    (theta by the mass-weighted correction, within the BDF's error), and a witness on the boundary it was
//    switched across fires back only once it is beyond the BDF's error band of it (atol sum |g| + rtol |psi|
//    for a twist, sum |g_i| (atol + rtol |theta_dot_i|) for a slip's rate). A witness already below zero at
//    a step's start fires there.
// Coulomb friction (model.hpp, "Friction"):
//  - step_over: the friction torque T_f sign(psi_dot) (sign(0) = 0) in the right-hand side at every
//    evaluation, no stick state ("what others do"); friction events are sign changes of psi_dot between
//    accepted steps. Near stick the torque flips between evaluations and the steps collapse (chatter).
//  - located:   the exact solver's law. Slipping: the constant torque +-T_f, witness sigma psi_dot (-> stick).
//    Stuck (G the n x s twist rows of the stuck elements as columns, M = G^T J^-1 G): the constrained
//    dynamics theta_ddot = J^-1 (F - G lambda), F = u + f - K theta - C theta_dot,
//    lambda = M^-1 G^T J^-1 F (so G^T theta_dot stays constant), with the projected analytic Jacobian
//    P J^-1 K, P J^-1 C, P = I - J^-1 G M^-1 G^T; witnesses T_f - lambda (-> slip+), T_f + lambda (-> slip-).
//    At a stick the stuck twist rates are set to zero by the mass-weighted projection
//    theta_dot -= J^-1 G M^-1 G^T theta_dot; witnesses that fail at once then fire at the same instant, and
//    a slip that sticks and breaks away the other way is one event (slip+ -> slip-), as in the exact solver.
// The exact solver is the reference: tests and `clunk simulate --compare` measure this one against it.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "clunk/model/excitation.hpp"
#include "clunk/model/initial_state.hpp"
#include "clunk/model/model.hpp"
#include "clunk/solution/solution.hpp"

namespace clunk {

enum class BdfEvents { step_over, located };

struct BdfOptions {
  double rtol = 1e-3;
  double atol = -1.0;      ///< < 0: rtol / 1000, as the paper
  double hmax_s = 4e-5;    ///< the paper's Delta t_max
  BdfEvents events = BdfEvents::step_over;
  std::size_t max_steps = 50'000'000;
  /// Cap on the memory of the stored steps (t, x and x' of every accepted step, see bytes_per_step): a run
  /// that would store more stops with NumericalError instead of exhausting memory. Default 1 GiB.
  std::size_t max_stored_bytes = std::size_t{1} << 30;
  double atol_value() const { return atol < 0.0 ? rtol / 1000.0 : atol; }
  /// Approximate bytes stored per accepted step for n inertias (vectors' headers and heap blocks included).
  static std::size_t bytes_per_step(int n_inertias);
  /// The number of steps that may be stored: max_steps, or fewer if max_stored_bytes says so.
  std::size_t step_cap(int n_inertias) const;
  bool IsValid(std::string* error) const;
};

struct BdfStatistics {
  std::size_t steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0, rejected_steps = 0, restarts = 0;
  /// Step-over mode: right-hand-side evaluations at which a friction element's sign(psi_dot), and with it
  /// its friction torque, differs from the previous evaluation's (the chatter near stick; 0 in located mode).
  std::size_t friction_sign_changes = 0;
};

/// Accepted steps (t, x = [theta; theta_dot], x' and contact state) and the events read from them.
class BdfSolution final : public Trajectory {
 public:
  /// A configuration of located mode and the first step from which it holds.
  struct ConfigurationChange {
    std::size_t step;
    Configuration config;
  };
  BdfSolution(std::shared_ptr<const Model> model, std::vector<double> t, std::vector<Eigen::VectorXd> x,
              std::vector<Eigen::VectorXd> xdot, std::vector<Event> events, BdfStatistics stats, SolverSummary summary,
              Excitation excitation = {}, BdfEvents mode = BdfEvents::step_over,
              std::vector<ConfigurationChange> configurations = {});
  const Model& model() const override { return *model_; }
  const std::vector<double>& times() const { return t_; }
  const std::vector<Eigen::VectorXd>& states() const { return x_; }
  /// x' at each step point (theta_dot; theta_ddot) from the right-hand side there.
  const std::vector<Eigen::VectorXd>& rates() const { return xdot_; }
  const std::vector<Event>& events() const override { return events_; }
  const BdfStatistics& statistics() const { return stats_; }
  const SolverSummary& summary() const override { return summary_; }
  double t_begin() const override { return t_.front(); }
  double t_end() const override { return t_.back(); }
  /// theta, theta_dot by cubic Hermite interpolation between steps; theta_ddot linear between step values.
  State state(double t_s) const override;
  /// Located mode: the tracked configuration of the step that holds t (the later one at a step point, so the
  /// right limit at an event). Step-over mode: the right-hand side's, read from the interpolated state (the
  /// contact state from theta, the friction "state" sign(psi_dot), 0 meaning no friction torque).
  Configuration configuration_at(double t_s) const override;
  Eigen::VectorXd torque(double t_s) const override { return excitation_.torque(t_s); }
  /// Located mode: +-T_f slipping; stuck, lambda = L F (Model::stuck_constraint_map) of the interpolated
  /// state. Step-over mode: T_f sign(psi_dot), the torque its right-hand side applies.
  double friction_torque(int element, double t_s) const override;

 private:
  std::shared_ptr<const Model> model_;
  std::vector<double> t_;
  std::vector<Eigen::VectorXd> x_, xdot_;
  std::vector<Event> events_;
  BdfStatistics stats_;
  SolverSummary summary_;
  Excitation excitation_;
  BdfEvents mode_;
  std::vector<ConfigurationChange> configs_;  ///< located mode, ascending by step; the first at step 0
};

/// Runs the BDF. Throws InputError for invalid options, NumericalError if GSL fails or the step limit is hit.
BdfSolution simulate_bdf(std::shared_ptr<const Model> model, const Excitation& excitation, const InitialState& initial,
                         double t_begin_s, double t_end_s, const BdfOptions& options);

}  // namespace clunk
