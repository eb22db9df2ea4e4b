// Running cases on a pool of threads (the map, the studies and the sweeps): each thread takes case indices
// from a shared counter and the caller stores results by index, so the output does not depend on the count.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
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

/// Calls body(i, state) once for each i in [0, n), on min(threads, n) threads (the calling thread one of
/// them). Each thread first makes its own state with make_state() (a workspace: the threads share nothing
/// but what the body shares itself). After each body, after(i) runs under one lock, on whichever thread: the
/// progress callback and any bookkeeping that must be serial. The first exception of a body, of after or
/// of make_state stops every thread from taking another index (the cases in progress finish), and is
/// rethrown here once all have stopped; after() is not called once one was thrown.
template <class MakeState, class Body, class After>
void parallel_for(std::size_t n, int threads, MakeState&& make_state, Body&& body, After&& after) {
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr failure;
  const int count = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), std::max<std::size_t>(n, 1)));
  run_workers(count, [&] {
    try {
      auto state = make_state();
      for (std::size_t i = next++; i < n; i = next++) {
        body(i, state);
        const std::lock_guard<std::mutex> lock(mutex);
        if (failure) return;
        after(i);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
      next = n;
    }
  });
  if (failure) std::rethrow_exception(failure);
}

/// parallel_for without a per-thread state: body(i).
template <class Body, class After>
void parallel_for(std::size_t n, int threads, Body&& body, After&& after) {
  parallel_for(n, threads, [] { return 0; }, [&](std::size_t i, int) { body(i); }, after);
}

}  // namespace clunk
