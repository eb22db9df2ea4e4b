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

// The rigid-body motions a steady state leaves free, held in the equilibrium search by a gauge: the
// search minimises Phi(theta) + kappa/2 |W^T theta|^2 with W = J R, whose minimiser has W^T theta = 0 when
// the load is balanced on R (R^T (u + f) = 0): the gauge fixes where the rigid motion stands without a torque
// on the rest.
struct Gauge {
  Eigen::MatrixXd R;   ///< n x m basis of the rigid motions
  Eigen::MatrixXd Kg;  ///< kappa W W^T
  Eigen::MatrixXd P;   ///< I - R (R^T J R)^-1 R^T J: the J-orthogonal projector off the rigid motions
};

Gauge make_gauge(const Model& model, const Eigen::MatrixXd& R) {
  const Eigen::MatrixXd W = model.J().asDiagonal() * R;
  const double kdiag = model.linearised_stiffness().diagonal().maxCoeff();
  const double jmax = model.J().maxCoeff();
  const double kappa = (kdiag > 0.0 ? kdiag : 1.0) / (jmax * jmax);
  const int n = model.n_inertias();
  const Eigen::MatrixXd M = R.transpose() * W;
  Gauge g{R, kappa * W * W.transpose(), Eigen::MatrixXd::Identity(n, n) - R * M.ldlt().solve(W.transpose())};
  return g;
}

// The flat directions of K(config) + Kg: the rigid motions of the configuration off the gauged ones (the
// configuration's null space contains the gauged one, so their dimensions differ by a whole number).
Eigen::MatrixXd gauged_floating(const Model& model, const Configuration& config, const Gauge& gauge) {
  const Eigen::MatrixXd Rc = floating_groups(model, config, false);
  const Eigen::Index r = Rc.cols() - gauge.R.cols();
  if (r <= 0) return Eigen::MatrixXd(model.n_inertias(), 0);
  const Eigen::MatrixXd Q = gauge.P * Rc;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Q);
  return Eigen::MatrixXd(qr.householderQ()).leftCols(r);
}

// The minimiser of the potential under the torques u, with the rigid motions of `gauge` held (nullptr: a
// grounded model, the static equilibrium). `what` names the state in messages ("static", "steady").
InitialState equilibrium_search(const Model& model, const Eigen::VectorXd& u, const Gauge* gauge,
                                const std::string& source, const std::string& what) {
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
  if (!gauge) {
    Eigen::FullPivLU<Eigen::MatrixXd> lu(model.linearised_stiffness());
    lu.setThreshold(1e-12);
    if (lu.rank() < n) singular_linearised(model, source);
  }
  const auto stiffness = [&](const Configuration& c) {
    return gauge ? Eigen::MatrixXd(model.stiffness(c) + gauge->Kg) : model.stiffness(c);
  };
  const auto floating = [&](const Configuration& c) {
    return gauge ? gauged_floating(model, c, *gauge) : floating_groups(model, c, false);
  };
  std::size_t total_pieces = 0;
  for (int e = 0; e < model.n_elements(); ++e) total_pieces += model.pieces(e).size();
  const std::size_t max_steps = 100 + 4 * total_pieces;
  const auto gradient = [&](const Eigen::VectorXd& th, const Configuration& c) {
    return Eigen::VectorXd(stiffness(c) * th - model.offsets(c) - u);
  };
  double scale = u.cwiseAbs().sum();
  for (int e = 0; e < model.n_elements(); ++e)
    for (const Piece& p : model.pieces(e)) scale += std::abs(p.torque_N_m);
  scale = std::max(scale, 1e-300);
  // Start from the linearised solution (eq 9's theta_bar).
  const Eigen::MatrixXd Klin = gauge ? Eigen::MatrixXd(model.linearised_stiffness() + gauge->Kg) : model.linearised_stiffness();
  Eigen::VectorXd theta = Klin.fullPivLu().solve(u);
  for (std::size_t step = 0;; ++step) {
    if (step >= max_steps)
      throw NumericalError(what + " equilibrium: the piecewise-linear search did not settle in " + std::to_string(max_steps) + " steps");
    if (!theta.allFinite()) throw NumericalError(what + " equilibrium: the search left the finite numbers");
    const Configuration config = model.configuration_for(theta);
    const Eigen::MatrixXd K = stiffness(config);
    const Eigen::VectorXd g = gradient(theta, config);
    const Eigen::MatrixXd R = floating(config);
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
      const double slope = d.dot(gradient(theta + lo * d, ci)), curv = d.dot(stiffness(ci) * d);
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
                       "no " + what + " equilibrium: " + floating_group_text(model, config, d) +
                           " and a net torque drives them without bound; give initial.type = \"given\"");
    if (alpha == 0.0) break;
    theta += alpha * d;
    if (newton_point) break;
  }
  Configuration config = model.configuration_for(theta);
  const Eigen::MatrixXd R = floating(config);
  if (R.cols() > 0)
    throw InputError(source, "initial.type",
                     "the " + what + " state is not unique: " + floating_group_text(model, config, R.col(0)) +
                         " with no load to place them; give initial.type = \"given\"");
  // One solve in the configuration found, refined twice with the residual in extended precision (a soft
  // spring to ground behind stiff gear meshes makes K ill-conditioned, and a plain solve would lose
  // cond(K) eps in the soft direction), and a check that it is consistent.
  const Eigen::MatrixXd K = stiffness(config);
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
    throw NumericalError(what + " equilibrium: the residual torque " + number_text(r.cwiseAbs().maxCoeff()) + " N m is not at rounding level");
  return InitialState{theta, Eigen::VectorXd::Zero(n), config};
}


