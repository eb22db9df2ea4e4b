// Tables, JSON and figures of the phase-plane and controlled-impact studies, shared by their commands and
// by `clunk paper`.
#pragma once

#include <nlohmann/json.hpp>
#include <functional>
#include <string>
#include <vector>

#include "clunk/solution/solution.hpp"
#include "clunk/studies/controlled_impact.hpp"
#include "io/output_dir.hpp"

namespace clunk::cli {

/// The name a figure title gives a scene: its name, else its source.
std::string scene_label(const Scene& scene);
/// Whether a controlled-impact run is the paper's Table 5: the embedded paper scene unchanged (its TOML,
/// scene_to_toml, equals the embedded one's), Table 5's cases, the default element and velocity. Only then
/// are the paper's values printed and overlaid.
bool is_paper_table5(const Scene& scene, const std::vector<ControlledCase>& cases, const ControlledOptions& opt);
nlohmann::json controlled_json(const std::vector<ControlledResult>& rows, double half_clearance_rad);
/// The table; with `paper`, Table 5's values in brackets beside clunk's, with the digits the paper prints.
std::string controlled_table(const std::vector<ControlledResult>& rows, double half_clearance_rad, bool paper);
/// fig15 (phase planes of every case) and fig16 (psi_hat against psi_ddot(0)), with CSV data; with `paper`
/// the titles say "Fig. 15/16" and fig16 overlays Table 5's psi_hat (fig16_paper.csv).
void add_controlled_figures(OutputDir& out, const Scene& scene, const std::vector<ControlledResult>& rows,
                            const ControlledOptions& opt, bool paper);
/// prefix.csv (t, psi, psi_dot), prefix_points.csv (c-h, psi_hat of each labelled impact) and the figure
/// prefix.png/.svg with the clearance band, titled `title`; returns a text summary of the points.
std::string add_phase_plane(OutputDir& out, const Solution& sol, int element, double t0_s, double t1_s,
                            const std::string& prefix, const std::string& title);
/// One panel of a stacked time-history figure: a label and the plotted quantity (one or more curves).
struct Panel {
  std::string ylabel;
  std::vector<std::string> curves;   ///< curve titles (the legend)
  std::vector<std::string> columns;  ///< their CSV columns, named by the scheme of column_names.hpp
  std::function<std::vector<double>(const State&, double)> values;
  double band_half_width = 0.0;      ///< > 0: a shaded band |y| < this (a clearance's +-delta/2)
};
/// name.csv (t and every curve) and name.png/.svg, the panels stacked over [t0, t1] sampled at n points.
void add_time_plot(OutputDir& out, const std::string& name, const std::string& title, const std::function<State(double)>& state,
                   double t0_s, double t1_s, int n, const std::vector<Panel>& panels);
/// A gnuplot preamble for PNG or SVG output of the given size.
std::string gnuplot_terminal(const std::string& ext, int width, int height);

}  // namespace clunk::cli
