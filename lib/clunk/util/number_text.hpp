// A double as text with every digit that identifies it (17 significant digits): for error messages, where
// a rounded value would misreport what was read or computed. The shortest text that reads back as the same
// double (std::to_chars): for data files (CSV, .dat) and values echoed to the user. And the reverse,
// strictly: the whole text must be one finite decimal number.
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

/// Appends the shortest text that reads back (strtod, from_chars) as exactly `v`: std::to_chars's plain
/// shortest form, fixed or scientific, whichever is shorter (0.0008, 1e-09, 123.5, -0, 1e+22; nan, inf and
/// -inf for the non-finite). The number format of every real in clunk's CSV and .dat files.
inline void append_shortest(std::string& out, double v) {
  char buf[32];  // the longest shortest form, -2.2250738585072014e-308, has 24 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

/// append_shortest as a string (1e-09 rather than 1.0000000000000001e-09): for data files and for
/// messages that echo a value the user typed.
inline std::string shortest_number_text(double v) {
  std::string s;
  append_shortest(s, v);
  return s;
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
