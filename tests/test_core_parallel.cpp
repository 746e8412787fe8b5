// core/parallel.h: every index is handled exactly once, chunks are fixed by n and the grain (not
// by the thread count), a reduction gives the same bits for 1, 2 and 3 threads, the arena really
// runs more than one thread when asked, and an exception in a chunk reaches the caller.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <mutex>
#include <numeric>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "curvemesh/core/parallel.h"

namespace curvemesh {
namespace {

TEST(Parallel, ResolveThreads) {
  EXPECT_EQ(resolve_threads(3), 3);
  EXPECT_EQ(resolve_threads(1), 1);
  EXPECT_EQ(resolve_threads(0), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

TEST(Parallel, EveryIndexOnceOverManyRuns) {
  for (int threads : {1, 2, 3, 0})
    for (long long n : {0LL, 1LL, 255LL, 256LL, 257LL, 5000LL, 100000LL}) {
      std::vector<int> count(n, 0);
      constexpr int kRuns = 50;
      for (int run = 0; run < kRuns; ++run)
        parallel_for(n, threads, [&](long long lo, long long hi) {
          for (long long i = lo; i < hi; ++i) ++count[i];
        });
      for (long long i = 0; i < n; ++i) ASSERT_EQ(count[i], kRuns) << "threads " << threads << " n " << n << " i " << i;
    }
}

std::vector<std::pair<long long, long long>> chunks_of(long long n, int threads, long long grain) {
  std::vector<std::pair<long long, long long>> chunks;
  std::mutex mutex;
  parallel_for(n, threads, [&](long long lo, long long hi) {
    std::lock_guard<std::mutex> lock(mutex);
    chunks.emplace_back(lo, hi);
  }, grain);
  std::sort(chunks.begin(), chunks.end());
  return chunks;
}

TEST(Parallel, ChunksDependOnNAndGrainOnly) {
  const auto one = chunks_of(10001, 1, 100);
  ASSERT_EQ(one.size(), 101u);
  EXPECT_EQ(one.front(), std::make_pair(0LL, 100LL));
  EXPECT_EQ(one.back(), std::make_pair(10000LL, 10001LL));
  EXPECT_EQ(chunks_of(10001, 2, 100), one);
  EXPECT_EQ(chunks_of(10001, 3, 100), one);
  EXPECT_EQ(static_cast<long long>(one.size()), chunk_count(10001, 100));
}

TEST(Parallel, ReductionIsTheSameForAnyThreadCount) {
  // Terms of very different magnitudes: a sum in another order gives other bits.
  const long long n = 200000;
  std::vector<double> x(n);
  for (long long i = 0; i < n; ++i) x[i] = std::sin(0.37 * i) * std::pow(10.0, static_cast<double>(i % 17) - 8);
  auto sum = [&](int threads) {
    return parallel_reduce(
        n, threads, 0.0,
        [&](long long lo, long long hi) {
          double s = 0;
          for (long long i = lo; i < hi; ++i) s += x[i];
          return s;
        },
        std::plus<double>(), 1000);
  };
  const double one = sum(1);
  for (int threads : {2, 3, 0}) {
    const double other = sum(threads);
    EXPECT_EQ(std::memcmp(&one, &other, sizeof one), 0) << threads << " threads: " << other << " vs " << one;
  }
}

TEST(Parallel, RunsOnSeveralThreadsWhenAsked) {
  // k chunks that each wait for all k to start: this finishes only if k threads run them at the
  // same time, also with more threads than cores (a determinism test on a 1-core runner).
  for (int k : {2, 3}) {
    std::atomic<int> started{0};
    std::set<std::thread::id> ids;
    std::mutex mutex;
    parallel_for(k, k, [&](long long, long long) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        ids.insert(std::this_thread::get_id());
      }
      ++started;
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
      while (started < k && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    }, 1);
    EXPECT_EQ(started, k);
    EXPECT_EQ(ids.size(), static_cast<size_t>(k));
  }
}

TEST(Parallel, OneThreadRunsOnTheCaller) {
  std::set<std::thread::id> ids;
  parallel_for(5000, 1, [&](long long, long long) { ids.insert(std::this_thread::get_id()); }, 10);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(*ids.begin(), std::this_thread::get_id());
}

TEST(Parallel, ExceptionReachesTheCaller) {
  for (int threads : {1, 2}) {
    EXPECT_THROW(parallel_for(4096, threads,
                              [&](long long lo, long long) {
                                if (lo >= 2048) throw std::runtime_error("second half");
                              }),
                 std::runtime_error);
    std::vector<int> seen(4096, 0);
    parallel_for(4096, threads, [&](long long lo, long long hi) {
      for (long long i = lo; i < hi; ++i) seen[i] = 1;
    });
    EXPECT_EQ(std::accumulate(seen.begin(), seen.end(), 0), 4096);
  }
}

}  // namespace
}  // namespace curvemesh
