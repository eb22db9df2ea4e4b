// Metrics on sampled (measured or simulated) signals (paper Section 5.2, Fig. 11).
//
// A signal is a table of (t, v) with strictly increasing, possibly non-uniform times. At an impact instant
// t_p the windowed mean square (eq 17-18) is integrated by the trapezoidal rule over the samples of (v w)^2,
// with the linearly interpolated signal inserted at t_p, t_p + tw1 and t_p + tw1 + tw2 (second order in the
// sample spacing). Also reported: the peak-to-peak value within the step window [t_p, t_p + tw1] (a Q6-style
// measure) and the rise from t_p to the signal's first extremum after it (Q4/Q5-style).
//
// Automatic impact detection: an impact is the first sample at which |v| exceeds `threshold` (default 0.3)
// times max |v| over the record, at least tw1 + tw2 after the previous detected impact (one window's
// hold-off, so the ringing of one impact is not counted again). The detected instant lags the true contact
// by the rise time to the threshold.
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "clunk/metrics/impulse_metrics.hpp"

namespace clunk {

struct SampledSignal {
  std::vector<double> t_s;
  std::vector<double> value;
  std::string name;
  std::vector<std::size_t> line;  ///< where each sample's record starts in the file (1-based), for messages
};

/// Reads two columns (by header name) of a CSV file. The dialect, exactly:
///  - records end with LF or CRLF (a lone CR is an error); fields are separated by ',';
///  - RFC 4180 quoting: a field that starts with '"' runs to the next lone '"', may hold commas, line
///    breaks and '""' (one quote); after the closing quote comes ',' or the end of the record; a '"' inside
///    an unquoted field is an error; spaces and tabs around an unquoted field are ignored;
///  - a line that starts with '#' is a comment and a blank line is skipped (both only between records);
///    a UTF-8 byte-order mark at the start is skipped;
///  - the first record is the header: column names, the two asked for present exactly once;
///  - every other record has as many fields as the header; the two columns hold finite decimal numbers
///    (sign, digits, point, exponent: no hex, nan, inf or trailing text), times strictly increasing.
/// Throws InputError "FILE: line L, column C: reason" (L the line where the record starts, C 1-based).
SampledSignal read_signal_csv(const std::string& path, const std::string& time_column, const std::string& value_column);
/// The same on text in memory; `source` names it in messages.
SampledSignal parse_signal_csv(std::string_view text, const std::string& source, const std::string& time_column,
                               const std::string& value_column);

struct SampledMetrics {
  double t_p_s = 0.0;
  double Q7 = 0.0, Q7star = 0.0;
  double peak_to_peak = 0.0;  ///< within [t_p, t_p + tw1]
  double rise = 0.0;          ///< v(first extremum after t_p) - v(t_p)
  std::size_t samples = 0;    ///< samples inside the window
};

/// Metrics at t_p. Throws InputError if the window leaves the record or holds fewer than 8 samples, and
/// NumericalError if a result overflows (Q7 of values near 1e155 and above: Q7* is computed scaled).
SampledMetrics sampled_metrics(const SampledSignal& s, double t_p_s, const Window& w, const std::string& source = "signal");

/// Impact instants by the threshold rule above.
std::vector<double> detect_impacts(const SampledSignal& s, const Window& w, double threshold = 0.3);

}  // namespace clunk
