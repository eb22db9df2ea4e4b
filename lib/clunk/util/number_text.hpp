// A double as text with every digit that identifies it (17 significant digits): for error messages and
// data files, where a rounded value would misreport what was read or computed. And the reverse, strictly:
// the whole text must be one finite decimal number.
#pragma once

#include <charconv>
#include <cmath>
#include <sstream>
#include <string>
#include <string_view>

namespace clunk {

inline std::string number_text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

/// The shortest text that reads back as `v` (1e-09 rather than 1.0000000000000001e-09): for messages that
/// echo a value the user typed.
inline std::string shortest_number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// Parses the whole of `text` as a finite decimal double (an optional sign, digits, point, exponent; no
/// spaces, hex, nan or inf) into `value`. On failure returns false and sets `why` ("is not a number", "must
/// be finite", "is out of the range of double").
inline bool parse_number_text(std::string_view text, double& value, std::string& why) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const bool plus = first != last && *first == '+';  // from_chars takes '-' but not '+'
  if (plus) ++first;
  const auto [end, ec] = first == last || (plus && *first == '-') ? std::from_chars_result{first, std::errc::invalid_argument}
                                       : std::from_chars(first, last, value, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) why = "is out of the range of double";
  else if (ec != std::errc() || end != last) why = "is not a number";
  else if (!std::isfinite(value)) why = "must be finite";
  else return true;
  return false;
}

}  // namespace clunk
