// Deterministic static-chunk parallel loop for the curving module (private header).
// Each index is processed by exactly one thread, so results never depend on the thread count
// as long as `body(i)` writes only outputs owned by i.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace curvemesh {
namespace detail {

inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// How many threads a loop over n indices uses: at most `threads`, at least 512 indices each.
inline int chunk_count(long long n, int threads) {
  return std::max(1, std::min<int>(threads, static_cast<int>((n + 511) / 512)));
}

/// Calls body(begin, end) on contiguous chunks of [0, n) using `threads` threads.
template <class Body>
void parallel_chunks(long long n, int threads, const Body& body) {
  threads = chunk_count(n, resolve_threads(threads));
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

/// Worker threads kept for the life of one object (e.g. one CG solve, which runs a parallel loop
/// per iteration: starting two threads costs ~100 us here, waking kept ones ~25 us). run() cuts
/// [0, n) into the same contiguous chunks as parallel_chunks, so a body whose outputs are owned by
/// their index gives the same result.
class ChunkPool {
 public:
  explicit ChunkPool(int threads) : threads_(resolve_threads(threads)) {
    for (int k = 1; k < threads_; ++k) workers_.emplace_back([this, k] { work(k); });
  }
  ~ChunkPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }
  ChunkPool(const ChunkPool&) = delete;
  ChunkPool& operator=(const ChunkPool&) = delete;

  template <class Body>
  void run(long long n, const Body& body) {
    const int used = chunk_count(n, threads_);
    if (used <= 1) {
      if (n > 0) body(0LL, n);
      return;
    }
    std::vector<std::exception_ptr> errors(used);
    auto chunk = [&](int k) {
      try {
        body(n * k / used, n * (k + 1) / used);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    };
    {
      std::lock_guard<std::mutex> lock(mutex_);
      task_ = chunk;
      used_ = used;
      pending_ = used - 1;
      ++generation_;
    }
    wake_.notify_all();
    chunk(0);
    {
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [&] { return pending_ == 0; });
      task_ = nullptr;
    }
    for (auto& e : errors)
      if (e) std::rethrow_exception(e);
  }

 private:
  void work(int k) {
    long long seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (k >= used_) continue;
      const std::function<void(int)> task = task_;
      lock.unlock();
      task(k);
      lock.lock();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::function<void(int)> task_;
  long long generation_ = 0;
  int used_ = 0, pending_ = 0;
  bool stop_ = false;
};

}  // namespace detail
}  // namespace curvemesh