// Every nonlinear element in its stiffest piece and every friction element stuck: the configuration whose
// rigid motions are those of the linearised model (eq 9's K) with the stuck friction constraints.
Configuration stiffest_configuration(const Model& model) {
  Configuration c = model.all_contact();
  for (int e : model.nonlinear_elements()) {
    std::int8_t best = 0;
    double kmax = -1.0;
    for (int s = model.min_state(e); s <= model.max_state(e); ++s)
      if (model.piece(e, static_cast<std::int8_t>(s)).slope_N_m_per_rad > kmax) {
        kmax = model.piece(e, static_cast<std::int8_t>(s)).slope_N_m_per_rad;
        best = static_cast<std::int8_t>(s);
      }
    c.state[static_cast<std::size_t>(e)] = best;
  }
  return c;
}

// The constant torques of the elements without stiffness in any piece (each a constant-torque curve):
// the part of the offsets that acts along the rigid motions, independent of the configuration.
Eigen::VectorXd free_offsets(const Model& model) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.n_inertias());
  for (int e = 0; e < model.n_elements(); ++e) {
    bool stiff = false;
    for (const Piece& p : model.pieces(e)) stiff = stiff || p.slope_N_m_per_rad > 0.0;
    if (stiff || !model.spring_active(e, static_cast<std::int8_t>(model.min_state(e)))) continue;
    f -= model.twist_row(e).transpose() * model.pieces(e).front().offset_N_m();
  }
  return f;
}

// The rigid motions with the stuck friction elements as constraints (n x m, in the inertia angles).
// InputError if a damper without a spring beside it twists along one (its torque would grow with the speed).
Eigen::MatrixXd steady_rigid_motions(const Model& model, const Configuration& stiffest, const std::string& source) {
  const ConfigurationSystem sys = configuration_system(model, stiffest);
  const Eigen::MatrixXd R = sys.E.size() == 0 ? sys.R : Eigen::MatrixXd(sys.E * sys.R);
  if (sys.S.cols() < sys.R.cols())
    for (int e = 0; e < model.n_elements(); ++e)
      if ((model.twist_row(e) * R).cwiseAbs().maxCoeff() > 1e-12 && model.damper_active(e, stiffest.state[static_cast<std::size_t>(e)]) &&
          model.piece(e, stiffest.state[static_cast<std::size_t>(e)]).damping_N_m_s_per_rad > 0.0)
        throw InputError(source, "initial.type",
                         "no steady state: element '" + model.element(e).name +
                             "' damps a rigid-body motion that no spring holds, so its torque would change with the speed");
  return R;
}

