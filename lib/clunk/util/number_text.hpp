// A double as text with every digit that identifies it (17 significant digits): for error messages and
// data files, where a rounded value would misreport what was read or computed.
#pragma once

#include <sstream>
#include <string>

namespace clunk {

inline std::string number_text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

}  // namespace clunk
