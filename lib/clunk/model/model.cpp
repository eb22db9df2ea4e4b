#include "clunk/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "clunk/errors.hpp"
#include "clunk/util/number_text.hpp"

namespace clunk {
namespace {

void require_finite_nonneg(const std::string& source, const std::string& field, double v) {
  if (!std::isfinite(v) || v < 0.0)
    throw InputError(source, field, "must be finite and >= 0, got " + number_text(v));
}

// "[i]" for a 0-based index i (built by append: GCC 12 warns falsely (-Wrestrict) on "[" + to_string).
std::string bracket(std::size_t i) {
  std::string s = "[";
  s += std::to_string(i + 1);
  s += ']';
  return s;
}

// At most this many points per curve: a state label is an int8, and a configuration key must fit 64 bits.
constexpr std::size_t kMaxCurvePoints = 64;

// The three pieces of a clearance (eq 5), in the order -1, 0, +1.
std::vector<Piece> clearance_pieces(const Element& el) {
  const double half = 0.5 * el.clearance_rad;
  const double c = el.c_N_m_s_per_rad;
  return {{el.k_N_m_per_rad, -half, 0.0, c}, {0.0, 0.0, 0.0, el.damper_in_gap ? c : 0.0}, {el.k_N_m_per_rad, half, 0.0, c}};
}

// The pieces of curve cv of element el; validated before.
std::vector<Piece> curve_pieces(const Element& el, const SpringCurve& cv) {
  const std::size_t m = cv.twist_rad.size() - 1;
  std::vector<Piece> out;
  for (std::size_t p = 0; p < m; ++p) {
    Piece pc;
    pc.slope_N_m_per_rad = (cv.torque_N_m[p + 1] - cv.torque_N_m[p]) / (cv.twist_rad[p + 1] - cv.twist_rad[p]);
    // Anchored at an interior point (the right end of the first piece, the left end of every other), so
    // that a clearance written as a curve has the offsets of eq 6.
    const std::size_t j = m > 1 && p == 0 ? 1 : p;
    pc.anchor_rad = cv.twist_rad[j];
    pc.torque_N_m = cv.torque_N_m[j];
    if (!cv.damping_N_m_s_per_rad.empty())
      pc.damping_N_m_s_per_rad = cv.damping_N_m_s_per_rad[p];
    else
      pc.damping_N_m_s_per_rad = el.damper_in_gap || pc.slope_N_m_per_rad != 0.0 ? el.c_N_m_s_per_rad : 0.0;
    out.push_back(pc);
  }
  return out;
}


// Whether pieces p and p + 1 of curve cv have one slope to rounding (and one damping): their slopes differ by
// no more than the rounding of the differences of points they come from (each point carrying its own
// rounding). The point between them is then no state change.
bool same_slope(const SpringCurve& cv, std::size_t p) {
  const auto slope = [&](std::size_t q) {
    return (cv.torque_N_m[q + 1] - cv.torque_N_m[q]) / (cv.twist_rad[q + 1] - cv.twist_rad[q]);
  };
  // The slope's rounding relative to it: of the twist difference, of the torque difference, of the quotient.
  const auto rounding = [&](std::size_t q) {
    const double dT = cv.torque_N_m[q + 1] - cv.torque_N_m[q];
    if (dT == 0.0) return 0.0;  // a flat piece: its slope is exactly 0
    const double r = (std::abs(cv.twist_rad[q]) + std::abs(cv.twist_rad[q + 1])) / (cv.twist_rad[q + 1] - cv.twist_rad[q]) +
                     (std::abs(cv.torque_N_m[q]) + std::abs(cv.torque_N_m[q + 1])) / std::abs(dT) + 1.0;
    return std::abs(slope(q)) * r;
  };
  if (!cv.damping_N_m_s_per_rad.empty() && cv.damping_N_m_s_per_rad[p] != cv.damping_N_m_s_per_rad[p + 1]) return false;
  return std::abs(slope(p) - slope(p + 1)) <= 4.0 * std::numeric_limits<double>::epsilon() * (rounding(p) + rounding(p + 1));
}

// Curve cv without the points between pieces of one slope (same_slope), each dropped point noted.
SpringCurve merge_equal_slopes(const SpringCurve& cv, const std::string& field, std::vector<std::string>& notes) {
  SpringCurve out{{cv.twist_rad.front()}, {cv.torque_N_m.front()}, {}};
  for (std::size_t j = 1; j < cv.twist_rad.size(); ++j) {
    const bool interior = j + 1 < cv.twist_rad.size();
    if (interior && same_slope(cv, j - 1)) {
      notes.push_back(field + ".twist" + bracket(j) + ": psi = " + shortest_number_text(cv.twist_rad[j]) +
                      " rad joins two pieces of one slope (" +
                      shortest_number_text((cv.torque_N_m[j + 1] - cv.torque_N_m[j]) / (cv.twist_rad[j + 1] - cv.twist_rad[j])) +
                      " N m/rad): no state change, the pieces are merged");
      continue;
    }
    out.twist_rad.push_back(cv.twist_rad[j]);
    out.torque_N_m.push_back(cv.torque_N_m[j]);
    if (!cv.damping_N_m_s_per_rad.empty()) out.damping_N_m_s_per_rad.push_back(cv.damping_N_m_s_per_rad[j - 1]);
  }
  return out;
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
  double key_range = 1.0;
  for (int e = 0; e < n_elements(); ++e) {
    Element& el = elements_[static_cast<std::size_t>(e)];
    const std::string at = "element[" + std::to_string(e + 1) + "].name";
    const std::string field = "element." + el.name;
    if (el.name.empty()) throw InputError(source, at, "must not be empty");
    if (!enames.insert(el.name).second) throw InputError(source, at, "duplicate name '" + el.name + "'");
    std::vector<TwistTerm> terms;
    if (el.twist.empty()) {
      if (el.a < 0 || el.a >= n_inertias()) throw InputError(source, field + ".from", "names no inertia of the model");
      if (el.b != kGround && (el.b < 0 || el.b >= n_inertias()))
        throw InputError(source, field + ".to", "names no inertia of the model");
      if (el.a == el.b) throw InputError(source, field + ".to", "an element must join two different inertias");
      if (!std::isfinite(el.ratio) || el.ratio == 0.0)
        throw InputError(source, field + ".ratio", "must be finite and non-zero, got " + shortest_number_text(el.ratio));
      if (el.ratio != 1.0 && el.b == kGround)
        throw InputError(source, field + ".ratio", "needs an inertia on the 'to' side (a grounded element has no ratio)");
      terms.push_back({el.a, 1.0});
      if (el.b != kGround) terms.push_back({el.b, -el.ratio});
      if (el.ratio != 1.0) plain_ = false;
    } else {
      plain_ = false;
      std::set<int> seen;
      for (std::size_t j = 0; j < el.twist.size(); ++j) {
        const TwistTerm& t = el.twist[j];
        const std::string tf = field + ".twist" + bracket(j);
        if (t.inertia < 0 || t.inertia >= n_inertias()) throw InputError(source, tf + ".inertia", "names no inertia of the model");
        if (!seen.insert(t.inertia).second)
          throw InputError(source, tf + ".inertia", "inertia '" + inertias_[static_cast<std::size_t>(t.inertia)].name + "' is listed twice");
        if (!std::isfinite(t.gain)) throw InputError(source, tf + ".gain", "must be finite, got " + shortest_number_text(t.gain));
        if (t.gain != 0.0) terms.push_back(t);
      }
      if (terms.empty()) throw InputError(source, field + ".twist", "every gain is zero: the element twists with nothing");
      // The plain fields, for what reads an element as joining two inertias (metrics, reports).
      el.a = terms[0].inertia;
      el.b = terms.size() > 1 ? terms[1].inertia : kGround;
      el.ratio = 1.0;
    }
    require_finite_nonneg(source, field + ".friction", el.friction_N_m);
    if (el.has_friction()) {
      if (terms.size() > 2)
        throw InputError(source, field + ".friction",
                         "friction acts on a twist of one or two inertias (a brake, a clutch, a damper), not on this " +
                             std::to_string(terms.size()) + "-term twist");
      friction_elements_.push_back(e);
      key_range *= 3.0;
    }
    terms_.push_back(std::move(terms));
    require_finite_nonneg(source, field + ".c", el.c_N_m_s_per_rad);
    std::vector<Piece> pieces;
    std::vector<double> breaks;
    if (el.curve) {
      if (el.has_clearance()) throw InputError(source, field + ".clearance", "an element has a clearance or a curve, not both");
      const SpringCurve& cv = *el.curve;
      const std::string cf = field + ".curve";
      if (cv.twist_rad.size() < 2) throw InputError(source, cf + ".twist", "needs at least two points (one piece)");
      if (cv.twist_rad.size() > kMaxCurvePoints)
        throw InputError(source, cf + ".twist", "at most " + std::to_string(kMaxCurvePoints) + " points are supported");
      if (cv.torque_N_m.size() != cv.twist_rad.size())
        throw InputError(source, cf + ".torque", "must have as many entries as curve.twist (" + std::to_string(cv.twist_rad.size()) + ")");
      for (std::size_t j = 0; j < cv.twist_rad.size(); ++j) {
        const std::string idx = bracket(j);
        if (!std::isfinite(cv.twist_rad[j])) throw InputError(source, cf + ".twist" + idx, "must be finite");
        if (!std::isfinite(cv.torque_N_m[j])) throw InputError(source, cf + ".torque" + idx, "must be finite");
        if (j > 0 && !(cv.twist_rad[j] > cv.twist_rad[j - 1]))
          throw InputError(source, cf + ".twist" + idx, "points must be strictly increasing, got " + shortest_number_text(cv.twist_rad[j]) +
                                                            " after " + shortest_number_text(cv.twist_rad[j - 1]));
        if (j > 0 && cv.torque_N_m[j] < cv.torque_N_m[j - 1])
          throw InputError(source, cf + ".torque" + idx, "must be non-decreasing (a spring has no negative stiffness), got " +
                                                             shortest_number_text(cv.torque_N_m[j]) + " after " + shortest_number_text(cv.torque_N_m[j - 1]));
      }
      const std::size_t m = cv.twist_rad.size() - 1;
      if (!cv.damping_N_m_s_per_rad.empty()) {
        if (cv.damping_N_m_s_per_rad.size() != m)
          throw InputError(source, cf + ".damping", "must have one entry per piece (" + std::to_string(m) + ")");
        for (std::size_t p = 0; p < m; ++p)
          require_finite_nonneg(source, cf + ".damping" + bracket(p), cv.damping_N_m_s_per_rad[p]);
      }
      for (const Piece& pc : curve_pieces(el, cv))
        if (!std::isfinite(pc.slope_N_m_per_rad))
          throw InputError(source, cf + ".twist", "a piece's slope is not finite (points too close for their torques)");
      const SpringCurve merged = merge_equal_slopes(cv, cf, notes_);
      pieces = curve_pieces(el, merged);
      breaks.assign(merged.twist_rad.begin() + 1, merged.twist_rad.end() - 1);
    } else {
      require_finite_nonneg(source, field + ".k", el.k_N_m_per_rad);
      require_finite_nonneg(source, field + ".clearance", el.clearance_rad);
      if (el.has_clearance()) {
        pieces = clearance_pieces(el);
        breaks = {pieces[0].anchor_rad, pieces[2].anchor_rad};
        clearance_elements_.push_back(e);
      } else {
        pieces = {{el.k_N_m_per_rad, 0.0, 0.0, el.c_N_m_s_per_rad}};
      }
    }
    if (pieces.size() > 1) {
      nonlinear_elements_.push_back(e);
      key_range *= static_cast<double>(pieces.size());
    }
    zero_.push_back(static_cast<int>(std::count_if(breaks.begin(), breaks.end(), [](double b) { return b <= 0.0; })));
    // Potential energy at each anchor: the integral of the (continuous) spring torque from psi = 0.
    std::vector<double> energy;
    for (const Piece& pc : pieces) {
      if (pieces.size() > 1 && pc.slope_N_m_per_rad == 0.0 && pc.torque_N_m == 0.0) {
        energy.push_back(0.0);
        continue;
      }
      double v = 0.0, from = 0.0;  // walk from 0 to the anchor through the breakpoints in between
      const auto torque_at = [&](double psi) {
        const std::size_t q = static_cast<std::size_t>(std::upper_bound(breaks.begin(), breaks.end(), psi) - breaks.begin());
        return pieces[std::min(q, pieces.size() - 1)].spring_torque(psi);
      };
      std::vector<double> stops;
      for (double b : breaks)
        if ((b > std::min(0.0, pc.anchor_rad) && b < std::max(0.0, pc.anchor_rad))) stops.push_back(b);
      if (pc.anchor_rad < 0.0) std::reverse(stops.begin(), stops.end());
      stops.push_back(pc.anchor_rad);
      for (double b : stops) {
        v += 0.5 * (b - from) * (torque_at(from) + torque_at(b));
        from = b;
      }
      energy.push_back(v);
    }
    pieces_.push_back(std::move(pieces));
    breaks_.push_back(std::move(breaks));
    energy_at_anchor_.push_back(std::move(energy));
  }
  {
    // Friction elements may not close a loop (ground is one node): stuck constraints stay independent.
    std::vector<int> parent(static_cast<std::size_t>(n_inertias() + 1));
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
    const auto find = [&](int i) {
      while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)];
      return i;
    };
    for (int e : friction_elements_) {
      const std::vector<TwistTerm>& t = terms_[static_cast<std::size_t>(e)];
      const int a = find(t[0].inertia), b = find(t.size() > 1 ? t[1].inertia : n_inertias());
      if (a == b)
        throw InputError(source, "element." + elements_[static_cast<std::size_t>(e)].name + ".friction",
                         "friction elements close a loop (ground counts as one node): their stuck constraints would not be independent");
      parent[static_cast<std::size_t>(a)] = b;
    }
  }
  if (clearance_elements_.size() > 40)
    throw InputError(source, "element", "at most 40 clearance elements are supported");
  if (key_range > 9.2e18)
    throw InputError(source, "element", "too many pieces in all: the product of the piece counts of the nonlinear elements "
                                        "(and 3 per friction element) must stay below 9.2e18");
}

