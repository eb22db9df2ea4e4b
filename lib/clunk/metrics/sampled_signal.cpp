#include "clunk/metrics/sampled_signal.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "clunk/errors.hpp"
#include "clunk/util/number_text.hpp"

namespace clunk {
namespace {

// The CSV dialect of read_signal_csv (see the header): RFC 4180 records, '#' comment lines, blank lines.
class CsvReader {
 public:
  CsvReader(std::string_view text, const std::string& source) : s_(text), source_(source) {
    if (s_.substr(0, 3) == "\xEF\xBB\xBF") s_.remove_prefix(3);  // a UTF-8 byte-order mark
  }

  struct Record {
    std::vector<std::string> fields;
    std::size_t line = 0;  ///< where the record starts
  };

  /// The next record, skipping comment and blank lines; false at the end of the text.
  bool next(Record& r) {
    while (pos_ < s_.size()) {  // at the start of a line
      if (s_[pos_] == '#') {
        const std::size_t nl = s_.find('\n', pos_);
        pos_ = nl == std::string_view::npos ? s_.size() : nl + 1;
      } else if (s_[pos_] == '\n') {
        ++pos_;
      } else if (s_.substr(pos_, 2) == "\r\n") {
        pos_ += 2;
      } else {
        break;
      }
      ++line_;
    }
    if (pos_ >= s_.size()) return false;
    r.line = line_;
    // The fields are filled in place: a long file reuses the strings of the record before, unallocated.
    std::size_t n = 0;
    while (true) {
      const std::size_t column = n + 1;
      if (n == r.fields.size()) r.fields.emplace_back();
      std::string& f = r.fields[n++];
      f.clear();
      const bool quoted = pos_ < s_.size() && s_[pos_] == '"';
      if (quoted) {
        const std::size_t opened = line_;
        ++pos_;
        while (true) {
          if (pos_ >= s_.size()) fail(opened, column, "quoted field is not closed");
          const char c = s_[pos_++];
          if (c == '"') {
            if (pos_ < s_.size() && s_[pos_] == '"') {
              f += '"';
              ++pos_;
            } else {
              break;
            }
          } else {
            if (c == '\n') ++line_;
            f += c;
          }
        }
      } else {
        std::size_t lo = pos_;
        while (pos_ < s_.size() && s_[pos_] != ',' && s_[pos_] != '\n' && s_[pos_] != '\r') {
          if (s_[pos_] == '"') fail(line_, column, "a quote inside an unquoted field (quote the whole field)");
          ++pos_;
        }
        const auto space = [](char c) { return c == ' ' || c == '\t'; };
        std::size_t hi = pos_;
        while (hi > lo && space(s_[hi - 1])) --hi;
        while (lo < hi && space(s_[lo])) ++lo;
        f.assign(s_.substr(lo, hi - lo));
      }
      const auto done = [&] {
        r.fields.resize(n);
        return true;
      };
      if (pos_ >= s_.size()) return done();
      const char c = s_[pos_];
      if (c == ',') {
        ++pos_;
      } else if (c == '\n' || s_.substr(pos_, 2) == "\r\n") {
        pos_ += c == '\n' ? 1 : 2;
        ++line_;
        return done();
      } else if (c == '\r') {
        fail(line_, column, "a carriage return not followed by a line feed (records end with LF or CRLF)");
      } else {
        fail(line_, column, "text after the closing quote");
      }
    }
  }

  [[noreturn]] void fail(std::size_t line, std::size_t column, const std::string& reason) const {
    throw InputError(source_, "line " + std::to_string(line) + ", column " + std::to_string(column), reason);
  }

