// The `clunk paper` report's section on the paper's open questions: kept apart from
// paper_command.cpp so that the report's structure and this section change independently.
#include <sstream>

#include "clunk/analysis.hpp"
#include "clunk/maps/excitation_map.hpp"
#include "output/open_questions_output.hpp"

namespace clunk::cli {

std::string open_questions_section(const Scene& sc, int threads) {
  std::ostringstream rep;
  rep << "## The open questions (Sections 5.4 and 7), beyond the paper\n\n"
         "The full studies and their written findings: doc/open-questions.md (`clunk study zero-crossing`, "
         "`clunk study clearance-location`). Here a reduced zero-crossing map: tip-out, |Tm| = 40:120:5, "
         "r = 1/1.4 ... 1.4 (8), ramp time 5 ... 100 ms (11); tip-in is its exact mirror.\n\n";
  const Model& m = *sc.model;
  if (!sc.ramp || sc.excitation.channels().size() != 1 || m.clearance_elements().empty()) {
    rep << "(not run: the scene needs a single ramp excitation and a clearance)\n\n";
    return rep.str();
  }
  ZeroCrossingGrid g;
  const auto lin = [](double a, double b, int n) {
    std::vector<double> v;
    for (int i = 0; i < n; ++i) v.push_back(a + (b - a) * i / (n - 1));
    return v;
  };
  g.Tm_N_m = lin(40.0, 120.0, 5);
  g.ratios = lin(1.0 / 1.4, 1.4, 8);
  g.ramp_times_s = lin(0.005, 0.1, 11);
  g.tip_in = false;
  ZeroCrossingOptions zo;
  const AnalysisOptions an = analysis_options(sc);
  zo.element = an.impacts.element;
  const Element& el = m.element(zo.element);
  zo.metrics.body = an.metrics.body;
  zo.metrics.window = an.metrics.window;
  zo.impacts.min_depth_fraction = an.impacts.min_depth_fraction;
  zo.threads = threads;
  const ZeroCrossingMap zc = run_zero_crossing_map(sc, g, zo);
  const ZeroCrossingRun zr{sc.source, el.name, m.inertias()[static_cast<std::size_t>(zo.metrics.body)].name, 1, sc.ramp->ta_s, nlohmann::json()};
  rep << "```\n" << zero_crossing_text(zr, zc) << "```\n\n";

  ClearanceLocationOptions co;
  co.delta_rad = el.clearance_rad;
  co.second_delta_rad = el.clearance_rad;
  co.body = zo.metrics.body;
  co.window = zo.metrics.window;
  co.min_depth_fraction = zo.impacts.min_depth_fraction;
  co.grid = sc.map_Tm_N_m.empty() ? paper_map_grid() : MapGrid{sc.map_Tm_N_m, sc.map_ratios};
  co.threads = threads;
  const ClearanceLocationResult cl = run_clearance_location(sc, co);
  rep << "Where the clearance sits: the same delta at each element and every pair, each the map of Section 5.1:\n\n```\n"
      << clearance_location_text({sc.source, zr.body, nlohmann::json()}, cl) << "```\n\n";
  return rep.str();
}

}  // namespace clunk::cli
