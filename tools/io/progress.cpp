#include "io/progress.hpp"

#include <cstdio>
#include <unistd.h>

namespace clunk::cli {

bool progress_on_terminal() { return ::isatty(2) == 1; }

ProgressBar::ProgressBar(bool on, std::string unit) : on_(on), unit_(std::move(unit)), t0_(std::chrono::steady_clock::now()) {}

void ProgressBar::operator()(std::size_t done, std::size_t total) {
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
  std::fprintf(stderr, "\r[%s] %zu/%zu %s  %.2f/s  ETA %s   ", bar.c_str(), done, total, unit_.c_str(), rate, eta);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

void StepLog::step(const std::string& what) {
  if (!on_) return;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  std::fprintf(stderr, "[%6.2f s] %s\n", t, what.c_str());
  std::fflush(stderr);
}

}  // namespace clunk::cli
