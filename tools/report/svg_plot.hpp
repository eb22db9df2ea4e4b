// Line plots as inline SVG text, for the self-contained HTML report (no gnuplot, no files to link).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace clunk::cli {

struct SvgSeries {
  std::string label;
  std::vector<double> x, y;
};

/// An SVG line chart: axes with ticks, one polyline per series (distinct colours, a legend), an optional
/// shaded band lo <= y <= hi (a clearance's +-delta/2). Non-finite points are skipped. Text is XML-escaped.
std::string svg_line_plot(const std::string& title, const std::string& xlabel, const std::string& ylabel,
                          const std::vector<SvgSeries>& series, std::optional<std::pair<double, double>> band = std::nullopt,
                          int width = 900, int height = 320);

/// `text` with &, <, >, " and ' escaped for XML and HTML, and a control character XML forbids (all below
/// U+0020 but tab and line breaks) shown as '?'.
std::string xml_escape(const std::string& text);

}  // namespace clunk::cli
