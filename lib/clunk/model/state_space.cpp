#include "clunk/model/state_space.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "clunk/errors.hpp"

namespace clunk {

Eigen::MatrixXd state_matrix(const Model& model, const Configuration& config, double w0) {
  return state_matrix(model.J(), model.stiffness(config), model.damping(config), w0);
}

Eigen::MatrixXd state_matrix(const Eigen::VectorXd& J, const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, double w0) {
  const auto n = J.size();
  const Eigen::VectorXd Jinv = J.cwiseInverse();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n) = w0 * Eigen::MatrixXd::Identity(n, n);
  A.bottomLeftCorner(n, n) = -(Jinv.asDiagonal() * K) / w0;
  A.bottomRightCorner(n, n) = -(Jinv.asDiagonal() * C);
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
  // The rows g of the elements that tie what they twist: an engaged spring (slope > 0), and with_dampers an
  // active damper. The null space of K (of K and C) is the null space of these rows.
  std::vector<std::vector<TwistTerm>> rows;
  for (int e = 0; e < model.n_elements(); ++e) {
    const std::int8_t s = config.state[static_cast<std::size_t>(e)];
    const bool spring = model.spring_active(e, s) && model.piece(e, s).slope_N_m_per_rad > 0.0;
    const bool damper = model.damper_active(e, s) && model.piece(e, s).damping_N_m_s_per_rad > 0.0;
    if (spring || (with_dampers && damper)) rows.push_back(model.terms(e));
  }
  return null_space_of_rows(model.n_inertias(), rows, model.plain(), model.describe(config));
}

Eigen::MatrixXd null_space_of_rows(int n, const std::vector<std::vector<TwistTerm>>& rows, bool plain,
                                   const std::string& where) {
  if (plain) {
    // Every row is theta_a - theta_b or theta_a: the null space is spanned by the indicator vectors of the
    // graph components without ground, known combinatorially (the paper's models).
    Components comp(n);
    for (const std::vector<TwistTerm>& r : rows) comp.join(r[0].inertia, r.size() > 1 ? r[1].inertia : n);
    return groups_of(n, comp);
  }
  // Geared or general twists: the components of the element graph (the inertias each row touches), and in
  // each the null space of its own small block of rows, from its SVD. The gains are the scene's numbers, so
  // a singular value below 1e-9 of the largest is a structural zero (a gear loop whose ratios multiply to
  // one, a differential's free spin), not rounding; the null vectors are checked against every row.
  Components comp(n);
  for (const std::vector<TwistTerm>& t : rows)
    for (std::size_t j = 1; j < t.size(); ++j) comp.join(t[0].inertia, t[j].inertia);
  std::vector<int> roots;
  for (int i = 0; i < n; ++i)
    if (std::find(roots.begin(), roots.end(), comp.find(i)) == roots.end()) roots.push_back(comp.find(i));
  std::vector<Eigen::VectorXd> cols;
  for (int root : roots) {
    std::vector<int> members;
    for (int i = 0; i < n; ++i)
      if (comp.find(i) == root) members.push_back(i);
    std::vector<const std::vector<TwistTerm>*> block;
    for (const std::vector<TwistTerm>& t : rows)
      if (comp.find(t[0].inertia) == root) block.push_back(&t);
    const auto nm = static_cast<Eigen::Index>(members.size());
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(std::max<Eigen::Index>(1, static_cast<Eigen::Index>(block.size())), nm);
    for (std::size_t r = 0; r < block.size(); ++r)
      for (const TwistTerm& t : *block[r]) {
        const auto c = std::find(members.begin(), members.end(), t.inertia) - members.begin();
        G(static_cast<Eigen::Index>(r), c) = t.gain;
      }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(G, Eigen::ComputeFullV);
    const Eigen::VectorXd& sv = svd.singularValues();
    const double smax = sv.size() > 0 ? sv(0) : 0.0;
    Eigen::Index rank = 0;
    for (Eigen::Index k = 0; k < sv.size(); ++k)
      if (sv(k) > 1e-9 * smax) ++rank;
    for (Eigen::Index k = rank; k < nm; ++k) {
      const Eigen::VectorXd v = svd.matrixV().col(k);
      if (!((G * v).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, G.cwiseAbs().maxCoeff())))
        throw NumericalError("rigid mode of a geared group does not satisfy its twist constraints in configuration " + where);
      Eigen::VectorXd full = Eigen::VectorXd::Zero(n);
      for (Eigen::Index c = 0; c < nm; ++c) full(members[static_cast<std::size_t>(c)]) = v(c);
      cols.push_back(full);
    }
  }
  Eigen::MatrixXd R(n, static_cast<Eigen::Index>(cols.size()));
  for (std::size_t j = 0; j < cols.size(); ++j) R.col(static_cast<Eigen::Index>(j)) = cols[j];
  return R;
}

double velocity_scale(const Model& model) {
  const Eigen::MatrixXd K = model.linearised_stiffness();
  double w2 = 0.0;
  for (int i = 0; i < model.n_inertias(); ++i) w2 = std::max(w2, K(i, i) / model.J()(i));
  return w2 > 0.0 ? std::sqrt(w2) : 1.0;
}

}  // namespace clunk
