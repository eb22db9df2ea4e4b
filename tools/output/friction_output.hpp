// Outputs of `clunk study friction` (lib/clunk/studies/friction.hpp): JSON, CSV, the figure.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "clunk/studies/friction.hpp"
#include "io/output_dir.hpp"

namespace clunk::cli {

nlohmann::json friction_study_json(const FrictionStudy& study, const nlohmann::json& provenance);
/// The summary table printed on the terminal.
std::string friction_study_text(const FrictionStudy& study);
/// friction.json, friction.csv (provenance as `#` lines), friction.dat and the figure friction.{png,svg}.
void add_friction_study_outputs(OutputDir& out, const FrictionStudy& study, const nlohmann::json& provenance, bool plots);

}  // namespace clunk::cli