const char* friction_state_name(std::int8_t s) { return s > 0 ? "slip+" : s < 0 ? "slip-" : "stick"; }

std::vector<int> Model::stuck_elements(const Configuration& config) const {
  std::vector<int> out;
  for (int e : friction_elements_)
    if (friction_state(config, e) == kStick) out.push_back(e);
  return out;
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

int Model::max_state(int e) const {
  return static_cast<int>(pieces(e).size()) - 1 - zero_[static_cast<std::size_t>(e)];
}

const Piece& Model::piece(int e, std::int8_t s) const {
  const std::vector<Piece>& p = pieces(e);
  if (p.size() == 1) return p[0];
  return p[static_cast<std::size_t>(s + zero_[static_cast<std::size_t>(e)])];
}

bool Model::spring_active(int e, std::int8_t s) const {
  if (pieces(e).size() == 1) return true;
  const Piece& p = piece(e, s);
  return p.slope_N_m_per_rad != 0.0 || p.torque_N_m != 0.0;
}

bool Model::damper_active(int e, std::int8_t s) const {
  return pieces(e).size() == 1 || piece(e, s).damping_N_m_s_per_rad != 0.0;
}

std::vector<BoundaryWitness> Model::witnesses(int e, std::int8_t s) const {
  BoundaryWitness w[2];
  const int n = witnesses(e, s, w);
  return std::vector<BoundaryWitness>(w, w + n);
}

int Model::witnesses(int e, std::int8_t s, BoundaryWitness (&out)[2]) const {
  const std::vector<double>& b = breakpoints(e);
  const int p = s + zero_[static_cast<std::size_t>(e)];
  int n = 0;
  if (b.empty()) return n;
  if (p < static_cast<int>(b.size())) out[n++] = {-1.0, b[static_cast<std::size_t>(p)], static_cast<std::int8_t>(s + 1), p};
  if (p > 0) out[n++] = {1.0, -b[static_cast<std::size_t>(p - 1)], static_cast<std::int8_t>(s - 1), p - 1};
  return n;
}

namespace {
void add_plain(Eigen::MatrixXd& M, int a, int b, double v) {
  M(a, a) += v;
  if (b != kGround) {
    M(b, b) += v;
    M(a, b) -= v;
    M(b, a) -= v;
  }
}
}  // namespace

Eigen::RowVectorXd Model::twist_row(int e) const {
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(n_inertias());
  for (const TwistTerm& t : terms(e)) g(t.inertia) = t.gain;
  return g;
}

namespace {
// Adds v g g^T for the twist of element e; the plain element keeps the paper's arithmetic exactly.
void add_element(const Model& m, Eigen::MatrixXd& M, int e, double v) {
  const Element& el = m.element(e);
  const std::vector<TwistTerm>& terms = m.terms(e);
  if (el.twist.empty() && el.ratio == 1.0) {
    add_plain(M, el.a, el.b, v);
    return;
  }
  for (const TwistTerm& i : terms)
    for (const TwistTerm& j : terms) M(i.inertia, j.inertia) += v * i.gain * j.gain;
}
}  // namespace

Eigen::MatrixXd Model::stiffness(const Configuration& config) const {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n_inertias(), n_inertias());
  for (int e = 0; e < n_elements(); ++e) {
    const std::int8_t s = config.state[static_cast<std::size_t>(e)];
    if (spring_active(e, s)) add_element(*this, K, e, piece(e, s).slope_N_m_per_rad);
  }
  return K;
}

