// The parallel loop: every item once, on the thread ids it promises; results that depend on the item
// only are the same on 1, 2 and 3 threads; the early stop; the first exception by item index.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "proxima/core/random.hpp"
#include "proxima/core/thread_pool.hpp"

namespace proxima {
namespace {

TEST(ThreadPool, ResolveThreads) {
  EXPECT_EQ(resolve_threads(3), 3);
  EXPECT_GE(resolve_threads(0), 1);
  EXPECT_EQ(resolve_threads(-1), resolve_threads(0));
}

TEST(ThreadPool, EveryItemOnceOnAThreadOfTheLoop) {
  for (int threads : {0, 1, 2, 3, 8}) {
    const Index n = 1000;
    std::vector<int> calls(std::size_t(n), 0), thread_of(std::size_t(n), -1);
    parallel_for(n, threads, [&](Index i, int t) {
      ++calls[std::size_t(i)];
      thread_of[std::size_t(i)] = t;
    });
    const int used = std::min(resolve_threads(threads), int(n));
    for (Index i = 0; i < n; ++i) {
      EXPECT_EQ(calls[std::size_t(i)], 1) << "item " << i << ", " << threads << " threads";
      EXPECT_GE(thread_of[std::size_t(i)], 0);
      EXPECT_LT(thread_of[std::size_t(i)], used);
    }
  }
  int calls = 0;
  parallel_for(0, 2, [&](Index, int) { ++calls; });
  parallel_for(-3, 2, [&](Index, int) { ++calls; });
  EXPECT_EQ(calls, 0);
  parallel_for(2, 5, [&](Index, int t) { EXPECT_LT(t, 2); });  // no more threads than items
}

TEST(ThreadPool, SameResultsWhateverTheThreads) {
  // Each item draws from its own stream and writes its own output, with per-thread scratch.
  auto run = [](int threads) {
    const Index n = 517;
    std::vector<double> out(static_cast<std::size_t>(n));
    std::vector<std::vector<double>> scratch(std::size_t(resolve_threads(threads)));
    parallel_for(n, threads, [&](Index i, int t) {
      Rng rng(11, std::uint64_t(i));
      auto& s = scratch[std::size_t(t)];
      s.assign(std::size_t(1 + i % 13), 0.0);
      for (double& x : s) x = rng.normal();
      double sum = 0;
      for (double x : s) sum += x * x;
      out[std::size_t(i)] = sum;
    });
    return out;
  };
  const auto one = run(1);
  EXPECT_EQ(run(2), one);
  EXPECT_EQ(run(3), one);
}

TEST(ThreadPool, WhileStopsStartingItemsOnceACallReturnsFalse) {
  for (int threads : {1, 2, 3}) {
    const Index n = 100000, stop_at = 300;
    std::vector<std::atomic<int>> done(static_cast<std::size_t>(n));
    for (auto& d : done) d = 0;
    parallel_for_while(n, threads, [&](Index i, int) {
      done[std::size_t(i)] = 1;
      return i != stop_at;
    });
    for (Index i = 0; i <= stop_at; ++i) EXPECT_EQ(done[std::size_t(i)].load(), 1) << i;
    Index started = 0;
    for (const auto& d : done) started += d.load();
    // Only the items already handed out when item stop_at returned (at most one per other thread).
    EXPECT_LE(started, stop_at + 1 + Index(threads - 1)) << threads << " threads";
  }
}

TEST(ThreadPool, RethrowsTheFirstExceptionByItemIndex) {
  for (int threads : {1, 2, 3}) {
    std::atomic<int> calls{0};
    try {
      parallel_for(1000, threads, [&](Index i, int) {
        ++calls;
        if (i == 7 || i == 8 || i == 9) throw std::runtime_error("item " + std::to_string(i));
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 7") << threads << " threads";
    }
    EXPECT_LT(calls.load(), 1000);  // no item started after the throw but those already handed out
  }
}

}  // namespace
}  // namespace proxima
