// Output helpers for the command-line tool: JSON and CSV of solutions.
#pragma once

#include <nlohmann/json.hpp>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/metrics/nvh.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solution/solution.hpp"
#include "output/column_names.hpp"

namespace clunk::cli {

/// An event's state: a piece label ("+1", "0", "-1") or, for a friction event, "slip+", "stick", "slip-".
std::string state_name(int s, bool friction = false);
/// One event as JSON: t_s, element, from, to, and friction (true) for a friction event.
nlohmann::json event_json(const Model& model, const Event& e);

/// A JSON object written member by member, byte for byte as nlohmann::json's dump(2) writes the whole
/// object, so that a large member (the events of a long run) is never built as one document. Members must
/// come in nlohmann::json's order (sorted by key): logic_error otherwise. end() writes the closing brace
/// and a newline.
class JsonObjectStream {
 public:
  explicit JsonObjectStream(std::ostream& out) : out_(out) {}
  void member(const std::string& key, const nlohmann::json& value);
  /// A member whose value is an array of `n` elements, `element(i)` computed as each is written.
  void array_member(const std::string& key, std::size_t n, const std::function<nlohmann::json(std::size_t)>& element);
  /// The same, each element given as its text already laid out two levels deep (as an element of this
  /// object's array: json_text(element, 2) with every line break followed by four spaces).
  void array_text_member(const std::string& key, std::size_t n, const std::function<const std::string&(std::size_t)>& element);
  void end();

 private:
  void key(const std::string& k);
  std::ostream& out_;
  std::string last_key_;
  bool first_ = true;
};
nlohmann::json summary_json(const SolverSummary& s);
/// The NVH outputs of a run (nvh_summary, and vehicle_extremes for the scene's [vehicle] if any), keyed as
/// doc/outputs.md ("NVH outputs").
nlohmann::json nvh_json(const Solution& sol, const std::optional<VehicleSettings>& vehicle);
nlohmann::json modes_json(const Model& model, const Configuration& config, const ModalAnalysis& m);
/// Q2-Q7 and Q7* of one impact with their units (column_names.hpp: Q2_J ... Q7star_rad_s2), the times of
/// the Q4 and Q5 peaks (t_peak_Q4_s, t_peak_Q5_s) and whether a window cut them short (interrupted_Q4 ...):
/// f(key, double) or f(key, bool) for each, in that order. The one list of these keys.
template <class F>
void visit_impact_metrics(const ImpactMetrics& m, F&& f) {
  namespace col = column;
  f(col::kQ2, m.Q2);
  f(col::kQ3, m.Q3);
  f(col::kQ4, m.Q4);
  f(col::kQ5, m.Q5);
  f(col::kQ6, m.Q6);
  f(col::kQ7, m.Q7);
  f(col::kQ7star, m.Q7star);
  f("t_peak_Q4_s", m.t_peak_Q4_s);
  f("t_peak_Q5_s", m.t_peak_Q5_s);
  f("interrupted_Q4", m.interrupted_Q4);
  f("interrupted_Q5", m.interrupted_Q5);
  f("interrupted_Q6", m.interrupted_Q6);
}
/// visit_impact_metrics's members as a JSON object.
nlohmann::json impact_metrics_json(const ImpactMetrics& m);

/// The sample times of a CSV, one at a time (so in fixed memory): t0, t0 + 1/rate, t0 + 2/rate, ... up to
/// t1, then t1 itself if the grid missed it. Never empty and strictly increasing. The constructor throws
/// InputError if t0 > t1 or either is not finite, if the rate is not finite and positive, if there would be
/// more than kMaxSamples, or if 1/rate is below the resolution of a double at these times (so the list
/// could never end): it walks the whole list once, so that nothing fails later.
class SampleTimes {
 public:
  SampleTimes(double t0_s, double t1_s, double rate_Hz);
  /// How many times there are.
  std::size_t size() const { return size_; }
  /// The next time into *t; false (and *t untouched) after the last.
  bool next(double* t);

 private:
  double t0_, t1_, rate_, limit_, last_ = 0.0;
  long long k_ = 0;
  bool grid_done_ = false, done_ = false;
  std::size_t size_ = 0;
};
inline constexpr double kMaxSamples = 1e7;
/// A CSV of at least this many rows shows a progress bar on a terminal.
inline constexpr std::size_t kProgressRows = 100000;

/// The columns of a sampled time history (the scheme of column_names.hpp): t_s, theta, omega, alpha of every
/// inertia, psi and the whole torque (spring + damper + friction) of every element, Te of every inertia,
/// then the friction part of the torque of every friction element, the state of every nonlinear element
/// and the friction state of every friction element (integers); and one row of values, `friction_N_m`
/// holding the friction torque of each friction element (Model::friction_elements order).
std::vector<std::string> sample_columns(const Model& m);
/// How many of the columns, from the first, are reals (the rest are integer codes).
std::size_t sample_real_columns(const Model& m);
std::vector<double> sample_values(const Model& m, double t_s, const State& s, const Configuration& c, const Eigen::VectorXd& Te,
                                  const std::vector<double>& friction_N_m);
/// The friction torque of element e at t (N m, Trajectory::friction_torque); may be empty for a model
/// without friction.
using FrictionTorque = std::function<double(int, double)>;

/// The samples of write_states_csv and the events as one HDF5 file (doc/outputs.md, "HDF5"): groups
/// /samples (one float64 dataset per column) and /events (t_s, element, from, to), the provenance as root
/// attributes. Written as it is computed (Hdf5Writer) to a temporary that is renamed into place when it is
/// complete (AtomicFile), in memory that does not grow with the file.
void write_states_hdf5(const std::string& path, bool force, const Model& m, double t0_s, double t1_s, double rate_Hz,
                       const std::function<State(double)>& state,
                       const std::function<Configuration(double, const State&)>& config,
                       const std::function<Eigen::VectorXd(double)>& torque, const FrictionTorque& friction,
                       const std::vector<Event>& events, const nlohmann::json& provenance);
/// The same of a solver's result (the exact solver's or the BDF's).
void write_trajectory_hdf5(const std::string& path, bool force, const Trajectory& tr, double rate_Hz,
                           const nlohmann::json& provenance);

/// Writes a solution sampled at `rate_Hz` (and at its end) to `path`: theta, theta_dot, theta_ddot of every
/// inertia, psi and torque of every element and the external torque, with a header naming columns and
/// units; every real in the shortest form that reads back as the same double (append_shortest). Rows are
/// streamed as they are computed, through a fixed buffer, to a temporary beside `path` that is renamed
/// into place only when every write and the close succeeded (AtomicFile); throws InputError for a bad
/// target or rate, OutputError for I/O trouble, and leaves no file then.
/// `comment_lines` (provenance_comment_lines) are written first.
/// `progress`: a bar of the rows written on stderr (progress.hpp), for a long CSV on a terminal.
void write_solution_csv(const std::string& path, bool force, const Trajectory& tr, double rate_Hz,
                        const std::string& comment_lines = "", bool progress = false);
/// The same columns from any state function (`friction` may be empty only for a model without friction).
void write_states_csv(const std::string& path, bool force, const Model& m, double t0_s, double t1_s, double rate_Hz,
                      const std::function<State(double)>& state,
                      const std::function<Configuration(double, const State&)>& config,
                      const std::function<Eigen::VectorXd(double)>& torque, const FrictionTorque& friction = {},
                      const std::string& comment_lines = "", bool progress = false);

}  // namespace clunk::cli
