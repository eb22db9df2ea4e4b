// Output of the open-question studies (`clunk study zero-crossing`, `clunk study clearance-location`):
// text summaries, JSON, CSV and figures, shared by the command and any report that includes them.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "clunk/studies/clearance_location.hpp"
#include "clunk/studies/zero_crossing.hpp"
#include "io/output_dir.hpp"

namespace clunk::cli {

/// The settings the zero-crossing map ran with (for the JSON and the text).
struct ZeroCrossingRun {
  std::string scene, element, body;
  int mode = 1;
  double ta_s = 0.0;
  nlohmann::json provenance;  ///< provenance_json of the scene (the JSON's `provenance`, the CSVs' comment lines)
};

nlohmann::json zero_crossing_json(const ZeroCrossingRun& run, const ZeroCrossingMap& map, bool with_cases);
std::string zero_crossing_text(const ZeroCrossingRun& run, const ZeroCrossingMap& map);
/// zero_crossing.json, cases.csv, phase_bins.csv and per direction the severity-against-phase figure and
/// the heat maps (PNG and SVG, gnuplot run when `plots`).
void add_zero_crossing_outputs(OutputDir& out, const ZeroCrossingRun& run, const ZeroCrossingMap& map, bool plots);

struct ClearanceLocationRun {
  std::string scene, body;
  nlohmann::json provenance;  ///< as ZeroCrossingRun's
};

nlohmann::json clearance_location_json(const ClearanceLocationRun& run, const Model& model, const ClearanceLocationResult& r,
                                       bool with_cases);
std::string clearance_location_text(const ClearanceLocationRun& run, const ClearanceLocationResult& r);
/// clearance_location.json, ranking.csv, cases.csv and the ranking figure.
void add_clearance_location_outputs(OutputDir& out, const ClearanceLocationRun& run, const Model& model,
                                    const ClearanceLocationResult& r, bool plots);

/// The `clunk paper` report's section on the open questions (tools/report/open_questions_report.cpp): a reduced
/// zero-crossing map (tip-out; tip-in is its mirror) and the clearance-location ranking, as markdown text.
std::string open_questions_section(const Scene& scene, int threads);

}  // namespace clunk::cli
