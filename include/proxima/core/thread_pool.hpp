// proxima/core/thread_pool.hpp: the parallel loop of proxima (the sampler, the KL reference, the EM
// restarts and the scan over K all run on it), deterministic when its items are independent.
//
// parallel_for(n, threads, f) calls f(i, t) once for each item i in [0, n), on min(threads, n)
// threads: the calling thread (t = 0) and std::threads t = 1, 2, ...; t names the thread, for
// per-thread workspaces. Items are handed out in increasing order as threads become free. When f writes
// only to outputs owned by item i (or by thread t), the results do not depend on the number of threads
// or on the schedule.
//
// parallel_for_while(n, threads, f): the same, but f returns bool. Once a call returns false, no further
// item is started; the items already started finish. Every item below the one that returned false has
// started, so a caller that stops once items 0..i hold what it needs has them all.
//
// Exceptions: the first one by item index is rethrown on the calling thread once every thread has
// stopped; no item is started after an item throws.
#pragma once

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "proxima/core/fwd.hpp"

namespace proxima {

/// The number of threads a `threads` option means: itself when > 0; 0 (or less) means as many as the
/// hardware has, at least 1.
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? int(hw) : 1;
}

/// f(i, t) -> bool for each i in [0, n) until a call returns false (header comment).
template <class F>
void parallel_for_while(Index n, int threads, F&& f) {
  if (n <= 0) return;
  threads = resolve_threads(threads);
  if (Index(threads) > n) threads = int(n);
  std::atomic<Index> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::exception_ptr first_error;
  Index first_error_item = n;
  auto worker = [&](int t) {
    while (!stop.load(std::memory_order_relaxed)) {
      const Index i = next.fetch_add(1);
      if (i >= n) return;
      try {
        if (!f(i, t)) stop.store(true);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (i < first_error_item) {
          first_error_item = i;
          first_error = std::current_exception();
        }
        stop.store(true);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(std::size_t(threads - 1));
  try {
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  } catch (...) {  // the system could not start a thread: stop the ones started, report it
    stop.store(true);
    for (auto& th : pool) th.join();
    throw;
  }
  worker(0);
  for (auto& th : pool) th.join();
  if (first_error) std::rethrow_exception(first_error);
}

/// f(i, t) for each i in [0, n) (header comment).
template <class F>
void parallel_for(Index n, int threads, F&& f) {
  parallel_for_while(n, threads, [&f](Index i, int t) {
    f(i, t);
    return true;
  });
}

}  // namespace proxima
