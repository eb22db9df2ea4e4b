// Running one worker function on a pool of threads (the map and the sweeps: each worker takes cases from a
// shared atomic counter and stores results by case index, so the output does not depend on the count).
#pragma once

#include <functional>
#include <thread>
#include <vector>

namespace clunk {

/// Runs `worker` on `threads` threads, the calling thread one of them, and joins them (on every path). A
/// caller's callback between cases then also runs on the calling thread (the Python module looks for Ctrl-C
/// there: Python handles signals on its main thread only).
inline void run_workers(int threads, const std::function<void()>& worker) {
  std::vector<std::jthread> pool;  // joined when destroyed, also when the calling thread's worker throws
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
}

}  // namespace clunk
