#include "commands/cli_checks.hpp"

#include <cmath>

#include "clunk/errors.hpp"
#include "clunk/util/number_text.hpp"

namespace clunk::cli {

double strict_number(const std::string& flag, const std::string& text) {
  double v = 0.0;
  std::string why;
  if (!parse_number_text(text, v, why)) throw InputError(flag, "'" + text + "'", why);
  return v;
}

std::vector<double> strict_number_list(const std::string& flag, const std::string& text) {
  std::vector<double> v;
  std::size_t at = 0;
  while (true) {
    const std::size_t comma = text.find(',', at);
    v.push_back(strict_number(flag, text.substr(at, comma == std::string::npos ? std::string::npos : comma - at)));
    if (comma == std::string::npos) return v;
    at = comma + 1;
  }
}

CLI::Validator number_check(const std::string& constraint, std::function<bool(double)> ok) {
  return CLI::Validator(
      [constraint, ok](std::string& text) -> std::string {
        double v = 0.0;
        std::string why;
        if (!parse_number_text(text, v, why)) return "'" + text + "' " + why;
        if (ok && !ok(v)) return "'" + text + "' must be " + constraint;
        return std::string();
      },
      constraint.empty() ? "NUMBER" : "NUMBER " + constraint);
}

CLI::Validator positive_number() { return number_check("> 0", [](double v) { return v > 0.0; }); }
CLI::Validator finite_number() { return number_check(); }

CLI::Validator positive_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        // Decimal digits only: no sign, exponent, fraction or hex; at most 18 digits so that it fits any count.
        if (text.empty() || text.size() > 18 || text.find_first_not_of("0123456789") != std::string::npos)
          return "'" + text + "' is not a whole decimal number (digits only, at most 18)";
        if (text.find_first_not_of('0') == std::string::npos) return "'" + text + "' must be > 0";
        return std::string();
      },
      "INTEGER > 0");
}

CLI::Validator output_path() {
  return CLI::Validator([](std::string& text) { return text.empty() ? std::string("is empty: name the file or directory to write") : std::string(); },
                        "PATH");
}

void needs_flag(const CLI::App& app, const std::string& flag, bool applies, const std::string& other,
                const std::string& reason) {
  if (app.count(flag) > 0 && !applies)
    throw InputError("command line", flag, reason.find(other) == std::string::npos ? reason + " (" + other + ")" : reason);
}

void check_output_size(const std::string& flag, double rows, double columns, double max_bytes) {
  const double bytes = rows * columns * 24.0;
  if (bytes > max_bytes)
    throw InputError(flag, "output size",
                     "the CSV would be about " + shortest_number_text(std::round(bytes)) + " bytes (" + shortest_number_text(rows) +
                         " rows x " + shortest_number_text(columns) + " columns), above --max-output-bytes " +
                         shortest_number_text(max_bytes) + "; lower the rate or the span, or raise --max-output-bytes");
}

}  // namespace clunk::cli
