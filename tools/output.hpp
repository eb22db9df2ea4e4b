// Output helpers for the command-line tool: JSON and CSV of solutions.
#pragma once

#include <nlohmann/json.hpp>
#include <functional>
#include <string>
#include <vector>

#include "clunk/metrics/impulse_metrics.hpp"
#include "clunk/model/modal.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solution/solution.hpp"

namespace clunk::cli {

/// An event's state: a piece label ("+1", "0", "-1") or, for a friction event, "slip+", "stick", "slip-".
std::string state_name(int s, bool friction = false);
nlohmann::json events_json(const Model& model, const std::vector<Event>& events);
nlohmann::json summary_json(const SolverSummary& s);
nlohmann::json modes_json(const Model& model, const Configuration& config, const ModalAnalysis& m);
/// Q2-Q7 and Q7* of one impact with their units (column_names.hpp: Q2_J ... Q7star_rad_s2), the times of
/// the Q4 and Q5 peaks (t_peak_Q4_s, t_peak_Q5_s) and whether a window cut them short (interrupted_Q4 ...).
nlohmann::json impact_metrics_json(const ImpactMetrics& m);

/// The sample times of a CSV: t0, t0 + 1/rate, t0 + 2/rate, ... up to t1, then t1 itself if the grid missed
/// it. Never empty and strictly increasing. Throws InputError if t0 > t1 or either is not finite, if the
/// rate is not finite and positive, if there would be more than kMaxSamples, or if 1/rate is below the
/// resolution of a double at these times (so the list could never end).
std::vector<double> sample_times(double t0_s, double t1_s, double rate_Hz);
inline constexpr double kMaxSamples = 1e7;
/// A CSV of at least this many rows shows a progress bar on a terminal.
inline constexpr std::size_t kProgressRows = 100000;

/// Writes a solution sampled at `rate_Hz` (and at its end) to `path`: theta, theta_dot, theta_ddot of every
/// inertia, psi and torque of every element and the external torque, with a header naming columns and
/// units. Rows are streamed to a temporary beside `path` that is renamed into place only when every write
/// and the close succeeded (AtomicFile); throws InputError for a bad target or rate, OutputError for I/O
/// trouble, and leaves no file then.
/// The columns of a sampled time history (the scheme of column_names.hpp): t_s, theta, omega, alpha of every
/// inertia, psi and torque of every element, Te of every inertia; and one row of values.
std::vector<std::string> sample_columns(const Model& m);
std::vector<double> sample_values(const Model& m, double t_s, const State& s, const Configuration& c, const Eigen::VectorXd& Te);

/// The samples of write_states_csv and the events as one HDF5 file (doc/outputs.md, "HDF5"): groups
/// /samples (one float64 dataset per column) and /events (t_s, element, from, to), the provenance as root
/// attributes. Built in memory, then written through AtomicFile.
void write_states_hdf5(const std::string& path, bool force, const Model& m, double t0_s, double t1_s, double rate_Hz,
                       const std::function<State(double)>& state,
                       const std::function<Configuration(double, const State&)>& config,
                       const std::function<Eigen::VectorXd(double)>& torque, const std::vector<Event>& events,
                       const nlohmann::json& provenance);

/// `comment_lines` (provenance_comment_lines) are written first.
/// `progress`: a bar of the rows written on stderr (progress.hpp), for a long CSV on a terminal.
void write_solution_csv(const std::string& path, bool force, const Solution& sol, double rate_Hz,
                        const std::string& comment_lines = "", bool progress = false);
/// The same columns from any state function (used for the BDF's interpolated output).
void write_states_csv(const std::string& path, bool force, const Model& m, double t0_s, double t1_s, double rate_Hz,
                      const std::function<State(double)>& state,
                      const std::function<Configuration(double, const State&)>& config,
                      const std::function<Eigen::VectorXd(double)>& torque, const std::string& comment_lines = "",
                      bool progress = false);

}  // namespace clunk::cli
