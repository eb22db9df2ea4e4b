// Running one worker function on a pool of threads (the map and the sweeps: each worker takes cases from a
// shared atomic counter and stores results by case index, so the output does not depend on the count).
#pragma once

#include <functional>
#include <thread>
#include <vector>

namespace clunk {

/// Runs `worker` on `threads` threads and joins them; with threads <= 1, in the calling thread.
inline void run_workers(int threads, const std::function<void()>& worker) {
  if (threads <= 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
}

}  // namespace clunk