Eigen::MatrixXd Model::damping(const Configuration& config) const {
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n_inertias(), n_inertias());
  for (int e = 0; e < n_elements(); ++e) {
    const std::int8_t s = config.state[static_cast<std::size_t>(e)];
    if (damper_active(e, s)) add_element(*this, C, e, piece(e, s).damping_N_m_s_per_rad);
  }
  return C;
}

Eigen::VectorXd Model::offsets(const Configuration& config) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_inertias());
  for (int e = 0; e < n_elements(); ++e) {
    const std::int8_t s = config.state[static_cast<std::size_t>(e)];
    if (!spring_active(e, s)) continue;
    // The spring torque's constant part o acts as -g_i o on inertia i (eq 6a: +k delta/2 on a in state +1).
    const double o = piece(e, s).offset_N_m();
    if (o == 0.0) continue;
    const Element& el = element(e);
    if (el.twist.empty() && el.ratio == 1.0) {
      f(el.a) -= o;
      if (el.b != kGround) f(el.b) += o;
    } else {
      for (const TwistTerm& t : terms(e)) f(t.inertia) -= t.gain * o;
    }
  }
  for (int e : friction_elements_) {
    const std::int8_t s = friction_state(config, e);
    if (s == kStick) continue;
    const double o = s > 0 ? element(e).friction_N_m : -element(e).friction_N_m;
    for (const TwistTerm& t : terms(e)) f(t.inertia) -= t.gain * o;
  }
  return f;
}

