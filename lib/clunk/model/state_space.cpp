#include "clunk/model/state_space.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace clunk {

Eigen::MatrixXd state_matrix(const Model& model, const Configuration& config, double w0) {
  const int n = model.n_inertias();
  const Eigen::VectorXd Jinv = model.J().cwiseInverse();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n) = w0 * Eigen::MatrixXd::Identity(n, n);
  A.bottomLeftCorner(n, n) = -(Jinv.asDiagonal() * model.stiffness(config)) / w0;
  A.bottomRightCorner(n, n) = -(Jinv.asDiagonal() * model.damping(config));
  return A;
}

namespace {

// Union-find over inertias 0..n-1 plus ground (index n).
struct Components {
  explicit Components(int n) : parent(static_cast<std::size_t>(n + 1)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  }
  void join(int i, int j) { parent[static_cast<std::size_t>(find(i))] = find(j); }
  std::vector<int> parent;
};

// Indicator vectors (unit norm) of the components that do not contain ground.
Eigen::MatrixXd groups_of(int n, Components& comp) {
  const int g = comp.find(n);
  std::vector<int> roots;
  for (int i = 0; i < n; ++i) {
    const int r = comp.find(i);
    if (r != g && std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
  }
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(roots.size()));
  for (int i = 0; i < n; ++i)
    for (std::size_t j = 0; j < roots.size(); ++j)
      if (comp.find(i) == roots[j]) R(i, static_cast<Eigen::Index>(j)) = 1.0;
  for (Eigen::Index j = 0; j < R.cols(); ++j) R.col(j).normalize();
  return R;
}

}  // namespace

Eigen::MatrixXd floating_groups(const Model& model, const Configuration& config, bool with_dampers) {
  const int n = model.n_inertias();
  Components comp(n);
  for (int e = 0; e < model.n_elements(); ++e) {
    const Element& el = model.element(e);
    const std::int8_t s = config.state[static_cast<std::size_t>(e)];
    const bool spring = el.k_N_m_per_rad > 0.0 && (!el.has_clearance() || s != 0);
    const bool damper = el.c_N_m_s_per_rad > 0.0 && (!el.has_clearance() || el.damper_in_gap || s != 0);
    if (spring || (with_dampers && damper)) comp.join(el.a, el.b == kGround ? n : el.b);
  }
  return groups_of(n, comp);
}

double velocity_scale(const Model& model) {
  const Eigen::MatrixXd K = model.linearised_stiffness();
  double w2 = 0.0;
  for (int i = 0; i < model.n_inertias(); ++i) w2 = std::max(w2, K(i, i) / model.J()(i));
  return w2 > 0.0 ? std::sqrt(w2) : 1.0;
}

}  // namespace clunk
