// The report of a scene (doc/outputs.md, "clunk report"), shared by `clunk report` (any scene) and
// `clunk paper` (the paper's study, its numbers beside clunk's): sections, each its Markdown and its HTML,
// written as one self-contained report.html (inline SVG, HTML tables, no links) and report.md (the SVG
// figures as files beside it).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "clunk/maps/excitation_map.hpp"
#include "clunk/scene/scene.hpp"
#include "clunk/solution/solution.hpp"
#include "io/output_dir.hpp"

namespace clunk::cli {

/// A table rendered both ways. The cells are plain text; the columns flagged in `names` hold names from the
/// scene, which report.md escapes (markdown_text.hpp).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> names = {};
};

/// One section of a report: the same content as Markdown and as HTML.
struct Section {
  std::string md, html;
  void heading(const std::string& h);
  /// A paragraph of clunk's own text (no name from the scene in it).
  void text(const std::string& t);
  /// A paragraph naming something of the scene: `md` with the names escaped (md_escape), `plain` without.
  void text(const std::string& md, const std::string& plain);
  void table(const Table& t);
  /// An SVG figure: inline in the HTML, the file `file` beside report.md.
  void figure(OutputDir& out, const std::string& file, const std::string& svg);
  /// Markdown as clunk writes it (## headings, paragraphs, pipe tables, ``` blocks, **bold**, `code`, and
  /// images, which report.html names as files beside it since it links nothing), rendered to HTML too.
  void markdown(const std::string& md_text);
  void append(const Section& s) { md += s.md, html += s.html; }
};

/// The paper's modal targets (Section 2.3), for a column beside clunk's.
struct PaperModes {
  std::vector<double> f_Hz, zeta_percent;
};

/// Modes of the all-contact configuration; with `paper`, its values beside clunk's.
Section modes_section(const Scene& sc, const PaperModes* paper = nullptr,
                      std::size_t max_decomposition_bytes = SimulationOptions{}.max_decomposition_bytes);
/// The simulation of the scene's excitation: its first events, the twist of each clearance with its band and
/// the accelerations, as SVG figures named `prefix`_psi_ELEMENT.svg and `prefix`_alpha.svg.
Section simulation_section(OutputDir& out, const Scene& sc, const Solution& sol, const std::string& prefix = "report");
/// The phase plane [psi, psi_dot] of each clearance over t0 <= t <= t1 (default: the scene's span) with its
/// impact counts.
Section phase_section(OutputDir& out, const Scene& sc, const Solution& sol, std::optional<std::pair<double, double>> span = std::nullopt);
/// Whether the excitation map applies: a single ramp excitation and a clearance element.
bool map_applies(const Scene& sc);
/// The map's options for the scene (its metrics element and body, window, significance, solver options).
MapOptions report_map_options(const Scene& sc, int threads);
/// The excitation map: Q1 per case, Table 4. With `paper_table4` (map_markdown's), the paper's Table 4
/// beside clunk's. `r` null: a line saying that the map does not apply.
/// `left_out`: why a map that applies was not run (shown instead of the map); "" for the usual text.
Section map_section(const Scene& sc, const MapResult* r, const std::map<std::string, std::vector<std::string>>* paper_table4 = nullptr,
                    const std::string& left_out = "");
/// The provenance: a table and the effective scene text (the text its scene_sha256 is of).
Section provenance_section(const nlohmann::json& provenance);

/// report.md and report.html of `sections` under the title (plain text), with the intro (Markdown, its
/// names escaped) naming the scene.
void add_report(OutputDir& out, const std::string& title, const std::string& intro, const std::vector<Section>& sections);

}  // namespace clunk::cli
