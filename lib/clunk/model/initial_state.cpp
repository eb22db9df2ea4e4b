#include "clunk/model/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "clunk/errors.hpp"
#include "clunk/util/number_text.hpp"

namespace clunk {
namespace {

// Inertias reachable from `start` through elements other than `skip`; sets `grounded` if ground is reached.
std::vector<bool> component_without(const Model& m, int start, int skip, bool& grounded) {
  std::vector<bool> seen(static_cast<std::size_t>(m.n_inertias()), false);
  std::vector<int> stack{start};
  seen[static_cast<std::size_t>(start)] = true;
  grounded = false;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int e = 0; e < m.n_elements(); ++e) {
      if (e == skip) continue;
      const Element& el = m.element(e);
      int other;
      if (el.a == i) other = el.b;
      else if (el.b == i) other = el.a;
      else continue;
      if (other == kGround) { grounded = true; continue; }
      if (!seen[static_cast<std::size_t>(other)]) {
        seen[static_cast<std::size_t>(other)] = true;
        stack.push_back(other);
      }
    }
  }
  return seen;
}

// The first inertia with no path of springs (k > 0) to ground, or -1 if every inertia has one.
int ungrounded_inertia(const Model& m) {
  std::vector<bool> reached(static_cast<std::size_t>(m.n_inertias()), false);
  bool grew = true;
  while (grew) {
    grew = false;
    for (int e = 0; e < m.n_elements(); ++e) {
      const Element& el = m.element(e);
      if (!(el.k_N_m_per_rad > 0.0)) continue;
      const bool a = reached[static_cast<std::size_t>(el.a)];
      const bool b = el.b == kGround || reached[static_cast<std::size_t>(el.b)];
      if (a == b) continue;
      reached[static_cast<std::size_t>(a ? el.b : el.a)] = true;
      grew = true;
    }
  }
  for (int i = 0; i < m.n_inertias(); ++i)
    if (!reached[static_cast<std::size_t>(i)]) return i;
  return -1;
}

}  // namespace

InitialState static_initial_state(const Model& model, const Excitation& excitation, double t0,
                                  const std::string& source) {
  const int n = model.n_inertias();
  const Eigen::MatrixXd K = model.linearised_stiffness();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  lu.setThreshold(1e-12);
  if (lu.rank() < n) {
    const int free = ungrounded_inertia(model);
    if (free >= 0)
      throw InputError(source, "initial.type",
                       "static twist needs a grounded model: inertia '" + model.inertias()[static_cast<std::size_t>(free)].name +
                           "' has no path of springs (k > 0) to ground, so the linearised stiffness is singular");
    double kmin = 0.0, kmax = 0.0;
    for (const Element& el : model.elements())
      if (el.k_N_m_per_rad > 0.0) {
        kmin = kmin == 0.0 ? el.k_N_m_per_rad : std::min(kmin, el.k_N_m_per_rad);
        kmax = std::max(kmax, el.k_N_m_per_rad);
      }
    throw InputError(source, "initial.type",
                     "static twist: the linearised stiffness is singular to working precision although the model is "
                     "grounded; the stiffnesses (" + shortest_number_text(kmin) + " to " + shortest_number_text(kmax) +
                         " N m/rad) span too many orders of magnitude");
  }
  const Eigen::VectorXd T0 = excitation.torque(t0);
  Eigen::VectorXd theta = lu.solve(T0);
  if (!theta.allFinite()) throw NumericalError("static twist (eq 9) is not finite");

  Configuration config = model.all_contact();
  const Eigen::VectorXd theta_bar = theta;
  for (int e : model.clearance_elements()) {
    const Element& el = model.element(e);
    const double psi_bar = model.twist(e, theta_bar);
    const int s = psi_bar > 0.0 ? 1 : psi_bar < 0.0 ? -1 : 0;
    config.state[static_cast<std::size_t>(e)] = static_cast<std::int8_t>(s);
    if (s == 0) continue;
    bool ground_a = false, ground_b = true;
    std::vector<bool> side = component_without(model, el.a, e, ground_a);
    double shift = 0.5 * s * el.clearance_rad;
    if (ground_a) {
      if (el.b != kGround) side = component_without(model, el.b, e, ground_b);
      if (ground_b)
        throw InputError(source, "initial.type",
                         "static twist needs clearance element '" + el.name + "' to separate the model from ground");
      shift = -shift;
    } else if (el.b != kGround && side[static_cast<std::size_t>(el.b)]) {
      throw InputError(source, "initial.type",
                       "static twist needs clearance element '" + el.name + "' to be a bridge of the element graph");
    }
    for (int i = 0; i < n; ++i)
      if (side[static_cast<std::size_t>(i)]) theta(i) += shift;
  }
  return InitialState{theta, Eigen::VectorXd::Zero(n), config};
}

}  // namespace clunk
