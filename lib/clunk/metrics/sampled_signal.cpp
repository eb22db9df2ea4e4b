#include "clunk/metrics/sampled_signal.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "clunk/errors.hpp"

namespace clunk {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
  }
  return out;
}

double interp(const SampledSignal& s, double t) {
  const auto it = std::lower_bound(s.t_s.begin(), s.t_s.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - s.t_s.begin());
  if (i == 0) return s.value.front();
  if (i >= s.t_s.size()) return s.value.back();
  const double u = (t - s.t_s[i - 1]) / (s.t_s[i] - s.t_s[i - 1]);
  return s.value[i - 1] + u * (s.value[i] - s.value[i - 1]);
}

}  // namespace

SampledSignal read_signal_csv(const std::string& path, const std::string& tcol, const std::string& vcol) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "file", "cannot be opened");
  return parse_signal_csv(in, path, tcol, vcol);
}

SampledSignal parse_signal_csv(std::istream& in, const std::string& path, const std::string& tcol, const std::string& vcol) {
  std::string line;
  if (!std::getline(in, line)) throw InputError(path, "row 1", "no header line");
  const std::vector<std::string> head = split(line);
  const auto find = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) throw InputError(path, "header", "no column '" + name + "'");
    return static_cast<std::size_t>(it - head.begin());
  };
  const std::size_t it = find(tcol), iv = find(vcol);
  SampledSignal s;
  s.name = vcol;
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    const std::string where = "row " + std::to_string(row);
    if (cells.size() <= std::max(it, iv)) throw InputError(path, where, "has " + std::to_string(cells.size()) + " columns, fewer than the header");
    double t = 0.0, v = 0.0;
    const auto parse = [&](const std::string& c, const std::string& col, double& out) {
      std::size_t pos = 0;
      try {
        out = std::stod(c, &pos);
      } catch (const std::exception&) {
        pos = 0;
      }
      if (pos == 0 || pos != c.size() || !std::isfinite(out))
        throw InputError(path, where, "column " + col + " is not a finite number: '" + c + "'");
    };
    parse(cells[it], tcol, t);
    parse(cells[iv], vcol, v);
    if (!s.t_s.empty() && !(t > s.t_s.back()))
      throw InputError(path, where, "time must increase (" + cells[it] + " after " + std::to_string(s.t_s.back()) + ")");
    s.t_s.push_back(t);
    s.value.push_back(v);
  }
  if (s.t_s.size() < 2) throw InputError(path, "data", "needs at least two samples");
  return s;
}

SampledMetrics sampled_metrics(const SampledSignal& s, double tp, const Window& w, const std::string& source) {
  const double T = w.tw1_s + w.tw2_s;
  std::ostringstream at;
  at << "window at t = " << tp;
  if (tp < s.t_s.front() || tp + T > s.t_s.back()) throw InputError(source, at.str(), "leaves the record");
  std::vector<double> t{tp};
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    if (s.t_s[i] > tp && s.t_s[i] < tp + T) t.push_back(s.t_s[i]);
  if (t.size() < 8) throw InputError(source, at.str(), "holds only " + std::to_string(t.size() - 1) + " samples (at least 7 needed)");
  t.push_back(tp + w.tw1_s);
  t.push_back(tp + T);
  std::sort(t.begin(), t.end());
  SampledMetrics m;
  m.t_p_s = tp;
  m.samples = t.size() - 3;
  double integral = 0.0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    // At the window corner tp + tw1 the weight is continuous (1 = e^0), so no special care is needed.
    const double a = interp(s, t[i]) * w.weight(t[i] - tp), b = interp(s, t[i + 1]) * w.weight(t[i + 1] - tp);
    integral += 0.5 * (a * a + b * b) * (t[i + 1] - t[i]);
  }
  m.Q7 = integral / T;
  m.Q7star = std::sqrt(m.Q7);
  double lo = interp(s, tp), hi = lo;
  for (double x : t)
    if (x <= tp + w.tw1_s) {
      lo = std::min(lo, interp(s, x));
      hi = std::max(hi, interp(s, x));
    }
  m.peak_to_peak = hi - lo;
  // First extremum after tp: first sign change of the sample differences.
  const double v0 = interp(s, tp);
  int dir = 0;
  double prev = v0;
  m.rise = 0.0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double v = interp(s, t[i]);
    const int d = v > prev ? 1 : v < prev ? -1 : 0;
    if (dir == 0) dir = d;
    else if (d != 0 && d != dir) break;
    m.rise = v - v0;
    prev = v;
  }
  return m;
}

std::vector<double> detect_impacts(const SampledSignal& s, const Window& w, double threshold) {
  double vmax = 0.0;
  for (double v : s.value) vmax = std::max(vmax, std::abs(v));
  std::vector<double> out;
  const double level = threshold * vmax, hold = w.tw1_s + w.tw2_s;
  for (std::size_t i = 0; i < s.value.size(); ++i)
    if (std::abs(s.value[i]) >= level && vmax > 0.0 && (out.empty() || s.t_s[i] >= out.back() + hold)) out.push_back(s.t_s[i]);
  return out;
}

}  // namespace clunk
