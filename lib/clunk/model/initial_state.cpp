#include "clunk/model/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "clunk/errors.hpp"
#include "clunk/model/state_space.hpp"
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

// The singular linearised stiffness, told as the reason: an inertia without a spring path to ground, or
// stiffnesses too far apart for working precision.
[[noreturn]] void singular_linearised(const Model& model, const std::string& source) {
  const int free = ungrounded_inertia(model);
  if (free >= 0)
    throw InputError(source, "initial.type",
                     "static twist needs a grounded model: inertia '" + model.inertias()[static_cast<std::size_t>(free)].name +
                         "' has no path of springs (k > 0) to ground, so the linearised stiffness is singular");
  double kmin = 0.0, kmax = 0.0;
  for (int e = 0; e < model.n_elements(); ++e)
    for (const Piece& p : model.pieces(e))
      if (p.slope_N_m_per_rad > 0.0) {
        kmin = kmin == 0.0 ? p.slope_N_m_per_rad : std::min(kmin, p.slope_N_m_per_rad);
        kmax = std::max(kmax, p.slope_N_m_per_rad);
      }
  throw InputError(source, "initial.type",
                   "static twist: the linearised stiffness is singular to working precision although the model is "
                   "grounded; the stiffnesses (" + shortest_number_text(kmin) + " to " + shortest_number_text(kmax) +
                       " N m/rad) span too many orders of magnitude");
}

// Whether element e is a clearance, or a curve of the clearance's shape: three pieces, a torque-free one
// about psi = 0 between -b and +b, and the same slope on both sides with zero torque at +-b.
bool clearance_shaped(const Model& m, int e) {
  const std::vector<Piece>& p = m.pieces(e);
  const std::vector<double>& b = m.breakpoints(e);
  return p.size() == 3 && b[0] == -b[1] && b[1] > 0.0 && p[1].slope_N_m_per_rad == 0.0 && p[1].torque_N_m == 0.0 &&
         p[0].slope_N_m_per_rad == p[2].slope_N_m_per_rad && p[0].anchor_rad == b[0] && p[2].anchor_rad == b[1] &&
         p[0].torque_N_m == 0.0 && p[2].torque_N_m == 0.0;
}

// Eq 9-10 (the paper's rule) for a plain model whose nonlinear elements are clearances (or curves of their
// shape), each a bridge that separates the model from ground where it is loaded; nullopt when the rule
// does not apply.
std::optional<InitialState> paper_rule(const Model& model, const Excitation& excitation, double t0,
                                       const std::string& source) {
  if (!model.plain()) return std::nullopt;
  for (int e : model.nonlinear_elements())
    if (!clearance_shaped(model, e)) return std::nullopt;
  const int n = model.n_inertias();
  const Eigen::MatrixXd K = model.linearised_stiffness();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  lu.setThreshold(1e-12);
  if (lu.rank() < n) {
    singular_linearised(model, source);
  }
  const Eigen::VectorXd T0 = excitation.torque(t0);
  Eigen::VectorXd theta = lu.solve(T0);
  if (!theta.allFinite()) throw NumericalError("static twist (eq 9) is not finite");

  Configuration config = model.all_contact();
  const Eigen::VectorXd theta_bar = theta;
  for (int e : model.nonlinear_elements()) {
    const Element& el = model.element(e);
    const double psi_bar = model.twist(e, theta_bar);
    const int s = psi_bar > 0.0 ? 1 : psi_bar < 0.0 ? -1 : 0;
    config.state[static_cast<std::size_t>(e)] = static_cast<std::int8_t>(s);
    if (s == 0) continue;
    bool ground_a = false, ground_b = true;
    std::vector<bool> side = component_without(model, el.a, e, ground_a);
    double shift = model.breakpoints(e)[s > 0 ? 1 : 0];  // +-delta/2
    if (ground_a) {
      if (el.b != kGround) side = component_without(model, el.b, e, ground_b);
      if (ground_b) return std::nullopt;  // not separating the model from ground: the general procedure
      shift = -shift;
    } else if (el.b != kGround && side[static_cast<std::size_t>(el.b)]) {
      return std::nullopt;  // not a bridge
    }
    for (int i = 0; i < n; ++i)
      if (side[static_cast<std::size_t>(i)]) theta(i) += shift;
  }
  return InitialState{theta, Eigen::VectorXd::Zero(n), config};
}

