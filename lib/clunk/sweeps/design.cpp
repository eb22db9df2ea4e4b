// Sweep designs: grid, random, Latin hypercube, CSV of cases; shards.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <set>

#include "clunk/errors.hpp"
#include "clunk/scene/parameters.hpp"
#include "clunk/sweeps/sweep.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/util/read_file.hpp"

namespace clunk {
namespace {

double number_or_throw(std::string_view text, const std::string& source, const std::string& field) {
  double v = 0.0;
  std::string why;
  if (!parse_number_text(text, v, why)) throw InputError(source, field, "'" + std::string(text) + "' " + why);
  return v;
}

// Splits "PATH=REST" at the first '='.
std::pair<std::string, std::string_view> split_spec(std::string_view spec, const std::string& flag,
                                                    const char* form) {
  const auto eq = spec.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 == spec.size())
    throw InputError(flag, std::string(spec), std::string("expected ") + form);
  return {std::string(spec.substr(0, eq)), spec.substr(eq + 1)};
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t at = 0;
  while (true) {
    const auto p = s.find(sep, at);
    out.push_back(s.substr(at, p == std::string_view::npos ? std::string_view::npos : p - at));
    if (p == std::string_view::npos) return out;
    at = p + 1;
  }
}

// Uniform double in [0, 1) from the top 53 bits of one 64-bit draw.
double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

// Uniform integer in [0, m) by rejection (no modulo bias), m >= 1.
std::uint64_t uniform_below(std::mt19937_64& g, std::uint64_t m) {
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % m;
  while (true) {
    const std::uint64_t x = g();
    if (x < limit) return x % m;
  }
}

// The checked, empty design of a sampled design: the paths, samples x ranges zeros.
Design sampled_design(const std::vector<SampleRange>& ranges, std::size_t samples) {
  if (ranges.empty()) throw InputError("design", "ranges", "needs at least one PATH=a:b");
  if (samples == 0) throw InputError("--samples", "0", "must be at least 1");
  if (samples > kMaxDesignCases)
    throw InputError("--samples", std::to_string(samples), "more than the " + std::to_string(kMaxDesignCases) +
                                                               " cases a design may hold");
  std::set<std::string> seen;
  for (const SampleRange& r : ranges)
    if (!seen.insert(r.path).second) throw InputError("design", r.path, "is given twice");
  Design d;
  for (const SampleRange& r : ranges) d.paths.push_back(r.path);
  d.cases.assign(samples, std::vector<double>(ranges.size()));
  return d;
}

// A header name holds no byte order mark and no control character (they would be invisible in messages).
void check_header_name(std::string_view name, const std::string& source, const std::string& where) {
  if (name.find("\xEF\xBB\xBF") != std::string_view::npos)
    throw InputError(source, where, "a header name holds a UTF-8 byte order mark (U+FEFF)");
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    if (u >= 0x20 && u != 0x7F) continue;
    char code[8];
    std::snprintf(code, sizeof code, "0x%02X", u);
    throw InputError(source, where, std::string("a header name holds the control character ") + code);
  }
}

}  // namespace

GridAxis parse_grid_axis(std::string_view spec, const std::string& flag) {
  auto [path, rest] = split_spec(spec, flag, "PATH=a:b:n or PATH=v1,v2,...");
  GridAxis axis{path, {}};
  if (rest.find(':') != std::string_view::npos) {
    const auto parts = split(rest, ':');
    if (parts.size() != 3) throw InputError(flag, std::string(spec), "expected PATH=a:b:n");
    const double a = number_or_throw(parts[0], flag, path + " (a)");
    const double b = number_or_throw(parts[1], flag, path + " (b)");
    const double n = number_or_throw(parts[2], flag, path + " (n)");
    if (!(n >= 1.0 && n == std::floor(n))) throw InputError(flag, path + " (n)", "must be a whole number >= 1");
    if (n > static_cast<double>(kMaxDesignCases))  // before the values are made
      throw InputError(flag, path + " (n)", "more than the " + std::to_string(kMaxDesignCases) + " cases a design may hold");
    const auto count = static_cast<std::size_t>(n);
    if (count == 1 && a != b) throw InputError(flag, path + " (n)", "one value needs a == b");
    // Interior points rounded to 15 significant digits, so that 0.0004:0.0012:3 gives 0.0008 as typed.
    for (std::size_t i = 0; i < count; ++i) {
      if (i == 0 || i + 1 == count) {
        axis.values.push_back(i == 0 ? a : b);
        continue;
      }
      const double v = a + (b - a) * static_cast<double>(i) / static_cast<double>(count - 1);
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.15g", v);
      axis.values.push_back(std::strtod(buf, nullptr));
    }
  } else {
    for (std::string_view item : split(rest, ','))
      axis.values.push_back(number_or_throw(item, flag, path));
  }
  return axis;
}

SampleRange parse_sample_range(std::string_view spec, const std::string& flag) {
  auto [path, rest] = split_spec(spec, flag, "PATH=a:b");
  const auto parts = split(rest, ':');
  if (parts.size() != 2) throw InputError(flag, std::string(spec), "expected PATH=a:b");
  SampleRange r{path, number_or_throw(parts[0], flag, path + " (a)"), number_or_throw(parts[1], flag, path + " (b)")};
  if (!(r.lo < r.hi)) throw InputError(flag, path, "needs a < b");
  return r;
}

