// An output directory written all at once: files are staged in a private temporary directory (and
// rendered there by gnuplot, run without a shell), then moved into place. A failure before commit() leaves
// nothing behind, and so does a signal that ends the process (safe_file.hpp); every target is checked
// before any is replaced, existing regular files are only replaced with `force`, and links and special
// files never (see safe_file.hpp).
//
// Data first, figures after: gnuplot() only queues a figure; commit() renders the queue once every data
// file is staged. Each figure is read back once rendered (figure_check.hpp: gnuplot exits 0 after a failed
// write, leaving a cut file), and one that is not whole has failed. A figure that fails does not cost the
// data: the data, the scripts and every figure that rendered are moved in, and then FigureError lists each
// failed figure with gnuplot's reason (exit code 4, doc/outputs.md). A failed figure's target is left absent (an older file there is removed when `force`
// allows replacing it), so no figure from an earlier run sits beside new data.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/safe_file.hpp"

namespace clunk::cli {

class OutputDir {
 public:
  OutputDir(std::string path, bool force);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Stages a file. A CSV or .dat file gets the provenance comment lines (set_provenance) at its head.
  void add(const std::string& name, const std::string& content);
  /// The provenance block (provenance.hpp) for the CSV and .dat files added from now on.
  void set_provenance(std::string comment_lines) { provenance_ = std::move(comment_lines); }
  /// Queues gnuplot on a staged script, run by commit() after every data file; the files it writes must be
  /// listed in `outputs`. InputError at once if gnuplot is not on PATH.
  void gnuplot(const std::string& script_name, const std::vector<std::string>& outputs);
  /// Renders the queued figures, checks every target, then moves every staged file (and every figure that
  /// rendered) into the directory. Throws FigureError afterwards if a figure failed.
  void commit();
  const std::string& path() const { return path_; }

 private:
  void stage(const std::string& name);  // checks the target, registers the staged path for cleanup
  struct Figure {
    std::string script;
    std::vector<std::string> outputs;
  };
  /// Renders one queued figure; returns the reason it failed, or an empty string.
  std::string render(const Figure& figure);
  std::string path_, staging_;
  bool force_;
  std::vector<std::string> files_;
  std::vector<Figure> figures_;
  std::string provenance_;
  SignalCleanup staging_cleanup_;
  std::vector<SignalCleanup> file_cleanups_;
};

/// Some figures could not be rendered, but every data file was written: exit code 4. The message lists
/// each failed figure as "DIR/NAME: gnuplot: REASON", separated by "; ".
class FigureError : public std::runtime_error {
 public:
  explicit FigureError(const std::string& what) : std::runtime_error(what) {}
};

/// The absolute path of `program` found on PATH (an executable regular file), searched without a shell.
std::optional<std::string> find_program(const std::string& program);

/// Whether gnuplot is on PATH.
bool have_gnuplot();

/// `text` as a gnuplot single-quoted string literal, data and never a command: a quote is doubled, and
/// control characters (a newline would end the command) and backquotes are replaced by '?'.
std::string gnuplot_string(std::string_view text);

}  // namespace clunk::cli
