// The progress bar of the long commands (sweep, study) on stderr: cases done, rate, ETA; redrawn at most ten
// times a second; off unless asked for (the commands turn it on only when stderr is a terminal).
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace clunk::cli {

class ProgressBar {
 public:
  explicit ProgressBar(bool on) : on_(on), t0_(std::chrono::steady_clock::now()) {}
  void operator()(std::size_t done, std::size_t total) {
    if (!on_) return;
    if (first_) start_done_ = done, first_ = false;
    const auto now = std::chrono::steady_clock::now();
    if (done != total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double s = std::chrono::duration<double>(now - t0_).count();
    const double rate = s > 0.0 ? static_cast<double>(done - start_done_) / s : 0.0;
    const int width = 30;
    const int fill = total ? static_cast<int>(width * static_cast<double>(done) / static_cast<double>(total)) : width;
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar.resize(width, '.');
    char eta[32] = "--";
    if (rate > 0.0) {
      const long r = static_cast<long>(static_cast<double>(total - done) / rate + 0.5);
      std::snprintf(eta, sizeof eta, "%ld:%02ld:%02ld", r / 3600, r / 60 % 60, r % 60);
    }
    std::fprintf(stderr, "\r[%s] %zu/%zu cases  %.2f/s  ETA %s   ", bar.c_str(), done, total, rate, eta);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool on_, first_ = true;
  std::size_t start_done_ = 0;
  std::chrono::steady_clock::time_point t0_, last_{};
};

}  // namespace clunk::cli