Eigen::MatrixXd Model::linearised_stiffness() const {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n_inertias(), n_inertias());
  for (int e = 0; e < n_elements(); ++e) {
    double k = 0.0;
    for (const Piece& p : pieces(e)) k = std::max(k, p.slope_N_m_per_rad);
    add_element(*this, K, e, k);
  }
  return K;
}

Configuration Model::all_contact() const {
  Configuration c{std::vector<std::int8_t>(static_cast<std::size_t>(n_elements()), 1)};
  for (int e : nonlinear_elements_)
    if (!element(e).has_clearance()) c.state[static_cast<std::size_t>(e)] = 0;
  if (!friction_elements_.empty()) c.friction.assign(static_cast<std::size_t>(n_elements()), kStick);
  return c;
}

std::int8_t Model::state_for_twist(int e, double psi) const {
  const std::vector<double>& b = breakpoints(e);
  if (b.empty()) return 1;
  const int z = zero_[static_cast<std::size_t>(e)];
  int p = 0;
  for (int j = 0; j < static_cast<int>(b.size()); ++j)
    if (b[static_cast<std::size_t>(j)] < psi || (b[static_cast<std::size_t>(j)] == psi && j >= z)) p = j + 1;
  return static_cast<std::int8_t>(p - z);
}

Configuration Model::configuration_for(const Eigen::VectorXd& theta) const {
  Configuration c = all_contact();
  for (int e : nonlinear_elements_) c.state[static_cast<std::size_t>(e)] = state_for_twist(e, twist(e, theta));
  return c;
}

