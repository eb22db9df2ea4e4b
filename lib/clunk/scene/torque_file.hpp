// Excitation type "file": a measured torque trace (a CSV file) as a piecewise-linear torque table.
//
// The trace is read with the strict CSV reader of sampled signals (parse_signal_csv: RFC 4180, finite
// decimal numbers, strictly increasing times, errors naming the line and column), from a regular file of at
// most kMaxTraceFileBytes, never through a shell. Its rows become the breakpoints of one TorqueChannel:
//  - "linear": T is linear between rows. A row is dropped when it lies on the chord between the rows kept
//    around it to within rounding (merge_collinear), so a straight stretch is one piece;
//  - "previous": each row's value holds until the next row's time, where T jumps (two breakpoints at one
//    time, the table's exact step); a row equal to the one before it adds no step.
// Rows beyond the run are dropped but for the last one at or before t_begin and the first at or after t_end.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "clunk/model/excitation.hpp"
#include "clunk/scene/scene.hpp"

namespace clunk {

/// The largest trace file read: 256 MiB (about 10^7 rows of two numbers).
inline constexpr std::uintmax_t kMaxTraceFileBytes = std::uintmax_t{256} << 20;

/// The file a scene's `file` names: itself when absolute, else taken from the directory of `scene_source`
/// (the working directory when the source names no directory, as an embedded or in-memory scene's).
std::filesystem::path trace_path(const std::string& file, const std::string& scene_source);

/// Reads the trace of `f` (a scene's "file" excitation at `field`, e.g. "excitation[2]"), sets f.sha256 to
/// the hash of its bytes and returns its breakpoints. InputError naming scene_source and field + ".file"
/// (".sha256" when the scene gives a hash the bytes do not have), the reason naming the trace file, its line
/// and column: a file that cannot be read, is not a regular file or is too large; the reader's errors (no
/// header, a missing column, a value that is not a finite number, a time that does not increase, fewer than
/// two rows); a trace that does not cover the run [t_begin, t_end]; a scaled value that overflows.
std::vector<Breakpoint> read_torque_trace(TorqueFileParameters& f, const std::string& scene_source, const std::string& field,
                                          double t_begin_s, double t_end_s);

/// Drops every row i (strictly increasing times) whose distance from the chord between the kept rows a
/// before it and e after it is at most its rounding bound, 4 eps (|T_a| + |T_i| + sigma_i (|t_a| + |t_i|)),
/// with sigma_i the larger |slope| of the two raw pieces at row i and eps the double's epsilon. One pass, O(n):
/// the chord slopes from a that pass every row since a form an interval, narrowed row by row.
std::vector<Breakpoint> merge_collinear(const std::vector<Breakpoint>& rows);

}  // namespace clunk
