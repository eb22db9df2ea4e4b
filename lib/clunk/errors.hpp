// Error types of clunk.
//
// Two families, kept apart on purpose (as Pinocchio and Boost.Odeint do):
//  - InputError: the user's input is wrong (a scene field, a command-line value). The message names the
//    source (file), the field path and the reason, on one line.
//  - NumericalError: valid input met numerical trouble (a singular matrix, a non-finite value, an event
//    storm). Never silently turned into numbers.
#pragma once

#include <stdexcept>
#include <string>

namespace clunk {

class InputError : public std::invalid_argument {
 public:
  InputError(const std::string& source, const std::string& field, const std::string& reason)
      : std::invalid_argument(source + ": " + field + ": " + reason),
        source_(source), field_(field), reason_(reason) {}
  const std::string& source() const { return source_; }
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string source_, field_, reason_;
};

class NumericalError : public std::runtime_error {
 public:
  explicit NumericalError(const std::string& what) : std::runtime_error("numerical error: " + what) {}
};

}  // namespace clunk
