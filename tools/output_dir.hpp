// An output directory written all at once: files are staged in a private temporary directory (and
// rendered there by gnuplot, run without a shell), then moved into place. A failure before commit() leaves
// nothing behind, and so does SIGINT or SIGTERM; every target is checked before any is replaced, existing
// regular files are only replaced with `force`, and links and special files never (see safe_file.hpp).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "safe_file.hpp"

namespace clunk::cli {

class OutputDir {
 public:
  OutputDir(std::string path, bool force);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  void add(const std::string& name, const std::string& content);
  /// Runs gnuplot on a staged script; the files it writes must be listed in `outputs`.
  void gnuplot(const std::string& script_name, const std::vector<std::string>& outputs);
  /// Checks every target, then moves every staged file into the directory.
  void commit();
  const std::string& path() const { return path_; }

 private:
  void stage(const std::string& name);  // checks the target, registers the staged path for cleanup
  std::string path_, staging_;
  bool force_;
  std::vector<std::string> files_;
  SignalCleanup staging_cleanup_;
  std::vector<SignalCleanup> file_cleanups_;
};

/// The absolute path of `program` found on PATH (an executable regular file), searched without a shell.
std::optional<std::string> find_program(const std::string& program);

/// Whether gnuplot is on PATH.
bool have_gnuplot();

/// `text` as a gnuplot single-quoted string literal, data and never a command: a quote is doubled, and
/// control characters (a newline would end the command) and backquotes are replaced by '?'.
std::string gnuplot_string(std::string_view text);

}  // namespace clunk::cli
