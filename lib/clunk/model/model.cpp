#include "clunk/util/number_text.hpp"
#include "clunk/model/model.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "clunk/errors.hpp"

namespace clunk {
namespace {

void require_finite_nonneg(const std::string& source, const std::string& field, double v) {
  if (!std::isfinite(v) || v < 0.0)
    throw InputError(source, field, "must be finite and >= 0, got " + number_text(v));
}

}  // namespace

Model::Model(std::vector<Inertia> inertias, std::vector<Element> elements, const std::string& source)
    : inertias_(std::move(inertias)), elements_(std::move(elements)) {
  if (inertias_.empty()) throw InputError(source, "inertia", "at least one inertia is required");
  std::set<std::string> names;
  J_.resize(n_inertias());
  for (int i = 0; i < n_inertias(); ++i) {
    const Inertia& in = inertias_[static_cast<std::size_t>(i)];
    // A name error names the table by its position (as the scene file has it), a value error by its name.
    const std::string at = "inertia[" + std::to_string(i + 1) + "].name";
    const std::string field = "inertia." + in.name;
    if (in.name.empty()) throw InputError(source, at, "must not be empty");
    if (in.name == "ground") throw InputError(source, at, "'ground' is reserved");
    if (!names.insert(in.name).second) throw InputError(source, at, "duplicate name '" + in.name + "'");
    if (!std::isfinite(in.J_kg_m2) || in.J_kg_m2 <= 0.0)
      throw InputError(source, field + ".J", "must be finite and > 0, got " + number_text(in.J_kg_m2));
    J_(i) = in.J_kg_m2;
  }
  std::set<std::string> enames;
  for (int e = 0; e < n_elements(); ++e) {
    const Element& el = elements_[static_cast<std::size_t>(e)];
    const std::string at = "element[" + std::to_string(e + 1) + "].name";
    const std::string field = "element." + el.name;
    if (el.name.empty()) throw InputError(source, at, "must not be empty");
    if (!enames.insert(el.name).second) throw InputError(source, at, "duplicate name '" + el.name + "'");
    if (el.a < 0 || el.a >= n_inertias()) throw InputError(source, field + ".from", "names no inertia of the model");
    if (el.b != kGround && (el.b < 0 || el.b >= n_inertias()))
      throw InputError(source, field + ".to", "names no inertia of the model");
    if (el.a == el.b) throw InputError(source, field + ".to", "an element must join two different inertias");
    require_finite_nonneg(source, field + ".k", el.k_N_m_per_rad);
    require_finite_nonneg(source, field + ".c", el.c_N_m_s_per_rad);
    require_finite_nonneg(source, field + ".clearance", el.clearance_rad);
    if (el.has_clearance()) clearance_elements_.push_back(e);
  }
  if (clearance_elements_.size() > 40)
    throw InputError(source, "element", "at most 40 clearance elements are supported");
}

std::optional<int> Model::find_inertia(const std::string& name) const {
  for (int i = 0; i < n_inertias(); ++i)
    if (inertias_[static_cast<std::size_t>(i)].name == name) return i;
  return std::nullopt;
}

std::optional<int> Model::find_element(const std::string& name) const {
  for (int e = 0; e < n_elements(); ++e)
    if (elements_[static_cast<std::size_t>(e)].name == name) return e;
  return std::nullopt;
}

bool Model::spring_active(int e, std::int8_t s) const { return !element(e).has_clearance() || s != 0; }

bool Model::damper_active(int e, std::int8_t s) const {
  const Element& el = element(e);
  return !el.has_clearance() || el.damper_in_gap || s != 0;
}

namespace {
void add_element(Eigen::MatrixXd& M, int a, int b, double v) {
  M(a, a) += v;
  if (b != kGround) {
    M(b, b) += v;
    M(a, b) -= v;
    M(b, a) -= v;
  }
}
}  // namespace

Eigen::MatrixXd Model::stiffness(const Configuration& config) const {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n_inertias(), n_inertias());
  for (int e = 0; e < n_elements(); ++e)
    if (spring_active(e, config.state[static_cast<std::size_t>(e)]))
      add_element(K, element(e).a, element(e).b, element(e).k_N_m_per_rad);
  return K;
}

