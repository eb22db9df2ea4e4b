// Output helpers for the command-line tool: atomic files, JSON and CSV of solutions.
#pragma once

#include <nlohmann/json.hpp>
#include <functional>
#include <string>

#include "clunk/model/modal.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solution/solution.hpp"

namespace clunk::cli {

/// Writes `content` to `path` through a temporary file and a rename, so that no half-written file is
/// ever left behind. Refuses to replace an existing file unless `force`. Throws InputError.
void write_file_atomic(const std::string& path, const std::string& content, bool force);

std::string state_name(int s);
nlohmann::json events_json(const Model& model, const std::vector<Event>& events);
nlohmann::json summary_json(const SolverSummary& s);
nlohmann::json modes_json(const Model& model, const Configuration& config, const ModalAnalysis& m);

/// Samples a solution at `rate_Hz` (and at its end): theta, theta_dot, theta_ddot of every inertia, psi and
/// torque of every element and the external torque, with a header naming columns and units.
std::string solution_csv(const Solution& sol, double rate_Hz);
/// The same columns from any state function (used for the BDF's interpolated output).
std::string states_csv(const Model& m, double t0_s, double t1_s, double rate_Hz, const std::function<State(double)>& state,
                       const std::function<Configuration(double, const State&)>& config,
                       const std::function<Eigen::VectorXd(double)>& torque);

}  // namespace clunk::cli
