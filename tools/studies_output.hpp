// Tables, JSON and figures of the phase-plane and controlled-impact studies, shared by their commands and
// by `clunk paper`.
#pragma once

#include <nlohmann/json.hpp>
#include <functional>
#include <string>
#include <vector>

#include "clunk/solution/solution.hpp"
#include "clunk/studies/controlled_impact.hpp"
#include "output_dir.hpp"

namespace clunk::cli {

nlohmann::json controlled_json(const std::vector<ControlledResult>& rows, double half_clearance_rad);
std::string controlled_table(const std::vector<ControlledResult>& rows, double half_clearance_rad);
/// fig15 (phase planes of every case) and fig16 (psi_hat against psi_ddot(0)), with CSV data.
void add_controlled_figures(OutputDir& out, const Scene& scene, const std::vector<ControlledResult>& rows,
                            const ControlledOptions& opt);
/// prefix.csv (t, psi, psi_dot), prefix_points.csv (c-h, psi_hat of each labelled impact) and the figure
/// prefix.png/.svg with the clearance band; returns a text summary of the points.
std::string add_phase_plane(OutputDir& out, const Solution& sol, int element, double t0_s, double t1_s,
                            const std::string& prefix);
/// One panel of a stacked time-history figure: a label and the plotted quantity (one or more curves).
struct Panel {
  std::string ylabel;
  std::vector<std::string> curves;   ///< curve titles (the legend)
  std::vector<std::string> columns;  ///< their CSV columns, named by the scheme of column_names.hpp
  std::function<std::vector<double>(const State&, double)> values;
};
/// name.csv (t and every curve) and name.png/.svg, the panels stacked over [t0, t1] sampled at n points.
void add_time_plot(OutputDir& out, const std::string& name, const std::string& title, const std::function<State(double)>& state,
                   double t0_s, double t1_s, int n, const std::vector<Panel>& panels);
/// A gnuplot preamble for PNG or SVG output of the given size.
std::string gnuplot_terminal(const std::string& ext, int width, int height);

}  // namespace clunk::cli
