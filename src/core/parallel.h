// Private: a chunked std::thread loop. Each index is handled by exactly one call, so results written
// per index do not depend on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace curvemesh::detail {

inline int resolve_threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Calls f(begin, end, worker) over [0, n) in chunks; worker in [0, threads).
template <class F>
void parallel_for(long n, int threads, F&& f) {
  threads = static_cast<int>(std::max<long>(1, std::min<long>(resolve_threads(threads), n / 64)));
  if (threads == 1) {
    if (n > 0) f(0L, n, 0);
    return;
  }
  const long chunk = std::max<long>(64, n / (threads * 16));
  std::atomic<long> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  std::vector<std::thread> pool;
  for (int w = 0; w < threads; ++w)
    pool.emplace_back([&, w] {
      try {
        for (long b = next.fetch_add(chunk); b < n; b = next.fetch_add(chunk)) f(b, std::min(n, b + chunk), w);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    });
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace curvemesh::detail