Eigen::MatrixXd Model::damping(const Configuration& config) const {
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n_inertias(), n_inertias());
  for (int e = 0; e < n_elements(); ++e)
    if (damper_active(e, config.state[static_cast<std::size_t>(e)]))
      add_element(C, element(e).a, element(e).b, element(e).c_N_m_s_per_rad);
  return C;
}

Eigen::VectorXd Model::offsets(const Configuration& config) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_inertias());
  for (int e : clearance_elements_) {
    const Element& el = element(e);
    const double s = config.state[static_cast<std::size_t>(e)];
    // spring torque k(psi - s delta/2): its constant part -s k delta/2 acts as +s k delta/2 on a (eq 6a).
    const double t = 0.5 * s * el.k_N_m_per_rad * el.clearance_rad;
    f(el.a) += t;
    if (el.b != kGround) f(el.b) -= t;
  }
  return f;
}

Eigen::MatrixXd Model::linearised_stiffness() const {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n_inertias(), n_inertias());
  for (const Element& el : elements_) add_element(K, el.a, el.b, el.k_N_m_per_rad);
  return K;
}

Configuration Model::all_contact() const {
  return Configuration{std::vector<std::int8_t>(static_cast<std::size_t>(n_elements()), 1)};
}

std::int8_t Model::state_for_twist(int e, double psi) const {
  const Element& el = element(e);
  if (!el.has_clearance()) return 1;
  if (psi >= 0.5 * el.clearance_rad) return 1;
  if (psi <= -0.5 * el.clearance_rad) return -1;
  return 0;
}

Configuration Model::configuration_for(const Eigen::VectorXd& theta) const {
  Configuration c = all_contact();
  for (int e : clearance_elements_) c.state[static_cast<std::size_t>(e)] = state_for_twist(e, twist(e, theta));
  return c;
}

std::uint64_t Model::key(const Configuration& config) const {
  std::uint64_t k = 0;
  for (int e : clearance_elements_) k = 3 * k + static_cast<std::uint64_t>(config.state[static_cast<std::size_t>(e)] + 1);
  return k;
}

double Model::twist(int e, const Eigen::VectorXd& theta) const {
  const Element& el = element(e);
  return theta(el.a) - (el.b == kGround ? 0.0 : theta(el.b));
}

double Model::spring_torque(int e, std::int8_t s, double psi) const {
  const Element& el = element(e);
  if (!spring_active(e, s)) return 0.0;
  const double shift = el.has_clearance() ? 0.5 * s * el.clearance_rad : 0.0;
  return el.k_N_m_per_rad * (psi - shift);
}

double Model::damper_torque(int e, std::int8_t s, double psi_dot) const {
  return damper_active(e, s) ? element(e).c_N_m_s_per_rad * psi_dot : 0.0;
}

double Model::spring_energy(int e, std::int8_t s, double psi) const {
  const Element& el = element(e);
  if (!spring_active(e, s)) return 0.0;
  const double d = psi - (el.has_clearance() ? 0.5 * s * el.clearance_rad : 0.0);
  return 0.5 * el.k_N_m_per_rad * d * d;
}

std::string Model::describe(const Configuration& config) const {
  if (clearance_elements_.empty()) return "linear";
  std::string out;
  for (int e : clearance_elements_) {
    if (!out.empty()) out += ' ';
    const int s = config.state[static_cast<std::size_t>(e)];
    out += element(e).name + "=" + (s > 0 ? "+1" : s < 0 ? "-1" : "0");
  }
  return out;
}

double Model::element_torque(int e, std::int8_t s, const Eigen::VectorXd& theta, const Eigen::VectorXd& omega) const {
  return spring_torque(e, s, twist(e, theta)) + damper_torque(e, s, twist(e, omega));
}

double Model::max_resolvable_angle_rad() const {
  double d = 1.0;
  for (int e : clearance_elements_) d = std::min(d, elements_[static_cast<std::size_t>(e)].clearance_rad);
  return 1e-6 * d / std::numeric_limits<double>::epsilon();
}

}  // namespace clunk
