#pragma once
// Internal: the evaluations' trials on a pool of std::thread. Each trial writes only its own
// slot and the caller reduces the slots in trial order, so a result does not depend on the
// thread count or on the scheduling.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace flyloc::eval::detail {

/// `threads` as the options give it: 0 is every core (at least 1).
inline int thread_count(int threads) {
  if (threads > 0) return threads;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 0 ? static_cast<int>(cores) : 1;
}

/// Calls task(i) once for every i in [0, n) on min(thread_count(threads), n) threads, the
/// caller's among them, and done() after each task that returned, under one mutex (a progress
/// callback then sees one caller at a time, in completion order). The first exception, by task
/// index, stops handing out tasks and is rethrown here once every thread has joined.
inline void parallel_for(int n, int threads, const std::function<void(int)>& task,
                         const std::function<void()>& done) {
  if (n <= 0) return;
  const int workers = std::min(thread_count(threads), n);
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;  // guards done() and the error
  std::exception_ptr error;
  int error_index = n;
  const auto work = [&] {
    while (!stop.load(std::memory_order_relaxed)) {
      const int i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= n) return;
      try {
        task(i);
        const std::lock_guard<std::mutex> lock(mutex);
        if (done) done();
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(workers - 1));
  for (int w = 1; w < workers; ++w) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // no more threads to be had: the ones started (and this one) do the rest
    }
  }
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace flyloc::eval::detail
