// libFuzzer target: bytes -> the readers of `clunk sweep` resume and `clunk sweep merge`: the first byte
// picks a resume journal (of a one-path design, against a fixed fingerprint), a CSV table or a JSON-lines
// table. A table read is merged alone and with itself, and written back as CSV: reading that again must give
// the same bytes (the formats round-trip). InputError is the documented outcome; any other exception,
// crash, sanitizer report or a table that does not round-trip is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "clunk/errors.hpp"
#include "clunk/sweeps/sweep.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int kind = data[0] % 3;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (kind == 0) {
      static const auto columns = clunk::sweep_columns(clunk::Design{{"element.k23.clearance"}, {}});
      // the fingerprint of the seed journals in fuzz/corpus/sweep_table (a fixed text: no scene is built)
      const std::string fingerprint(64, '0');
      std::size_t valid = 0;
      const auto rows = clunk::parse_journal(text, columns, fingerprint, "fuzz.journal", &valid);
      if (valid > text.size()) __builtin_trap();
      for (const auto& [i, r] : rows)
        if (r.size() != columns.size()) __builtin_trap();
      return 0;
    }
    const std::string format = kind == 1 ? "csv" : "jsonl";
    const clunk::SweepTable t = clunk::parse_table(text, format, "fuzz." + format);
    try {
      (void)clunk::merge_tables({t}, {"a"});
      (void)clunk::merge_tables({t, t}, {"a", "b"});
    } catch (const clunk::InputError&) {
    }
    const std::string csv = clunk::format_table(t, "csv");
    if (clunk::format_table(clunk::parse_table(csv, "csv", "again.csv"), "csv") != csv) __builtin_trap();
  } catch (const clunk::InputError&) {
  }
  return 0;
}
