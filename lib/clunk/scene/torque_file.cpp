#include "clunk/scene/torque_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <optional>
#include <memory>
#include <limits>
#include <system_error>

#include "clunk/errors.hpp"
#include "clunk/metrics/sampled_signal.hpp"
#include "clunk/util/number_text.hpp"
#include "clunk/util/sha256.hpp"

namespace clunk {
namespace {

// The bytes of a regular file of at most kMaxTraceFileBytes; `fail` takes the reason. A device, a FIFO or
// a directory is refused before it is opened, so that no file name can make the read block or run forever.
template <class Fail>
std::string bounded_bytes(const std::filesystem::path& p, const Fail& fail) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(p, ec);
  if (ec || !std::filesystem::exists(st)) fail("cannot be opened (no such file)");
  if (!std::filesystem::is_regular_file(st)) fail("is not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(p, ec);
  const std::string too_large = "is larger than " + std::to_string(kMaxTraceFileBytes >> 20) + " MiB, the bound on a trace file";
  if (!ec && size > kMaxTraceFileBytes) fail(too_large);
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> in(std::fopen(p.c_str(), "rb"), &std::fclose);
  if (!in) fail("cannot be opened");
  // One byte more than the size reported, so that the end is seen by the first short read.
  std::string bytes(ec ? std::size_t{1} << 16 : static_cast<std::size_t>(size) + 1, '\0');
  std::size_t have = 0;
  while (true) {
    if (have == bytes.size()) {  // a file that grew, or reports no size
      if (have > kMaxTraceFileBytes) fail(too_large);
      bytes.resize(2 * have);
    }
    const std::size_t got = std::fread(bytes.data() + have, 1, bytes.size() - have, in.get());
    if (got == 0) break;
    have += got;
  }
  if (std::ferror(in.get())) fail("cannot be read");
  if (have > kMaxTraceFileBytes) fail(too_large);
  bytes.resize(have);
  return bytes;
}

// Rows k0..k1 of the trace: the last at or before t_begin to the first at or after t_end.
std::pair<std::size_t, std::size_t> rows_of_run(const std::vector<double>& t, double t_begin, double t_end) {
  const auto first_after = std::upper_bound(t.begin(), t.end(), t_begin);
  const auto first_at_end = std::lower_bound(t.begin(), t.end(), t_end);
  return {static_cast<std::size_t>(first_after - t.begin()) - 1, static_cast<std::size_t>(first_at_end - t.begin())};
}

}  // namespace

std::filesystem::path trace_path(const std::string& file, const std::string& scene_source) {
  const std::filesystem::path p(file);
  if (p.is_absolute()) return p;
  return std::filesystem::path(scene_source).parent_path() / p;
}

std::vector<Breakpoint> merge_collinear(const std::vector<Breakpoint>& p) {
  if (p.size() <= 2) return p;
  const double eps = std::numeric_limits<double>::epsilon(), inf = std::numeric_limits<double>::infinity();
  const auto slope = [&](std::size_t i, std::size_t j) { return (p[j].torque_N_m - p[i].torque_N_m) / (p[j].t_s - p[i].t_s); };
  std::vector<Breakpoint> out{p.front()};
  std::size_t a = 0;
  double lo = -inf, hi = inf;  // the slopes of chords from row a that pass every row after a within its bound
  for (std::size_t e = 1; e < p.size(); ++e) {
    const double s = slope(a, e);
    if (!(s >= lo && s <= hi)) {  // the chord a-e misses a row between them: row e-1 is kept
      a = e - 1;
      out.push_back(p[a]);
      lo = -inf;
      hi = inf;
    }
    if (e + 1 == p.size()) break;
    const double sigma = std::max(std::abs(slope(e - 1, e)), std::abs(slope(e, e + 1)));
    const double bound = 4.0 * eps *
                         (std::abs(p[a].torque_N_m) + std::abs(p[e].torque_N_m) + sigma * (std::abs(p[a].t_s) + std::abs(p[e].t_s)));
    const double dt = p[e].t_s - p[a].t_s, dT = p[e].torque_N_m - p[a].torque_N_m;
    lo = std::max(lo, (dT - bound) / dt);
    hi = std::min(hi, (dT + bound) / dt);
  }
  out.push_back(p.back());
  return out;
}

std::vector<Breakpoint> read_torque_trace(TorqueFileParameters& f, const std::string& scene_source, const std::string& field,
                                          double t_begin, double t_end) {
  const std::filesystem::path path = trace_path(f.file, scene_source);
  std::string name(1, '\'');  // (not "'" + ...: GCC 12's -Wrestrict misfires on it)
  name += path.string();
  name += '\'';
  const auto fail = [&](const std::string& reason) -> void { throw InputError(scene_source, field + ".file", name + " " + reason); };
  if (f.file.empty()) throw InputError(scene_source, field + ".file", "must not be empty");
  if (std::any_of(f.file.begin(), f.file.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7F; }))
    throw InputError(scene_source, field + ".file", "must not hold a control character");
  const std::string bytes = bounded_bytes(path, fail);
  // The hash on a thread of its own while the rows are read (it takes as long); a wrong hash is reported
  // before any error of the rows.
  std::future<std::string> hashing = std::async(std::launch::async, [&bytes] { return sha256_hex(bytes); });
  SampledSignal s;
  std::optional<InputError> bad_rows;
  try {
    s = parse_signal_csv(bytes, path.string(), f.time_column, f.torque_column);
  } catch (const InputError& e) {
    bad_rows = InputError(scene_source, field + ".file", name + " " + e.field() + ": " + e.reason());
  }
  const std::string hash = hashing.get();
  if (!f.sha256.empty() && f.sha256 != hash)
    throw InputError(scene_source, field + ".sha256",
                     "is " + f.sha256 + ", but " + name + " has SHA-256 " + hash + " (the trace is not the one the scene names)");
  f.sha256 = hash;
  if (bad_rows) throw *bad_rows;
  const auto at = [&](std::size_t k) { return name + " line " + std::to_string(s.line[k]) + ": '"; };
  if (s.t_s.front() > t_begin)
    throw InputError(scene_source, field + ".file", at(0) + f.time_column + "' starts at " + shortest_number_text(s.t_s.front()) +
                                                        " s, after the run's start t_begin = " + shortest_number_text(t_begin) +
                                                        " s (the trace must cover the run)");
  if (s.t_s.back() < t_end)
    throw InputError(scene_source, field + ".file", at(s.t_s.size() - 1) + f.time_column + "' ends at " +
                                                        shortest_number_text(s.t_s.back()) + " s, before the run's end t_end = " +
                                                        shortest_number_text(t_end) + " s (the trace must cover the run)");
  const auto [k0, k1] = rows_of_run(s.t_s, t_begin, t_end);
  std::vector<Breakpoint> rows;
  rows.reserve(k1 - k0 + 1);
  for (std::size_t k = k0; k <= k1; ++k) {
    const double T = f.scale * s.value[k] + f.offset_N_m;
    if (!std::isfinite(T))
      throw InputError(scene_source, field + ".file", at(k) + f.torque_column + "' value " + shortest_number_text(s.value[k]) +
                                                          " times scale plus offset is beyond the range of a double");
    rows.push_back({s.t_s[k], T});
  }
  if (!f.previous) return merge_collinear(rows);
  std::vector<Breakpoint> steps{rows.front()};
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (rows[k].torque_N_m != steps.back().torque_N_m) {
      steps.push_back({rows[k].t_s, steps.back().torque_N_m});
      steps.push_back(rows[k]);
    }
  return steps;
}

}  // namespace clunk
