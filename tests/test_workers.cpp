// parallel_for (clunk/util/workers.hpp), the one pool of the map, the studies and the sweeps: every index
// once, results by index whatever the thread count, the serial callback under one lock, and the first
// failure rethrown with no further indices taken.
#include <doctest/doctest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "clunk/util/workers.hpp"

using clunk::parallel_for;

TEST_CASE("parallel_for: every index once, the serial callback once per index, any thread count") {
  for (const int threads : {1, 2, 3, 8}) {
    const std::size_t n = 1000;
    std::vector<int> calls(n, 0), afters(n, 0);
    std::size_t serial = 0;  // touched only in after(), which runs under the lock
    parallel_for(
        n, threads, [](std::size_t i) { (void)i; }, [](std::size_t) {});
    parallel_for(
        n, threads, [&](std::size_t i) { ++calls[i]; },
        [&](std::size_t i) {
          ++afters[i];
          ++serial;
        });
    CAPTURE(threads);
    CHECK(serial == n);
    for (std::size_t i = 0; i < n; ++i) {
      CHECK(calls[i] == 1);
      CHECK(afters[i] == 1);
    }
  }
}

TEST_CASE("parallel_for: each thread makes its own state once") {
  std::atomic<int> made{0};
  std::vector<int> seen(64, -1);
  parallel_for(
      seen.size(), 2, [&] { return ++made; }, [&](std::size_t i, int& state) { seen[i] = state; }, [](std::size_t) {});
  CHECK(made.load() >= 1);
  CHECK(made.load() <= 2);
  for (const int s : seen) CHECK((s >= 1 && s <= made.load()));
}

TEST_CASE("parallel_for: the first failure is rethrown and no index is taken after it") {
  for (const int threads : {1, 2}) {
    std::atomic<std::size_t> bodies{0};
    std::size_t afters = 0;
    CHECK_THROWS_WITH_AS(parallel_for(
                             100000, threads,
                             [&](std::size_t i) {
                               ++bodies;
                               if (i == 10) throw std::runtime_error("case 10 failed");
                             },
                             [&](std::size_t) { ++afters; }),
                         "case 10 failed", std::runtime_error);
    // One thread: indices 0..10 ran, 0..9 completed. Two: the other thread stops at its next index once the
    // failure is recorded (how many it completes before that depends on the scheduler, never all of them).
    if (threads == 1) {
      CHECK(bodies.load() == 11);
      CHECK(afters == 10);
    } else {
      CHECK(bodies.load() < 100000);
    }
  }
  // A failing serial callback (a journal that cannot be written) stops the run the same way.
  std::size_t afters = 0;
  CHECK_THROWS_AS(parallel_for(
                      100000, 2, [](std::size_t) {},
                      [&](std::size_t) {
                        if (++afters == 5) throw std::runtime_error("journal");
                      }),
                  std::runtime_error);
  CHECK(afters == 5);
  // Nothing to do: no call.
  int calls = 0;
  parallel_for(
      0, 4, [&](std::size_t) { ++calls; }, [&](std::size_t) { ++calls; });
  CHECK(calls == 0);
}
