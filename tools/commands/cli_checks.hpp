// Strict command-line values, shared by every subcommand.
//
// Every numeric flag goes through `number_check`: the whole text must be a decimal number (no trailing
// junk such as "0.08xyz", no hex), finite (no nan, inf) and within the flag's range; otherwise CLI11 reports
// `--flag: reason` and clunk exits with 2. Flags that only apply together with another one are checked by
// `needs_flag`, so that an inapplicable or conflicting flag is an error naming both, never silently ignored.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace clunk::cli {

/// `text` as a finite double; throws InputError(flag, text, reason) if it is not exactly one.
double strict_number(const std::string& flag, const std::string& text);

/// Comma-separated numbers, each as strict_number (an empty item is an error).
std::vector<double> strict_number_list(const std::string& flag, const std::string& text);

/// A CLI11 check: a strict finite number satisfying `ok`, described by `constraint` (e.g. "> 0").
CLI::Validator number_check(const std::string& constraint = "", std::function<bool(double)> ok = nullptr);
CLI::Validator positive_number();
CLI::Validator finite_number();
/// A CLI11 check: a whole decimal number > 0 (digits only, at most 18 of them).
CLI::Validator positive_integer();

/// A CLI11 check for an output path: not empty (an empty path would silently write nothing).
CLI::Validator output_path();

/// Throws InputError ("command line: FLAG: REASON") when `flag` was given on `app` but `applies` is false;
/// `other`, the option it depends on, is appended in parentheses unless `reason` names it.
void needs_flag(const CLI::App& app, const std::string& flag, bool applies, const std::string& other,
                const std::string& reason);

/// Default cap of `--max-output-bytes`: 1 GiB.
inline constexpr double kDefaultMaxOutputBytes = 1073741824.0;

/// Throws InputError naming `flag` when `rows` x `columns` CSV values (about 24 bytes each at 17 digits)
/// would exceed `max_bytes` (the `--max-output-bytes` limit).
void check_output_size(const std::string& flag, double rows, double columns, double max_bytes);

}  // namespace clunk::cli
