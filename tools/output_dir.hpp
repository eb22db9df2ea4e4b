// An output directory written all at once: files are staged in a temporary directory (and rendered there
// by gnuplot), then moved into place. A failure before commit() leaves nothing behind; existing files are
// only replaced with `force`.
#pragma once

#include <string>
#include <vector>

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
  /// Moves every staged file into the directory.
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, staging_;
  bool force_;
  std::vector<std::string> files_;
};

/// Whether gnuplot is on PATH.
bool have_gnuplot();

}  // namespace clunk::cli
