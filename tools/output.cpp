#include "output.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clunk/errors.hpp"
#include "clunk/util/number_text.hpp"
#include "column_names.hpp"
#include "progress.hpp"
#include "safe_file.hpp"

namespace clunk::cli {

std::string state_name(int s) { return s > 0 ? "+1" : s < 0 ? "-1" : "0"; }

nlohmann::json events_json(const Model& model, const std::vector<Event>& events) {
  nlohmann::json ev = nlohmann::json::array();
  for (const Event& e : events)
    ev.push_back({{"t", e.t_s}, {"element", model.element(e.element).name}, {"from", e.from}, {"to", e.to}});
  return ev;
}

nlohmann::json summary_json(const SolverSummary& s) {
  nlohmann::json j{{"solver", s.solver},
          {"termination", s.termination},
          {"segments", s.segments},
          {"events", s.events},
          {"configurations", s.configurations},
          {"evaluations", s.evaluations},
          {"root_iterations", s.root_iterations},
          {"scan_intervals", s.scan_intervals},
          {"max_condition", s.max_condition},
          {"wall_time_s", s.wall_time_s}};
  if (s.unresolved_tangencies > 0) j["unresolved_tangencies"] = s.unresolved_tangencies;  // only when it happened
  return j;
}

nlohmann::json modes_json(const Model& model, const Configuration& config, const ModalAnalysis& m) {
  nlohmann::json j;
  j["configuration"] = model.describe(config);
  j["inertias"] = nlohmann::json::array();
  for (const Inertia& in : model.inertias()) j["inertias"].push_back(in.name);
  j["undamped_hz"] = nlohmann::json::array();
  j["undamped_shapes"] = nlohmann::json::array();
  for (const UndampedMode& u : m.undamped) {
    j["undamped_hz"].push_back(u.f_Hz);
    j["undamped_shapes"].push_back(std::vector<double>(u.shape.data(), u.shape.data() + u.shape.size()));
  }
  j["damped"] = nlohmann::json::array();
  for (const DampedMode& d : m.damped) {
    std::vector<double> re, im;
    for (Eigen::Index i = 0; i < d.shape.size(); ++i) {
      re.push_back(d.shape(i).real());
      im.push_back(d.shape(i).imag());
    }
    j["damped"].push_back({{"hz", d.f_n_Hz},
                           {"damped_hz", d.f_d_Hz},
                           {"zeta", d.zeta},
                           {"oscillatory", d.oscillatory},
                           {"lambda_re", d.lambda.real()},
                           {"lambda_im", d.lambda.imag()},
                           {"shape_re", re},
                           {"shape_im", im}});
  }
  return j;
}

std::vector<double> sample_times(double t0, double t1, double rate) {
  if (!(std::isfinite(t0) && std::isfinite(t1) && t0 <= t1))
    throw InputError("time", "t_begin/t_end", "must be finite with t_begin <= t_end");
  if (!(std::isfinite(rate) && rate > 0.0)) throw InputError("--rate", "rate", "must be a finite positive number");
  if (!((t1 - t0) * rate < kMaxSamples))
    throw InputError("--rate", "rate", "gives more than " + number_text(kMaxSamples) + " samples over [" + number_text(t0) +
                                           ", " + number_text(t1) + "] s");
  const double limit = t1 * (t1 >= 0.0 ? 1.0 + 1e-15 : 1.0 - 1e-15);  // the last grid point may round past t1
  std::vector<double> times{t0};
  for (long long k = 1;; ++k) {
    const double t = t0 + static_cast<double>(k) / rate;
    if (t > limit) break;
    const double sample = std::min(t, t1);
    if (sample > times.back()) {
      times.push_back(sample);
    } else if (times.back() == t1) {
      break;
    } else {
      throw InputError("--rate", "rate", "1/rate = " + number_text(1.0 / rate) + " s is below the resolution of time at t = " +
                                             number_text(t) + " s");
    }
  }
  if (t1 - times.back() > 1e-12) times.push_back(t1);
  return times;
}

void write_solution_csv(const std::string& path, bool force, const Solution& sol, double rate, const std::string& comment_lines,
                        bool progress) {
  write_states_csv(
      path, force, sol.model(), sol.t_begin(), sol.t_end(), rate, [&](double t) { return sol.state(t); },
      [&](double t, const State&) { return sol.configuration(t); }, [&](double t) { return sol.torque(t); }, comment_lines, progress);
}

void write_states_csv(const std::string& path, bool force, const Model& m, double t0, double t1, double rate,
                      const std::function<State(double)>& state,
                      const std::function<Configuration(double, const State&)>& config,
                      const std::function<Eigen::VectorXd(double)>& torque, const std::string& comment_lines,
                      bool progress) {
  const std::vector<double> times = sample_times(t0, t1, rate);
  ProgressBar bar(progress && times.size() >= kProgressRows, "rows");
  AtomicFile file(path, force);
  std::ostringstream out;  // rows are formatted here and handed to the file in chunks of about 64 KiB
  out.precision(17);
  const auto flush = [&] {
    if (!out) throw OutputError(path, "formatting failed");
    file.write(out.str());
    out.str("");
  };
  out << comment_lines << "t_s";
  for (const Inertia& in : m.inertias()) out << ',' << column::theta(in.name);
  for (const Inertia& in : m.inertias()) out << ',' << column::omega(in.name);
  for (const Inertia& in : m.inertias()) out << ',' << column::alpha(in.name);
  for (const Element& el : m.elements()) out << ',' << column::psi(el.name);
  for (const Element& el : m.elements()) out << ',' << column::torque(el.name);
  for (const Inertia& in : m.inertias()) out << ',' << column::external_torque(in.name);
  out << '\n';
  for (std::size_t row = 0; row < times.size(); ++row) {
    const double t = times[row];
    const State s = state(t);
    const Configuration c = config(t, s);
    const Eigen::VectorXd Te = torque(t);
    out << t;
    for (Eigen::Index i = 0; i < s.theta_rad.size(); ++i) out << ',' << s.theta_rad(i);
    for (Eigen::Index i = 0; i < s.omega_rad_s.size(); ++i) out << ',' << s.omega_rad_s(i);
    for (Eigen::Index i = 0; i < s.alpha_rad_s2.size(); ++i) out << ',' << s.alpha_rad_s2(i);
    for (int e = 0; e < m.n_elements(); ++e) out << ',' << m.twist(e, s.theta_rad);
    for (int e = 0; e < m.n_elements(); ++e) {
      const std::int8_t st = c.state[static_cast<std::size_t>(e)];
      out << ',' << m.element_torque(e, st, s.theta_rad, s.omega_rad_s);
    }
    for (Eigen::Index i = 0; i < Te.size(); ++i) out << ',' << Te(i);
    out << '\n';
    if (out.tellp() > std::streamoff{1} << 16) flush(), bar(row + 1, times.size());
  }
  bar(times.size(), times.size());
  flush();
  file.commit();
}

}  // namespace clunk::cli