std::uint64_t Model::key(const Configuration& config) const {
  std::uint64_t k = 0;
  for (int e : nonlinear_elements_)
    k = static_cast<std::uint64_t>(pieces(e).size()) * k +
        static_cast<std::uint64_t>(config.state[static_cast<std::size_t>(e)] + zero_[static_cast<std::size_t>(e)]);
  for (int e : friction_elements_) k = 3 * k + static_cast<std::uint64_t>(friction_state(config, e) + 1);
  return k;
}

double Model::twist(int e, const Eigen::VectorXd& theta) const {
  const Element& el = element(e);
  if (el.twist.empty()) return theta(el.a) - (el.b == kGround ? 0.0 : el.ratio * theta(el.b));
  double psi = 0.0;
  for (const TwistTerm& t : terms(e)) psi += t.gain * theta(t.inertia);
  return psi;
}

double Model::spring_torque(int e, std::int8_t s, double psi) const {
  if (!spring_active(e, s)) return 0.0;
  return piece(e, s).spring_torque(psi);
}

double Model::damper_torque(int e, std::int8_t s, double psi_dot) const {
  return damper_active(e, s) ? piece(e, s).damping_N_m_s_per_rad * psi_dot : 0.0;
}

double Model::spring_energy(int e, std::int8_t s, double psi) const {
  if (!spring_active(e, s)) return 0.0;
  const Piece& p = piece(e, s);
  const std::size_t q = pieces(e).size() == 1 ? 0 : static_cast<std::size_t>(s + zero_[static_cast<std::size_t>(e)]);
  const double d = psi - p.anchor_rad;
  return energy_at_anchor_[static_cast<std::size_t>(e)][q] + p.torque_N_m * d + 0.5 * p.slope_N_m_per_rad * d * d;
}

