// libFuzzer target: bytes -> parse_signal_csv (time column t_s, value column the header's last one), then
// impact detection and the windowed metrics at every detected impact. InputError and NumericalError (a metric
// that overflows a double) are the documented outcomes; any other exception, crash or sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "clunk/errors.hpp"
#include "clunk/metrics/sampled_signal.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string column = text.substr(0, text.find('\n'));
  column = column.substr(column.rfind(',') + 1);
  while (!column.empty() && (column.back() == '\r' || column.back() == ' ')) column.pop_back();
  while (!column.empty() && column.front() == ' ') column.erase(column.begin());
  try {
    const clunk::SampledSignal s = clunk::parse_signal_csv(text, "fuzz.csv", "t_s", column);
    const clunk::Window w{};
    for (double tp : clunk::detect_impacts(s, w)) {
      try {
        (void)clunk::sampled_metrics(s, tp, w, "fuzz.csv");
      } catch (const clunk::InputError&) {
      } catch (const clunk::NumericalError&) {  // Q7 or the peaks overflow a double: reported, not a finding
      }
    }
  } catch (const clunk::InputError&) {
  }
  return 0;
}
