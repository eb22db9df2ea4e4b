// libFuzzer target: bytes -> a sweep design, as `clunk sweep` reads one: the first byte picks the kind
// (a CSV of cases, --grid specs, --lhs or --random ranges with a sample count and seed from the next bytes),
// the rest is the text (specs one per line). A design of at most 64 cases is then validated against the
// paper scene and fingerprinted. InputError is the documented outcome; any other exception, crash,
// sanitizer report, a slow input or a large allocation (a design is bounded by kMaxDesignCases) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "clunk/errors.hpp"
#include "clunk/sweeps/sweep.hpp"

namespace {

std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> out;
  while (!text.empty()) {
    const auto end = text.find('\n');
    out.push_back(text.substr(0, end));
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return out;
}

clunk::Design design_of(const std::uint8_t* data, std::size_t size) {
  const int kind = data[0] % 4;
  std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (kind == 0) return clunk::parse_design_csv(text, "fuzz.csv");
  if (kind == 1) {
    std::vector<clunk::GridAxis> axes;
    for (std::string_view l : lines_of(text)) axes.push_back(clunk::parse_grid_axis(l, "--grid"));
    return clunk::grid_design(axes);
  }
  // sampled: two bytes of sample count (at most 65535), one of seed, then the ranges
  if (text.size() < 3) throw clunk::InputError("fuzz", "bytes", "too short");
  const std::size_t samples = static_cast<std::uint8_t>(text[0]) | std::size_t{static_cast<std::uint8_t>(text[1])} << 8;
  const std::uint64_t seed = static_cast<std::uint8_t>(text[2]);
  std::vector<clunk::SampleRange> ranges;
  for (std::string_view l : lines_of(text.substr(3))) ranges.push_back(clunk::parse_sample_range(l, "--lhs"));
  return kind == 2 ? clunk::lhs_design(ranges, samples, seed) : clunk::random_design(ranges, samples, seed);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const clunk::Scene scene = clunk::paper_scene();
  try {
    const clunk::Design d = design_of(data, size);
    for (const auto& c : d.cases)
      if (c.size() != d.paths.size()) __builtin_trap();  // every case has a value per path
    if (d.size() > clunk::kMaxDesignCases) __builtin_trap();
    if (d.size() <= 64) {
      clunk::validate_design(scene, d, "fuzz");
      (void)clunk::design_fingerprint(scene, d);
    }
  } catch (const clunk::InputError&) {
  }
  return 0;
}
