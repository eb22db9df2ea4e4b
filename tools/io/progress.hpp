// Progress of long work on a terminal (stderr), quiet in pipes: a bar with the count done, the rate and
// the ETA for the sweep, the map and a long CSV, and one timed line per step for `clunk paper`.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace clunk::cli {

/// Whether stderr is a terminal (progress is shown only there).
bool progress_on_terminal();

/// "[#####.....] 12/45 cases  3.20/s  ETA 0:00:10" on stderr, redrawn at most ten times a second and
/// ended by a line break when done == total. Does nothing unless `on`.
class ProgressBar {
 public:
  ProgressBar(bool on, std::string unit);
  void operator()(std::size_t done, std::size_t total);

 private:
  bool on_, first_ = true;
  std::string unit_;
  std::size_t start_done_ = 0;
  std::chrono::steady_clock::time_point t0_, last_{};
};

/// "[  1.23 s] what" on stderr per step of a long command. Does nothing unless `on`.
class StepLog {
 public:
  explicit StepLog(bool on) : on_(on) {}
  void step(const std::string& what);

 private:
  bool on_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace clunk::cli
