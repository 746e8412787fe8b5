// Deterministic static-chunk parallel loop for the curving module (private header).
// Each index is processed by exactly one thread, so results never depend on the thread count
// as long as `body(i)` writes only outputs owned by i.
#pragma once

#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace curvemesh {
namespace detail {

inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Calls body(begin, end) on contiguous chunks of [0, n) using `threads` threads.
template <class Body>
void parallel_chunks(long long n, int threads, const Body& body) {
  threads = std::max(1, std::min<int>(resolve_threads(threads), static_cast<int>((n + 511) / 512)));
  if (threads <= 1) {
    if (n > 0) body(0LL, n);
    return;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(threads);
  for (int k = 0; k < threads; ++k) {
    const long long b = n * k / threads, e = n * (k + 1) / threads;
    pool.emplace_back([&, k, b, e] {
      try {
        body(b, e);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    });
  }
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace detail
}  // namespace curvemesh