// The torques of the friction elements that carry load across rigid motions of the springs alone (a
// friction element beside a spring carries none, as in the static state): Rs^T (b - sum g_f^T lambda_f) = 0.
// InputError if they are not determined, or one exceeds its friction torque (it must slip).
Eigen::VectorXd friction_torques(const Model& model, const Eigen::MatrixXd& Rs, const Eigen::VectorXd& b, const std::string& source) {
  const std::vector<int>& fr = model.friction_elements();
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(fr.size()));
  const Eigen::VectorXd rhs = Rs.transpose() * b;
  std::vector<Eigen::Index> carrying;
  Eigen::MatrixXd A(Rs.cols(), 0);
  for (std::size_t j = 0; j < fr.size(); ++j) {
    const Eigen::VectorXd col = Rs.transpose() * model.twist_row(fr[j]).transpose();
    if (!(col.cwiseAbs().maxCoeff() > 1e-12)) continue;
    A.conservativeResize(Eigen::NoChange, A.cols() + 1);
    A.col(A.cols() - 1) = col;
    carrying.push_back(static_cast<Eigen::Index>(j));
  }
  const double scale = std::max(b.cwiseAbs().maxCoeff(), 1e-300);
  if (A.cols() > 0) {
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    qr.setThreshold(1e-9);
    if (qr.rank() < A.cols()) {
      std::string names;
      for (Eigen::Index j : carrying) names += (names.empty() ? "'" : ", '") + model.element(fr[static_cast<std::size_t>(j)]).name + "'";
      throw InputError(source, "initial.type", "no unique steady state: the friction elements " + names +
                                                   " share a load that the steady state does not divide among them");
    }
    const Eigen::VectorXd x = qr.solve(rhs);
    for (Eigen::Index j = 0; j < x.size(); ++j) lambda(carrying[static_cast<std::size_t>(j)]) = x(j);
  }
  Eigen::VectorXd residual = rhs;
  for (std::size_t j = 0; j < fr.size(); ++j) residual -= Rs.transpose() * model.twist_row(fr[j]).transpose() * lambda(static_cast<Eigen::Index>(j));
  if (!(residual.cwiseAbs().maxCoeff() <= 1e-9 * scale))
    throw NumericalError("steady state: the friction torques do not balance the rigid motions (residual " +
                         number_text(residual.cwiseAbs().maxCoeff()) + " N m)");
  for (std::size_t j = 0; j < fr.size(); ++j) {
    const Element& el = model.element(fr[j]);
    const double l = lambda(static_cast<Eigen::Index>(j));
    if (std::abs(l) > el.friction_N_m * (1.0 + 1e-12))
      throw InputError(source, "initial.type",
                       "no steady state: friction element '" + el.name + "' must slip (it would carry " + number_text(l) +
                           " N m, more than its friction " + shortest_number_text(el.friction_N_m) + " N m)");
  }
  return lambda;
}

// The inertias tied to inertia i by any element (its component of the element graph).
std::vector<bool> element_component(const Model& model, int i) {
  std::vector<bool> in(static_cast<std::size_t>(model.n_inertias()), false);
  in[static_cast<std::size_t>(i)] = true;
  for (bool grew = true; grew;) {
    grew = false;
    for (int e = 0; e < model.n_elements(); ++e) {
      bool touches = false;
      for (const TwistTerm& t : model.terms(e)) touches = touches || in[static_cast<std::size_t>(t.inertia)];
      if (!touches) continue;
      for (const TwistTerm& t : model.terms(e))
        if (!in[static_cast<std::size_t>(t.inertia)]) in[static_cast<std::size_t>(t.inertia)] = grew = true;
    }
  }
  return in;
}

// The velocity of the rigid motion that turns speed.inertia at speed.speed_rad_s: InputError unless exactly
// one rigid motion moves that inertia's part of the model and it turns the inertia.
Eigen::VectorXd rigid_velocity(const Model& model, const Eigen::MatrixXd& R, const RigidSpeed& speed, const std::string& source) {
  const std::string name = model.inertias()[static_cast<std::size_t>(speed.inertia)].name;
  const std::vector<bool> part = element_component(model, speed.inertia);
  std::vector<Eigen::Index> cols;
  for (Eigen::Index c = 0; c < R.cols(); ++c)
    for (int i = 0; i < model.n_inertias(); ++i)
      if (part[static_cast<std::size_t>(i)] && R(i, c) != 0.0) {
        cols.push_back(c);
        break;
      }
  if (cols.empty())
    throw InputError(source, "initial.speed_inertia",
                     "'" + name + "' has no rigid-body motion (springs hold it to ground), so it cannot be given a speed");
  if (cols.size() > 1)
    throw InputError(source, "initial.speed_inertia",
                     "'" + name + "' is in a part of the model with " + std::to_string(cols.size()) +
                         " rigid-body motions, so one speed does not set its velocity");
  const Eigen::VectorXd v = R.col(cols[0]);
  if (!(std::abs(v(speed.inertia)) > 1e-12 * v.cwiseAbs().maxCoeff()))
    throw InputError(source, "initial.speed_inertia", "'" + name + "' does not turn in the rigid-body motion of its part of the model");
  return speed.speed_rad_s * (v / v(speed.inertia));  // the named inertia at exactly the speed
}
}  // namespace