std::string Model::describe(const Configuration& config) const {
  if (nonlinear_elements_.empty() && friction_elements_.empty()) return "linear";
  std::string out;
  for (int e : nonlinear_elements_) {
    if (!out.empty()) out += ' ';
    const int s = config.state[static_cast<std::size_t>(e)];
    out += element(e).name;
    out += s > 0 ? "=+" : "=";
    out += std::to_string(s);
  }
  for (int e : friction_elements_) {
    if (!out.empty()) out += ' ';
    out += element(e).name;
    out += '=';
    out += friction_state_name(friction_state(config, e));
  }
  return out;
}

double Model::element_torque(int e, std::int8_t s, const Eigen::VectorXd& theta, const Eigen::VectorXd& omega) const {
  return spring_torque(e, s, twist(e, theta)) + damper_torque(e, s, twist(e, omega));
}

double Model::friction_torque(int e, std::int8_t s, double constraint_torque_N_m) const {
  const Element& el = element(e);
  if (!el.has_friction()) return 0.0;
  if (s == kStick) return constraint_torque_N_m;
  return s > 0 ? el.friction_N_m : -el.friction_N_m;
}

Eigen::MatrixXd Model::stuck_constraint_map(const Configuration& config) const {
  const std::vector<int> stuck = stuck_elements(config);
  if (stuck.empty()) return Eigen::MatrixXd(0, n_inertias());
  Eigen::MatrixXd G(n_inertias(), static_cast<Eigen::Index>(stuck.size()));
  for (std::size_t j = 0; j < stuck.size(); ++j) G.col(static_cast<Eigen::Index>(j)) = twist_row(stuck[j]).transpose();
  const Eigen::MatrixXd JiG = J_.cwiseInverse().asDiagonal() * G;
  // M is symmetric positive definite: the stuck twists are independent (no friction loop, see "Friction").
  const Eigen::LDLT<Eigen::MatrixXd> M(G.transpose() * JiG);
  return M.solve(JiG.transpose());
}

double Model::max_resolvable_angle_rad() const {
  double d = 1.0;
  for (int e : nonlinear_elements_) {
    const std::vector<double>& b = breakpoints(e);
    if (element(e).has_clearance()) d = std::min(d, element(e).clearance_rad);
    for (std::size_t j = 1; j < b.size(); ++j) d = std::min(d, b[j] - b[j - 1]);
  }
  return 1e-6 * d / std::numeric_limits<double>::epsilon();
}

}  // namespace clunk
