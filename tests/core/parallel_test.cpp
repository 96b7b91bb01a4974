// ThreadPool: every chunk runs exactly once per run, whatever the thread count, whether the
// workers are still spinning from the previous run or asleep; exceptions reach the caller.
#include <armxfer/core/parallel.hpp>

#include <catch2/catch.hpp>

#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

using armxfer::ThreadPool;

TEST_CASE("ThreadPool runs every chunk once per run, back to back and after the workers slept", "[core][parallel]") {
  for (int threads : {1, 2, 4}) {
    ThreadPool pool(threads);
    CHECK(pool.threads() == threads);
    std::vector<int> hits(37, 0);
    for (int run = 0; run < 2000; ++run) {
      // Runs in quick succession (workers still spinning), and some after a pause longer than
      // the spin window (workers asleep on the futex).
      if (run % 500 == 499) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      pool.run(37, [&](int c) { ++hits[std::size_t(c)]; });
    }
    for (int h : hits) CHECK(h == 2000);
  }
}

TEST_CASE("ThreadPool rethrows a chunk's exception and stays usable", "[core][parallel]") {
  ThreadPool pool(2);
  CHECK_THROWS_AS(pool.run(8, [](int c) {
    if (c == 5) throw std::runtime_error("chunk 5");
  }), std::runtime_error);
  int sum = 0;
  std::vector<int> out(8, 0);
  pool.run(8, [&](int c) { out[std::size_t(c)] = c; });
  for (int v : out) sum += v;
  CHECK(sum == 28);
}