InitialState static_equilibrium(const Model& model, const Eigen::VectorXd& u, const std::string& source) {
  return equilibrium_search(model, u, nullptr, source, "static");
}

InitialState static_initial_state(const Model& model, const Excitation& excitation, double t0, const std::string& source) {
  if (std::optional<InitialState> s = paper_rule(model, excitation, t0, source)) return *s;
  return static_equilibrium(model, excitation.torque(t0), source);
}

}  // namespace clunk

namespace clunk {

InitialState steady_state(const Model& model, const Eigen::VectorXd& u, const std::optional<RigidSpeed>& speed,
                          const std::string& source) {
  // theta(t) = theta_s + R q(t) with R the rigid motions (K R = 0, stuck friction rows G R = 0) and q_dd = a
  // constant: J R a + K theta_s = u + f + G^T-terms. Projected on R (R^T K = 0, G R = 0):
  // a = (R^T J R)^-1 R^T (u + f), the rigid acceleration. The rest is a static problem under the inertial
  // (d'Alembert) load u - J R a, balanced on R; the friction elements that join parts of the springs' own
  // rigid motions Rs carry what balances it on Rs, and the equilibrium search solves the rest with the
  // motions Rs held by a gauge.
  const int n = model.n_inertias();
  const Configuration stiffest = stiffest_configuration(model);
  const Eigen::MatrixXd R = steady_rigid_motions(model, stiffest, source);
  const Eigen::VectorXd f = free_offsets(model);
  const Eigen::MatrixXd JR = model.J().asDiagonal() * R;
  const Eigen::VectorXd a = (R.transpose() * JR).ldlt().solve(R.transpose() * (u + f));
  const Eigen::VectorXd alpha = R * a;
  const Eigen::VectorXd u_eff = u - model.J().cwiseProduct(alpha);
  const Eigen::MatrixXd Rs = floating_groups(model, stiffest, false);
  const Eigen::VectorXd lambda = friction_torques(model, Rs, u_eff + f, source);
  Eigen::VectorXd u_springs = u_eff;
  for (std::size_t j = 0; j < model.friction_elements().size(); ++j)
    u_springs -= model.twist_row(model.friction_elements()[j]).transpose() * lambda(static_cast<Eigen::Index>(j));
  const Gauge gauge = make_gauge(model, Rs);
  InitialState s = equilibrium_search(model, u_springs, &gauge, source, "steady");
  s.omega_rad_s = speed ? rigid_velocity(model, R, *speed, source) : Eigen::VectorXd::Zero(n);
  s.alpha_rad_s2 = alpha;
  return s;
}

InitialState steady_initial_state(const Model& model, const Excitation& excitation, double t0,
                                  const std::optional<RigidSpeed>& speed, const std::string& source) {
  Eigen::FullPivLU<Eigen::MatrixXd> lu(model.linearised_stiffness());
  lu.setThreshold(1e-12);
  if (lu.rank() == model.n_inertias()) {  // grounded: the steady state is the static one
    if (speed && speed->speed_rad_s != 0.0)
      rigid_velocity(model, Eigen::MatrixXd(model.n_inertias(), 0), *speed, source);  // throws: no rigid motion
    InitialState s = static_initial_state(model, excitation, t0, source);
    s.alpha_rad_s2 = Eigen::VectorXd::Zero(model.n_inertias());
    return s;
  }
  return steady_state(model, excitation.torque(t0), speed, source);
}

}  // namespace clunk
