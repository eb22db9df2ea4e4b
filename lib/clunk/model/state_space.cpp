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

ConfigurationSystem configuration_system(const Model& model, const Configuration& config) {
  ConfigurationSystem sys;
  sys.where = model.describe(config);
  const std::vector<int> stuck = model.stuck_elements(config);
  if (stuck.empty()) {
    sys.J = model.J();
    sys.K = model.stiffness(config);
    sys.C = model.damping(config);
    sys.R = floating_groups(model, config, false);
    sys.S = floating_groups(model, config, true);
    return sys;
  }
  // Stuck friction elements. Each is a constraint g . theta = psi_s on one or two inertias, and they form
  // a forest (Model checks it), so a weighted union-find expresses every inertia as theta_i = f_i q_r(i) +
  // const over the reduced coordinates q (one per tree without ground): theta = E q + V a_c. E has one entry
  // per row, so the reduced inertia E^T J E is diagonal: the stuck groups merge (J_a n^2 + J_b for a ratio).
  const int n = model.n_inertias();
  std::vector<int> parent(static_cast<std::size_t>(n + 1));
  std::vector<double> factor(static_cast<std::size_t>(n + 1), 1.0);
  for (int i = 0; i <= n; ++i) parent[static_cast<std::size_t>(i)] = i;
  const auto find = [&](int i) {
    double f = 1.0;
    while (parent[static_cast<std::size_t>(i)] != i) {
      f *= factor[static_cast<std::size_t>(i)];
      i = parent[static_cast<std::size_t>(i)];
    }
    return std::make_pair(i, i == n ? 0.0 : f);
  };
  for (int e : stuck) {
    const std::vector<TwistTerm>& t = model.terms(e);
    auto [ra, fa] = find(t[0].inertia);
    double ga = t[0].gain;
    auto [rb, fb] = t.size() > 1 ? find(t[1].inertia) : std::make_pair(n, 0.0);
    double gb = t.size() > 1 ? t[1].gain : 0.0;
    if (ra == n) {  // keep the grounded side as the parent
      std::swap(ra, rb);
      std::swap(fa, fb);
      std::swap(ga, gb);
    }
    // g_a f_a q_ra + g_b f_b q_rb = const: q_ra = -(g_b f_b)/(g_a f_a) q_rb + const (0 q_rb for ground).
    parent[static_cast<std::size_t>(ra)] = rb;
    factor[static_cast<std::size_t>(ra)] = rb == n ? 0.0 : -(gb * fb) / (ga * fa);
  }
  std::vector<int> column(static_cast<std::size_t>(n), -1);
  std::vector<double> gain(static_cast<std::size_t>(n), 0.0);
  std::vector<int> roots;
  for (int i = 0; i < n; ++i) {
    const auto [r, f] = find(i);
    if (r == n) continue;
    auto it = std::find(roots.begin(), roots.end(), r);
    if (it == roots.end()) it = roots.insert(roots.end(), r);
    column[static_cast<std::size_t>(i)] = static_cast<int>(it - roots.begin());
    gain[static_cast<std::size_t>(i)] = f;
  }
  const int nr = static_cast<int>(roots.size());
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, nr);
  Eigen::VectorXd Jr = Eigen::VectorXd::Zero(nr);
  for (int i = 0; i < n; ++i) {
    const int c = column[static_cast<std::size_t>(i)];
    if (c < 0) continue;
    E(i, c) = gain[static_cast<std::size_t>(i)];
    Jr(c) += model.J()(i) * E(i, c) * E(i, c);
  }
  // Every other element's twist row in q, g E; a term whose gains cancel (an element across a stuck group:
  // the spring beside the stuck friction) is a structural zero, dropped rather than left at rounding level.
  Eigen::MatrixXd Kr = Eigen::MatrixXd::Zero(nr, nr), Cr = Eigen::MatrixXd::Zero(nr, nr);
  std::vector<std::vector<TwistTerm>> springs, tying;
  bool plain = true;
  for (int e = 0; e < model.n_elements(); ++e) {
    if (std::find(stuck.begin(), stuck.end(), e) != stuck.end()) continue;
    std::vector<TwistTerm> row;
    std::vector<double> size;
    for (const TwistTerm& t : model.terms(e)) {
      const int c = column[static_cast<std::size_t>(t.inertia)];
      if (c < 0) continue;
      const double g = t.gain * gain[static_cast<std::size_t>(t.inertia)];
      auto it = std::find_if(row.begin(), row.end(), [&](const TwistTerm& x) { return x.inertia == c; });
      if (it == row.end()) {
        row.push_back({c, g});
        size.push_back(std::abs(g));
      } else {
        it->gain += g;
        size[static_cast<std::size_t>(it - row.begin())] += std::abs(g);
      }
    }
    std::vector<TwistTerm> kept;
    for (std::size_t j = 0; j < row.size(); ++j)
      if (std::abs(row[j].gain) > 1e-12 * size[j]) kept.push_back(row[j]);
    if (kept.empty()) continue;
    const bool unit = kept[0].gain == 1.0 && (kept.size() == 1 || (kept.size() == 2 && kept[1].gain == -1.0));
    const std::int8_t s = config.state[static_cast<std::size_t>(e)];
    const double k = model.spring_active(e, s) ? model.piece(e, s).slope_N_m_per_rad : 0.0;
    const double c = model.damper_active(e, s) ? model.piece(e, s).damping_N_m_s_per_rad : 0.0;
    for (const TwistTerm& a : kept)
      for (const TwistTerm& b : kept) {
        Kr(a.inertia, b.inertia) += k * a.gain * b.gain;
        Cr(a.inertia, b.inertia) += c * a.gain * b.gain;
      }
    if (k > 0.0 || c > 0.0) plain = plain && unit;
    if (k > 0.0) springs.push_back(kept);
    if (k > 0.0 || c > 0.0) tying.push_back(kept);
  }
  sys.E = std::move(E);
  sys.J = std::move(Jr);
  sys.K = std::move(Kr);
  sys.C = std::move(Cr);
  sys.R = null_space_of_rows(nr, springs, plain, sys.where);
  sys.S = null_space_of_rows(nr, tying, plain, sys.where);
  return sys;
}

double velocity_scale(const Model& model) {
  const Eigen::MatrixXd K = model.linearised_stiffness();
  double w2 = 0.0;
  for (int i = 0; i < model.n_inertias(); ++i) w2 = std::max(w2, K(i, i) / model.J()(i));
  return w2 > 0.0 ? std::sqrt(w2) : 1.0;
}

}  // namespace clunk