// Names of the inertias a null vector moves, and of the nonlinear elements in a piece that carries no
// stiffness between them: the message for a static state that is not unique.
std::string floating_group_text(const Model& model, const Configuration& config, const Eigen::VectorXd& v) {
  std::string inertias, elements;
  const double vmax = v.cwiseAbs().maxCoeff();
  for (int i = 0; i < model.n_inertias(); ++i)
    if (std::abs(v(i)) > 1e-9 * vmax) inertias += (inertias.empty() ? "" : ", ") + model.inertias()[static_cast<std::size_t>(i)].name;
  for (int e : model.nonlinear_elements()) {
    const std::int8_t s = config.state[static_cast<std::size_t>(e)];
    if (model.piece(e, s).slope_N_m_per_rad == 0.0 && std::abs(model.twist_row(e).dot(v)) > 1e-9 * vmax)
      elements += (elements.empty() ? "" : ", ") + model.element(e).name + " (state " + std::to_string(s) + ")";
  }
  return "inertias {" + inertias + "}" + (elements.empty() ? "" : " float in the free piece of " + elements);
}

}  // namespace

InitialState static_equilibrium(const Model& model, const Eigen::VectorXd& u, const std::string& source) {
  // The static state minimises the potential Phi(theta) = sum_e V_e(psi_e) - u^T theta, convex and piecewise
  // quadratic (every spring torque is piecewise linear and non-decreasing). Newton's method with an exact
  // line search on it: in the configuration sigma at theta the gradient is K(sigma) theta - f(sigma) - u;
  // the step d solves K(sigma) d = -gradient (along a flat direction of a singular K(sigma), the projected
  // descent); along theta + alpha d, Phi is piecewise quadratic in alpha with its kinks where a twist meets
  // a breakpoint, so its minimiser is found exactly by walking the kinks in order. A step that reaches its
  // Newton point inside one configuration ends the search (a convex quadratic's minimiser is the global
  // one); every other step crosses a kink with a strict decrease of Phi, so no configuration repeats and the
  // search is finite; it is capped all the same (NumericalError past 4 times the total number of pieces +
  // 100 steps). A final solve in the configuration found gives theta to rounding.
  const int n = model.n_inertias();
  {
    Eigen::FullPivLU<Eigen::MatrixXd> lu(model.linearised_stiffness());
    lu.setThreshold(1e-12);
    if (lu.rank() < n) singular_linearised(model, source);
  }
  std::size_t total_pieces = 0;
  for (int e = 0; e < model.n_elements(); ++e) total_pieces += model.pieces(e).size();
  const std::size_t max_steps = 100 + 4 * total_pieces;
  const auto gradient = [&](const Eigen::VectorXd& th, const Configuration& c) {
    return Eigen::VectorXd(model.stiffness(c) * th - model.offsets(c) - u);
  };
  double scale = u.cwiseAbs().sum();
  for (int e = 0; e < model.n_elements(); ++e)
    for (const Piece& p : model.pieces(e)) scale += std::abs(p.torque_N_m);
  scale = std::max(scale, 1e-300);
  // Start from the linearised solution (eq 9's theta_bar).
  Eigen::VectorXd theta = model.linearised_stiffness().fullPivLu().solve(u);
  for (std::size_t step = 0;; ++step) {
    if (step >= max_steps)
      throw NumericalError("static equilibrium: the piecewise-linear search did not settle in " + std::to_string(max_steps) + " steps");
    if (!theta.allFinite()) throw NumericalError("static equilibrium: the search left the finite numbers");
    const Configuration config = model.configuration_for(theta);
    const Eigen::MatrixXd K = model.stiffness(config);
    const Eigen::VectorXd g = gradient(theta, config);
    const Eigen::MatrixXd R = floating_groups(model, config, false);
    Eigen::VectorXd d;
    bool newton = true;
    if (R.cols() > 0 && (R.transpose() * g).cwiseAbs().maxCoeff() > 1e-12 * scale) {
      d = -R * (R.transpose() * g);  // Phi is linear along the flat directions: descend along them
      newton = false;
    } else {
      d = (K + R * R.transpose() * K.diagonal().maxCoeff()).fullPivLu().solve(-g);
    }
    const double dnorm = d.cwiseAbs().maxCoeff();
    if (!(dnorm > 0.0) || (newton && dnorm <= 4.0 * std::numeric_limits<double>::epsilon() * theta.cwiseAbs().maxCoeff())) break;
    // Kinks of Phi along theta + alpha d.
    std::vector<double> kinks;
    for (int e : model.nonlinear_elements()) {
      const double psi = model.twist(e, theta), dpsi = model.twist(e, d);
      if (dpsi == 0.0) continue;
      for (double b : model.breakpoints(e)) {
        const double a = (b - psi) / dpsi;
        if (a > 0.0 && std::isfinite(a)) kinks.push_back(a);
      }
    }
    std::sort(kinks.begin(), kinks.end());
    kinks.push_back(std::numeric_limits<double>::infinity());
    double lo = 0.0, alpha = -1.0;
    bool newton_point = false;
    for (double hi : kinks) {
      // On (lo, hi) the configuration is fixed: Phi'(alpha) = d^T g_I(lo) + (alpha - lo) d^T K_I d.
      const double mid = std::isfinite(hi) ? 0.5 * (lo + hi) : lo + 1.0 + 2.0 * lo;
      const Configuration ci = model.configuration_for(theta + mid * d);
      const double slope = d.dot(gradient(theta + lo * d, ci)), curv = d.dot(model.stiffness(ci) * d);
      if (slope >= 0.0) {
        alpha = lo;
        break;
      }
      if (curv > 0.0 && lo - slope / curv <= hi) {
        alpha = lo - slope / curv;
        newton_point = newton && ci == config;
        break;
      }
      lo = hi;
    }
    if (alpha < 0.0)
      throw InputError(source, "initial.type",
                       "no static equilibrium: " + floating_group_text(model, config, d) +
                           " and a net torque drives them without bound; give initial.type = \"given\"");
    if (alpha == 0.0) break;
    theta += alpha * d;
    if (newton_point) break;
  }
  Configuration config = model.configuration_for(theta);
  const Eigen::MatrixXd R = floating_groups(model, config, false);
  if (R.cols() > 0)
    throw InputError(source, "initial.type",
                     "the static state is not unique: " + floating_group_text(model, config, R.col(0)) +
                         " with no load to place them; give initial.type = \"given\"");
  // One solve in the configuration found, refined twice with the residual in extended precision (a soft
  // spring to ground behind stiff gear meshes makes K ill-conditioned, and a plain solve would lose
  // cond(K) eps in the soft direction), and a check that it is consistent.
  const Eigen::MatrixXd K = model.stiffness(config);
  const Eigen::VectorXd rhs = u + model.offsets(config);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  Eigen::VectorXd exact = lu.solve(rhs);
  for (int it = 0; it < 2; ++it) {
    Eigen::VectorXd res(n);
    for (int i = 0; i < n; ++i) {
      long double acc = rhs(i);
      for (int j = 0; j < n; ++j) acc -= static_cast<long double>(K(i, j)) * static_cast<long double>(exact(j));
      res(i) = static_cast<double>(acc);
    }
    exact += lu.solve(res);
  }
  if (exact.allFinite() && model.configuration_for(exact) == config) theta = exact;
  const Eigen::VectorXd r = gradient(theta, config);
  if (!(r.cwiseAbs().maxCoeff() <= 1e-9 * scale))
    throw NumericalError("static equilibrium: the residual torque " + number_text(r.cwiseAbs().maxCoeff()) + " N m is not at rounding level");
  return InitialState{theta, Eigen::VectorXd::Zero(n), config};
}

InitialState static_initial_state(const Model& model, const Excitation& excitation, double t0, const std::string& source) {
  if (std::optional<InitialState> s = paper_rule(model, excitation, t0, source)) return *s;
  return static_equilibrium(model, excitation.torque(t0), source);
}

}  // namespace clunk