Design grid_design(const std::vector<GridAxis>& axes) {
  if (axes.empty()) throw InputError("design", "grid", "needs at least one axis");
  Design d;
  std::size_t n = 1;
  for (const GridAxis& a : axes) {
    if (std::find(d.paths.begin(), d.paths.end(), a.path) != d.paths.end())
      throw InputError("design", a.path, "is given twice");
    if (a.values.empty()) throw InputError("design", a.path, "has no values");
    d.paths.push_back(a.path);
    if (n > kMaxDesignCases / a.values.size())  // the design is held in memory
      throw InputError("design", "grid", "more than the " + std::to_string(kMaxDesignCases) + " cases a design may hold");
    n *= a.values.size();
  }
  d.cases.resize(n, std::vector<double>(axes.size()));
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t rem = i;
    for (std::size_t p = axes.size(); p-- > 0;) {
      d.cases[i][p] = axes[p].values[rem % axes[p].values.size()];
      rem /= axes[p].values.size();
    }
  }
  return d;
}

Design random_design(const std::vector<SampleRange>& ranges, std::size_t samples, std::uint64_t seed) {
  Design d = sampled_design(ranges, samples);
  std::mt19937_64 g(seed);
  for (std::size_t s = 0; s < samples; ++s)
    for (std::size_t p = 0; p < ranges.size(); ++p)
      d.cases[s][p] = ranges[p].lo + (ranges[p].hi - ranges[p].lo) * uniform01(g);
  return d;
}

Design lhs_design(const std::vector<SampleRange>& ranges, std::size_t samples, std::uint64_t seed) {
  Design d = sampled_design(ranges, samples);
  std::mt19937_64 g(seed);
  std::vector<std::size_t> perm(samples);
  const double n = static_cast<double>(samples);
  for (std::size_t p = 0; p < ranges.size(); ++p) {
    for (std::size_t s = 0; s < samples; ++s) perm[s] = s;
    for (std::size_t i = samples; i-- > 1;) std::swap(perm[i], perm[uniform_below(g, i + 1)]);
    for (std::size_t s = 0; s < samples; ++s)
      d.cases[s][p] = ranges[p].lo + (ranges[p].hi - ranges[p].lo) * ((static_cast<double>(perm[s]) + uniform01(g)) / n);
  }
  return d;
}

Design parse_design_csv(std::string_view text, const std::string& source) {
  Design d;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte order mark
  std::size_t line_no = 0, at = 0;
  while (at < text.size()) {
    auto end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(at, end - at);
    at = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line.front() == '#') continue;  // blank and comment lines
    const auto cells = split(line, ',');
    const std::string where = "line " + std::to_string(line_no);
    if (d.paths.empty()) {
      for (std::string_view c : cells) {
        if (c.empty()) throw InputError(source, where, "empty column name in the header");
        check_header_name(c, source, where);
        if (std::find(d.paths.begin(), d.paths.end(), c) != d.paths.end())
          throw InputError(source, std::string(c), "is given twice in the header");
        d.paths.emplace_back(c);
      }
      continue;
    }
    if (d.cases.size() == kMaxDesignCases)
      throw InputError(source, where, "more than the " + std::to_string(kMaxDesignCases) + " cases a design may hold");
    if (cells.size() != d.paths.size())
      throw InputError(source, where, std::to_string(cells.size()) + " values for " + std::to_string(d.paths.size()) + " columns");
    std::vector<double> row;
    for (std::size_t p = 0; p < cells.size(); ++p) row.push_back(number_or_throw(cells[p], source, where + ", " + d.paths[p]));
    d.cases.push_back(std::move(row));
  }
  if (d.paths.empty()) throw InputError(source, "header", "the file is empty (expected a header of parameter paths)");
  if (d.cases.empty()) throw InputError(source, "cases", "no case after the header");
  return d;
}

Design load_design_csv(const std::string& path) {
  const auto text = read_whole_file(path);
  if (!text) throw InputError(path, "file", "cannot be read");
  return parse_design_csv(*text, path);
}

void validate_design(const Scene& scene, const Design& design, const std::string& source) {
  if (design.paths.empty() || design.cases.empty()) throw InputError(source, "design", "has no cases");
  const auto valid = parameter_paths(scene);
  for (std::size_t p = 0; p < design.paths.size(); ++p) {
    const std::string& path = design.paths[p];
    if (std::find(valid.begin(), valid.end(), path) == valid.end())
      throw InputError(source, path, "is not a parameter path of the scene (valid: " + compact_paths(valid) + ")");
    std::vector<double> values;
    values.reserve(design.size());
    for (const auto& c : design.cases) values.push_back(c[p]);
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    if (values.size() > kValidatedValues) {  // the ends and an even spread between them
      std::vector<double> some;
      for (std::size_t k = 0; k < kValidatedValues; ++k) some.push_back(values[k * (values.size() - 1) / (kValidatedValues - 1)]);
      values = std::move(some);
    }
    for (double v : values) {
      try {
        (void)with_parameters(scene, {{path, v}});
      } catch (const InputError& e) {
        throw InputError(source, path, shortest_number_text(v) + ": " + e.reason());
      }
    }
  }
}

Shard parse_shard(std::string_view spec, const std::string& flag) {
  const auto parts = split(spec, '/');
  const auto whole = [&](std::string_view t) -> std::size_t {
    if (t.empty() || t.size() > 9 || !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw InputError(flag, std::string(spec), "expected i/N with whole numbers, 0 <= i < N");
    return static_cast<std::size_t>(std::stoul(std::string(t)));
  };
  if (parts.size() != 2) throw InputError(flag, std::string(spec), "expected i/N with whole numbers, 0 <= i < N");
  Shard s{whole(parts[0]), whole(parts[1])};
  if (s.count == 0 || s.index >= s.count)
    throw InputError(flag, std::string(spec), "needs 0 <= i < N (shards are numbered 0 to N-1)");
  return s;
}

std::size_t shard_size(std::size_t n, const Shard& s) { return n > s.index ? (n - s.index + s.count - 1) / s.count : 0; }

}  // namespace clunk
