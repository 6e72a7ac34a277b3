// proxima/density/parallel.hpp: a minimal deterministic parallel loop over independent work items.
//
// parallel_for(n, threads, f) calls f(i, t) once for each i in [0, n) on min(threads, n) std::threads
// (t in [0, threads) names the thread, for per-thread workspaces). Items are taken in increasing order
// as threads become free. f must write only to outputs owned by item i (or by thread t), so that the
// results do not depend on the number of threads or on the schedule. The first exception (by item
// index) is rethrown on the calling thread once every thread has stopped.
#pragma once

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "proxima/core/fwd.hpp"

namespace proxima {
namespace detail {

/// 0 means "as many as the hardware has" (at least 1).
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? int(hw) : 1;
}

template <class F>
void parallel_for(Index n, int threads, F&& f) {
  if (n <= 0) return;
  threads = resolve_threads(threads);
  if (Index(threads) > n) threads = int(n);
  if (threads == 1) {
    for (Index i = 0; i < n; ++i) f(i, 0);
    return;
  }
  std::atomic<Index> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::exception_ptr first_error;
  Index first_error_item = n;
  auto worker = [&](int t) {
    for (;;) {
      if (failed.load(std::memory_order_relaxed)) return;
      const Index i = next.fetch_add(1);
      if (i >= n) return;
      try {
        f(i, t);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (i < first_error_item) {
          first_error_item = i;
          first_error = std::current_exception();
        }
        failed.store(true);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(std::size_t(threads - 1));
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& th : pool) th.join();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace detail
}  // namespace proxima
