#include "clunk/model/excitation.hpp"

#include <algorithm>
#include <cmath>

#include "clunk/errors.hpp"

namespace clunk {

Excitation::Excitation(std::vector<TorqueChannel> channels, int n_inertias, const std::string& source)
    : channels_(std::move(channels)), n_(n_inertias) {
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const TorqueChannel& ch = channels_[c];
    const std::string field = "excitation[" + std::to_string(c + 1) + "]";
    if (ch.inertia < 0 || ch.inertia >= n_) throw InputError(source, field + ".inertia", "names no inertia of the model");
    if (ch.points.empty()) throw InputError(source, field + ".points", "needs at least one breakpoint");
    for (std::size_t k = 0; k < ch.points.size(); ++k) {
      if (!std::isfinite(ch.points[k].t_s) || !std::isfinite(ch.points[k].torque_N_m))
        throw InputError(source, field + ".points[" + std::to_string(k + 1) + "]", "must be finite");
      if (k > 0 && ch.points[k].t_s < ch.points[k - 1].t_s)
        throw InputError(source, field + ".points[" + std::to_string(k + 1) + "]", "times must be non-decreasing");
      if (k > 1 && ch.points[k].t_s == ch.points[k - 2].t_s)
        throw InputError(source, field + ".points[" + std::to_string(k + 1) + "]", "at most two breakpoints may share a time");
    }
  }
}

Excitation Excitation::ramp(int inertia, int n_inertias, double Tm, double dTm, double ta, double tb,
                            const std::string& source) {
  if (!(ta >= 0.0) || !std::isfinite(ta)) throw InputError(source, "excitation.ta", "must be finite and >= 0");
  if (!(tb >= ta) || !std::isfinite(tb)) throw InputError(source, "excitation.tb", "must be finite and >= ta");
  if (!std::isfinite(Tm)) throw InputError(source, "excitation.Tm", "must be finite");
  if (!std::isfinite(dTm)) throw InputError(source, "excitation.dTm", "must be finite");
  return Excitation({TorqueChannel{inertia, {{ta, Tm}, {tb, Tm + dTm}}}}, n_inertias, source);
}

Excitation Excitation::constant(int inertia, int n_inertias, double T) {
  return Excitation({TorqueChannel{inertia, {{0.0, T}}}}, n_inertias);
}

namespace {
// Index of the first breakpoint with time > t.
std::size_t upper(const std::vector<Breakpoint>& p, double t) {
  return static_cast<std::size_t>(
      std::upper_bound(p.begin(), p.end(), t, [](double v, const Breakpoint& b) { return v < b.t_s; }) - p.begin());
}
}  // namespace

Eigen::VectorXd Excitation::torque(double t) const {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n_);
  for (const TorqueChannel& ch : channels_) {
    const auto& p = ch.points;
    const std::size_t k = upper(p, t);
    double v;
    if (k == 0) v = p.front().torque_N_m;
    else if (k == p.size()) v = p.back().torque_N_m;
    else {
      const Breakpoint& l = p[k - 1];
      const Breakpoint& r = p[k];
      v = l.torque_N_m + (r.torque_N_m - l.torque_N_m) * (t - l.t_s) / (r.t_s - l.t_s);
    }
    u(ch.inertia) += v;
  }
  return u;
}

Eigen::VectorXd Excitation::slope(double t) const {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n_);
  for (const TorqueChannel& ch : channels_) {
    const auto& p = ch.points;
    const std::size_t k = upper(p, t);
    if (k == 0 || k == p.size()) continue;
    const Breakpoint& l = p[k - 1];
    const Breakpoint& r = p[k];
    u(ch.inertia) += (r.torque_N_m - l.torque_N_m) / (r.t_s - l.t_s);
  }
  return u;
}

std::vector<double> Excitation::breakpoints() const {
  std::vector<double> t;
  for (const TorqueChannel& ch : channels_)
    for (const Breakpoint& b : ch.points) t.push_back(b.t_s);
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

void Excitation::affine_on_piece(double piece_start, double t, Eigen::VectorXd& u0, Eigen::VectorXd& u1) const {
  u0 = Eigen::VectorXd::Zero(n_);
  u1 = Eigen::VectorXd::Zero(n_);
  for (const TorqueChannel& ch : channels_) {
    const auto& p = ch.points;
    const std::size_t k = upper(p, piece_start);  // the piece [k-1, k] starts at or before piece_start
    if (k == 0) {
      u0(ch.inertia) += p.front().torque_N_m;
    } else if (k == p.size()) {
      u0(ch.inertia) += p.back().torque_N_m;
    } else {
      const Breakpoint& l = p[k - 1];
      const Breakpoint& r = p[k];
      const double slope = (r.torque_N_m - l.torque_N_m) / (r.t_s - l.t_s);
      u0(ch.inertia) += l.torque_N_m + slope * (t - l.t_s);
      u1(ch.inertia) += slope;
    }
  }
}

}  // namespace clunk
