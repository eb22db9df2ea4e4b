#include "output/output.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>

#include "clunk/errors.hpp"
#include "clunk/util/number_text.hpp"
#include "output/column_names.hpp"
#include "clunk/sweeps/hdf5_table.hpp"
#include "clunk/util/json_text.hpp"
#include "io/progress.hpp"
#include "output/provenance.hpp"
#include "io/safe_file.hpp"

namespace clunk::cli {

std::string state_name(int s, bool friction) {
  if (friction) return friction_state_name(static_cast<std::int8_t>(s));
  return s > 0 ? "+1" : s < 0 ? "-1" : "0";
}

nlohmann::json event_json(const Model& model, const Event& e) {
  nlohmann::json j{{"t_s", e.t_s}, {"element", model.element(e.element).name}, {"from", e.from}, {"to", e.to}};
  if (e.friction) j["friction"] = true;  // from/to are friction states: -1 slip-, 0 stick, +1 slip+
  return j;
}

namespace {

// `j` as dump(2) writes it nested `depth` levels deep: a line break inside it is followed by the
// indentation of that depth (a string's own line breaks are escaped, so every '\n' is a layout one).
void write_nested(std::ostream& out, const nlohmann::json& j, int depth) {
  const std::string text = json_text(j, 2);
  const std::string indent(static_cast<std::size_t>(2 * depth), ' ');
  std::size_t at = 0;
  for (std::size_t nl; (nl = text.find('\n', at)) != std::string::npos; at = nl + 1)
    out.write(text.data() + at, static_cast<std::streamsize>(nl + 1 - at)) << indent;
  out.write(text.data() + at, static_cast<std::streamsize>(text.size() - at));
}

}  // namespace

void JsonObjectStream::key(const std::string& k) {
  if (!first_ && !(last_key_ < k)) throw std::logic_error("JsonObjectStream: key '" + k + "' out of nlohmann::json's order");
  out_ << (first_ ? "{\n  " : ",\n  ") << json_text(nlohmann::json(k)) << ": ";
  first_ = false;
  last_key_ = k;
}

void JsonObjectStream::member(const std::string& k, const nlohmann::json& value) {
  key(k);
  write_nested(out_, value, 1);
}

void JsonObjectStream::array_member(const std::string& k, std::size_t n, const std::function<nlohmann::json(std::size_t)>& element) {
  key(k);
  if (n == 0) {
    out_ << "[]";
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    out_ << (i ? ",\n    " : "[\n    ");
    write_nested(out_, element(i), 2);
  }
  out_ << "\n  ]";
}

void JsonObjectStream::array_text_member(const std::string& k, std::size_t n,
                                         const std::function<const std::string&(std::size_t)>& element) {
  key(k);
  if (n == 0) {
    out_ << "[]";
    return;
  }
  for (std::size_t i = 0; i < n; ++i) out_ << (i ? ",\n    " : "[\n    ") << element(i);
  out_ << "\n  ]";
}

void JsonObjectStream::end() { out_ << (first_ ? "{}\n" : "\n}\n"); }

nlohmann::json summary_json(const SolverSummary& s) {
  nlohmann::json j{{"solver", s.solver},
          {"termination", to_string(s.termination)},
          {"segments", s.segments},
          {"events", s.events},
          {"configurations", s.configurations},
          {"cache_hits", s.cache_hits},
          {"cache_evictions", s.cache_evictions},
          {"decomposition_bytes", s.decomposition_bytes},
          {"peak_decomposition_bytes", s.peak_decomposition_bytes},
          {"solution_decomposition_bytes", s.solution_decomposition_bytes},
          {"evaluations", s.evaluations},
          {"root_iterations", s.root_iterations},
          {"scan_intervals", s.scan_intervals},
          {"max_condition", s.max_condition},
          {"wall_time_s", s.wall_time_s}};
  if (s.unresolved_tangencies > 0) j["unresolved_tangencies"] = s.unresolved_tangencies;  // only when it happened
  return j;
}

nlohmann::json nvh_json(const Solution& sol, const std::optional<VehicleSettings>& vehicle) {
  const Model& m = sol.model();
  const NvhSummary s = nvh_summary(sol);
  nlohmann::json elements = nlohmann::json::array(), bodies = nlohmann::json::array(), impacts = nlohmann::json::array();
  for (const ElementTorqueExtremes& x : s.elements) {
    nlohmann::json j{{"element", m.element(x.element).name}, {"torque_final_N_m", x.final_N_m}};
    if (x.exact) {
      j.update({{"torque_max_N_m", x.max_N_m}, {"t_torque_max_s", x.t_max_s}, {"torque_min_N_m", x.min_N_m},
                {"t_torque_min_s", x.t_min_s}, {"torque_overshoot_N_m", x.overshoot_N_m},
                {"torque_undershoot_N_m", x.undershoot_N_m}});
    } else {
      j["torque_extremes"] = "not computed: a friction element that sticks in the run (its stuck torque is a constraint torque)";
    }
    elements.push_back(std::move(j));
  }
  for (const BodyJerkExtremes& x : s.bodies)
    bodies.push_back({{"body", m.inertias()[static_cast<std::size_t>(x.inertia)].name}, {"jerk_max_rad_s3", x.max_rad_s3}, {"t_jerk_max_s", x.t_max_s},
                      {"jerk_min_rad_s3", x.min_rad_s3}, {"t_jerk_min_s", x.t_min_s}});
  for (const FirstImpact& x : s.first_impacts)
    impacts.push_back({{"element", m.element(x.element).name},
                       {"t_first_impact_s", x.t_s ? nlohmann::json(*x.t_s) : nlohmann::json(nullptr)},
                       {"side", x.side}});
  nlohmann::json j{{"bodies", bodies}, {"elements", elements}, {"first_impacts", impacts}};
  if (vehicle) {
    const VehicleExtremes v = vehicle_extremes(sol, vehicle->body, vehicle->wheel_radius_m);
    j["vehicle"] = {{"body", m.inertias()[static_cast<std::size_t>(v.body)].name}, {"wheel_radius_m", v.wheel_radius_m},
                    {"accel_max_m_s2", v.accel_max_m_s2}, {"t_accel_max_s", v.t_accel_max_s},
                    {"accel_min_m_s2", v.accel_min_m_s2}, {"t_accel_min_s", v.t_accel_min_s},
                    {"jerk_max_m_s3", v.jerk_max_m_s3}, {"t_jerk_max_s", v.t_jerk_max_s},
                    {"jerk_min_m_s3", v.jerk_min_m_s3}, {"t_jerk_min_s", v.t_jerk_min_s}};
  }
  return j;
}

nlohmann::json impact_metrics_json(const ImpactMetrics& m) {
  nlohmann::json j = nlohmann::json::object();
  visit_impact_metrics(m, [&](const char* key, auto value) { j[key] = value; });
  return j;
}

nlohmann::json modes_json(const Model& model, const Configuration& config, const ModalAnalysis& m) {
  nlohmann::json j;
  j["configuration"] = model.describe(config);
  j["inertias"] = nlohmann::json::array();
  for (const Inertia& in : model.inertias()) j["inertias"].push_back(in.name);
  j["undamped_f_Hz"] = nlohmann::json::array();
  j["undamped_shapes"] = nlohmann::json::array();
  for (const UndampedMode& u : m.undamped) {
    j["undamped_f_Hz"].push_back(u.f_Hz);
    j["undamped_shapes"].push_back(std::vector<double>(u.shape.data(), u.shape.data() + u.shape.size()));
  }
  j["damped"] = nlohmann::json::array();
  for (const DampedMode& d : m.damped) {
    std::vector<double> re, im;
    for (Eigen::Index i = 0; i < d.shape.size(); ++i) {
      re.push_back(d.shape(i).real());
      im.push_back(d.shape(i).imag());
    }
    j["damped"].push_back({{"f_n_Hz", d.f_n_Hz},
                           {"f_d_Hz", d.f_d_Hz},
                           {"zeta", d.zeta},
                           {"oscillatory", d.oscillatory},
                           {"lambda_re_1_s", d.lambda.real()},
                           {"lambda_im_1_s", d.lambda.imag()},
                           {"shape_re", re},
                           {"shape_im", im}});
  }
  return j;
}

SampleTimes::SampleTimes(double t0, double t1, double rate) : t0_(t0), t1_(t1), rate_(rate) {
  if (!(std::isfinite(t0) && std::isfinite(t1) && t0 <= t1))
    throw InputError("time", "t_begin/t_end", "must be finite with t_begin <= t_end");
  if (!(std::isfinite(rate) && rate > 0.0)) throw InputError("--rate", "rate", "must be a finite positive number");
  if (!((t1 - t0) * rate < kMaxSamples))
    throw InputError("--rate", "rate", "gives more than " + number_text(kMaxSamples) + " samples over [" + number_text(t0) +
                                           ", " + number_text(t1) + "] s");
  limit_ = t1 * (t1 >= 0.0 ? 1.0 + 1e-15 : 1.0 - 1e-15);  // the last grid point may round past t1
  SampleTimes walk = *this;  // the whole list once: its length, and any failure now rather than mid-file
  for (double t; walk.next(&t);) ++size_;
}

bool SampleTimes::next(double* out) {
  if (done_) return false;
  if (k_ == 0) {
    k_ = 1;
    *out = last_ = t0_;
    return true;
  }
  while (!grid_done_) {
    const double t = t0_ + static_cast<double>(k_++) / rate_;
    if (t > limit_) break;
    const double sample = std::min(t, t1_);
    if (sample > last_) {
      *out = last_ = sample;
      return true;
    }
    if (last_ == t1_) break;
    throw InputError("--rate", "rate", "1/rate = " + number_text(1.0 / rate_) + " s is below the resolution of time at t = " +
                                           number_text(t) + " s");
  }
  grid_done_ = true;
  done_ = true;
  if (t1_ - last_ > 1e-12) {
    *out = last_ = t1_;
    return true;
  }
  return false;
}

std::vector<std::string> sample_columns(const Model& m) {
  std::vector<std::string> c{"t_s"};
  for (const Inertia& in : m.inertias()) c.push_back(column::theta(in.name));
  for (const Inertia& in : m.inertias()) c.push_back(column::omega(in.name));
  for (const Inertia& in : m.inertias()) c.push_back(column::alpha(in.name));
  for (const Element& el : m.elements()) c.push_back(column::psi(el.name));
  for (const Element& el : m.elements()) c.push_back(column::torque(el.name));
  for (const Inertia& in : m.inertias()) c.push_back(column::external_torque(in.name));
  for (int e : m.friction_elements()) c.push_back(column::friction_torque(m.element(e).name));
  for (int e : m.nonlinear_elements()) c.push_back(column::state(m.element(e).name));
  for (int e : m.friction_elements()) c.push_back(column::friction_state(m.element(e).name));
  return c;
}

std::size_t sample_real_columns(const Model& m) {
  return sample_columns(m).size() - m.nonlinear_elements().size() - m.friction_elements().size();
}

namespace {

// The friction torque of every friction element at t (none for a model without friction).
std::vector<double> friction_torques(const Model& m, const FrictionTorque& friction, double t) {
  std::vector<double> out;
  if (m.friction_elements().empty()) return out;
  if (!friction) throw std::logic_error("sampled output of a model with friction needs its friction torques");
  for (int e : m.friction_elements()) out.push_back(friction(e, t));
  return out;
}

}  // namespace

std::vector<double> sample_values(const Model& m, double t, const State& s, const Configuration& c, const Eigen::VectorXd& Te,
                                  const std::vector<double>& friction_N_m) {
  std::vector<double> v{t};
  for (Eigen::Index i = 0; i < s.theta_rad.size(); ++i) v.push_back(s.theta_rad(i));
  for (Eigen::Index i = 0; i < s.omega_rad_s.size(); ++i) v.push_back(s.omega_rad_s(i));
  for (Eigen::Index i = 0; i < s.alpha_rad_s2.size(); ++i) v.push_back(s.alpha_rad_s2(i));
  for (int e = 0; e < m.n_elements(); ++e) v.push_back(m.twist(e, s.theta_rad));
  std::vector<double> whole(static_cast<std::size_t>(m.n_elements()));
  for (int e = 0; e < m.n_elements(); ++e)
    whole[static_cast<std::size_t>(e)] = m.element_torque(e, c.state[static_cast<std::size_t>(e)], s.theta_rad, s.omega_rad_s);
  for (std::size_t j = 0; j < m.friction_elements().size(); ++j)
    whole[static_cast<std::size_t>(m.friction_elements()[j])] += friction_N_m[j];
  v.insert(v.end(), whole.begin(), whole.end());
  for (Eigen::Index i = 0; i < Te.size(); ++i) v.push_back(Te(i));
  v.insert(v.end(), friction_N_m.begin(), friction_N_m.end());
  for (int e : m.nonlinear_elements()) v.push_back(c.state[static_cast<std::size_t>(e)]);
  for (int e : m.friction_elements()) v.push_back(Model::friction_state(c, e));
  return v;
}

void write_states_hdf5(const std::string& path, bool force, const Model& m, double t0, double t1, double rate,
                       const std::function<State(double)>& state,
                       const std::function<Configuration(double, const State&)>& config,
                       const std::function<Eigen::VectorXd(double)>& torque, const FrictionTorque& friction,
                       const std::vector<Event>& events, const nlohmann::json& provenance) {
  try {
    SampleTimes times(t0, t1, rate);
    std::optional<Hdf5Writer> h5;  // before the file: on an error the temporary is removed, then HDF5 closes it
    AtomicFile file(path, force, [&](const std::string& tmp) { h5.emplace(tmp, path); });
    std::vector<Column> columns;
    const std::size_t reals = sample_real_columns(m);
    for (const std::string& n : sample_columns(m)) columns.push_back({n, columns.size() < reals ? ColumnType::real : ColumnType::integer});
    h5->begin_table("samples", columns, times.size());
    Row row;
    for (double t; times.next(&t);) {
      const State s = state(t);
      const std::vector<double> v = sample_values(m, t, s, config(t, s), torque(t), friction_torques(m, friction, t));
      row.assign(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(reals));
      for (std::size_t c = reals; c < v.size(); ++c) row.emplace_back(static_cast<std::int64_t>(v[c]));
      h5->add_row(row);
    }
    h5->begin_table("events", {{"t_s", ColumnType::real}, {"element", ColumnType::text}, {"from", ColumnType::integer}, {"to", ColumnType::integer},
                               {"friction", ColumnType::integer}},
                    events.size());
    for (const Event& e : events)
      h5->add_row({e.t_s, m.element(e.element).name, std::int64_t{e.from}, std::int64_t{e.to}, std::int64_t{e.friction ? 1 : 0}});
    h5->add_attributes(provenance_attributes(provenance));
    h5->close();
    file.commit();
  } catch (const NumericalError& e) {
    // libhdf5 reports a failed write (a full disk, a file-size limit) as a failed call: an output error of
    // this file, raised once the temporary is removed and every HDF5 id is closed.
    const int err = errno;  // the failed write's, which libhdf5 does not report
    const std::string why = e.what();
    const std::size_t at = why.find("HDF5: ");
    if (at == std::string::npos) throw;  // the solver's, not the file's
    const bool known = err == ENOSPC || err == EFBIG || err == EDQUOT || err == EIO;
    throw OutputError(path, why.substr(at) + (known ? std::string(" (") + std::strerror(err) + ")" : std::string()));
  }
}

void write_trajectory_hdf5(const std::string& path, bool force, const Trajectory& tr, double rate,
                           const nlohmann::json& provenance) {
  write_states_hdf5(
      path, force, tr.model(), tr.t_begin(), tr.t_end(), rate, [&](double t) { return tr.state(t); },
      [&](double t, const State&) { return tr.configuration_at(t); }, [&](double t) { return tr.torque(t); },
      [&](int e, double t) { return tr.friction_torque(e, t); }, tr.events(), provenance);
}

void write_solution_csv(const std::string& path, bool force, const Trajectory& tr, double rate, const std::string& comment_lines,
                        bool progress) {
  write_states_csv(
      path, force, tr.model(), tr.t_begin(), tr.t_end(), rate, [&](double t) { return tr.state(t); },
      [&](double t, const State&) { return tr.configuration_at(t); }, [&](double t) { return tr.torque(t); },
      [&](int e, double t) { return tr.friction_torque(e, t); }, comment_lines, progress);
}

void write_states_csv(const std::string& path, bool force, const Model& m, double t0, double t1, double rate,
                      const std::function<State(double)>& state,
                      const std::function<Configuration(double, const State&)>& config,
                      const std::function<Eigen::VectorXd(double)>& torque, const FrictionTorque& friction,
                      const std::string& comment_lines, bool progress) {
  SampleTimes times(t0, t1, rate);
  ProgressBar bar(progress && times.size() >= kProgressRows, "rows");
  AtomicFile file(path, force);  // buffered: each row goes to disk as it is produced
  file.write(comment_lines);
  std::string line;  // one row, formatted in place
  const std::vector<std::string> names = sample_columns(m);
  for (std::size_t c = 0; c < names.size(); ++c) line.append(c ? "," : "").append(names[c]);
  line += '\n';
  file.write(line);
  std::size_t row = 0;
  for (double t; times.next(&t);) {
    const State s = state(t);
    const std::vector<double> v = sample_values(m, t, s, config(t, s), torque(t), friction_torques(m, friction, t));
    line.clear();
    for (std::size_t c = 0; c < v.size(); ++c) {
      if (c) line += ',';
      append_shortest(line, v[c]);
    }
    line += '\n';
    file.write(line);
    if (++row % 4096 == 0) bar(row, times.size());
  }
  bar(times.size(), times.size());
  file.commit();
}

}  // namespace clunk::cli