 private:
  std::string_view s_;
  const std::string& source_;
  std::size_t pos_ = 0, line_ = 1;
};

double interp(const SampledSignal& s, double t) {
  const auto it = std::lower_bound(s.t_s.begin(), s.t_s.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - s.t_s.begin());
  if (i == 0) return s.value.front();
  if (i >= s.t_s.size()) return s.value.back();
  const double u = (t - s.t_s[i - 1]) / (s.t_s[i] - s.t_s[i - 1]);
  const double a = s.value[i - 1], b = s.value[i];
  if (std::isfinite(b - a)) return a + u * (b - a);
  return (1.0 - u) * a + u * b;  // the difference overflows (values near the largest double)
}

}  // namespace

SampledSignal parse_signal_csv(std::string_view text, const std::string& source, const std::string& tcol,
                               const std::string& vcol) {
  CsvReader in(text, source);
  CsvReader::Record head;
  if (!in.next(head)) throw InputError(source, "header", "no header line (the file is empty or holds only comments)");
  const auto find = [&](const std::string& name) {
    const auto it = std::find(head.fields.begin(), head.fields.end(), name);
    if (it == head.fields.end()) throw InputError(source, "header", "no column '" + name + "'");
    const std::size_t i = static_cast<std::size_t>(it - head.fields.begin());
    const auto again = std::find(it + 1, head.fields.end(), name);
    if (again != head.fields.end())
      throw InputError(source, "header", "column '" + name + "' appears twice (columns " + std::to_string(i + 1) + " and " +
                                             std::to_string(again - head.fields.begin() + 1) + ")");
    return i;
  };
  const std::size_t it = find(tcol), iv = find(vcol);
  SampledSignal s;
  s.name = vcol;
  CsvReader::Record r;
  while (in.next(r)) {
    if (r.fields.size() != head.fields.size())
      in.fail(r.line, std::min(r.fields.size(), head.fields.size()) + 1,
              "the record has " + std::to_string(r.fields.size()) + " fields, the header " + std::to_string(head.fields.size()));
    const auto number = [&](std::size_t i) {
      double v = 0.0;
      std::string why;
      if (!parse_number_text(r.fields[i], v, why))
        in.fail(r.line, i + 1, "'" + head.fields[i] + "' value '" + r.fields[i] + "' " + why);
      return v;
    };
    const double t = number(it), v = number(iv);
    if (!s.t_s.empty() && !(t > s.t_s.back()))
      in.fail(r.line, it + 1, "time must increase (" + r.fields[it] + " after " + shortest_number_text(s.t_s.back()) + ")");
    s.t_s.push_back(t);
    s.value.push_back(v);
    s.line.push_back(r.line);
  }
  if (s.t_s.size() < 2) throw InputError(source, "data", "needs at least two samples");
  return s;
}

SampledSignal read_signal_csv(const std::string& path, const std::string& tcol, const std::string& vcol) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "file", "cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "file", "cannot be read");
  return parse_signal_csv(text.str(), path, tcol, vcol);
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
  // The squares are taken of v scaled by a power of two near 1 / max |v|. The scaling is exact, so the result
  // is the same bit for bit wherever the unscaled squares neither overflow nor underflow, and Q7* is right
  // for any finite signal; Q7 itself may still overflow (then NumericalError).
  double vmax = 0.0;
  for (double x : t) vmax = std::max(vmax, std::abs(interp(s, x)));
  const int e = vmax > 0.0 ? std::ilogb(vmax) : 0;
  double integral = 0.0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    // At the window corner tp + tw1 the weight is continuous (1 = e^0), so no special care is needed.
    const double a = std::ldexp(interp(s, t[i]), -e) * w.weight(t[i] - tp),
                 b = std::ldexp(interp(s, t[i + 1]), -e) * w.weight(t[i + 1] - tp);
    integral += 0.5 * (a * a + b * b) * (t[i + 1] - t[i]);
  }
  m.Q7 = std::ldexp(integral / T, 2 * e);
  m.Q7star = std::ldexp(std::sqrt(integral / T), e);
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
  const auto overflow = [&](const char* what) {
    throw NumericalError(source + ": " + at.str() + ": " + what + " overflows the largest double (values up to " +
                         shortest_number_text(vmax) + ")");
  };
  if (!std::isfinite(m.Q7)) overflow("Q7 (the windowed mean square)");
  if (!std::isfinite(m.peak_to_peak)) overflow("the peak-to-peak value");
  if (!std::isfinite(m.rise)) overflow("the rise");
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
