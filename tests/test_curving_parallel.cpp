// detail::ChunkPool (curving/parallel.h): the kept worker threads of a CG solve. Every index is
// processed exactly once per run, over many runs on one pool, for any thread count; an exception
// in a chunk reaches the caller and the pool stays usable.
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "curving/parallel.h"

namespace curvemesh {
namespace {

TEST(ChunkPool, EveryIndexOnceOverManyRuns) {
  for (int threads : {1, 2, 4}) {
    detail::ChunkPool pool(threads);
    for (long long n : {0LL, 1LL, 511LL, 512LL, 513LL, 5000LL, 100000LL}) {
      std::vector<int> count(n, 0);
      constexpr int kRuns = 200;
      for (int run = 0; run < kRuns; ++run)
        pool.run(n, [&](long long lo, long long hi) {
          for (long long i = lo; i < hi; ++i) ++count[i];
        });
      for (long long i = 0; i < n; ++i) ASSERT_EQ(count[i], kRuns) << "threads " << threads << " n " << n << " i " << i;
    }
  }
}

TEST(ChunkPool, SameChunksAsParallelChunks) {
  const long long n = 10000;
  std::vector<long long> pool_starts, loop_starts;
  std::mutex mutex;
  detail::ChunkPool pool(2);
  pool.run(n, [&](long long lo, long long) {
    std::lock_guard<std::mutex> lock(mutex);
    pool_starts.push_back(lo);
  });
  detail::parallel_chunks(n, 2, [&](long long lo, long long) {
    std::lock_guard<std::mutex> lock(mutex);
    loop_starts.push_back(lo);
  });
  std::sort(pool_starts.begin(), pool_starts.end());
  std::sort(loop_starts.begin(), loop_starts.end());
  EXPECT_EQ(pool_starts, loop_starts);
  EXPECT_EQ(pool_starts.size(), 2u);
}

TEST(ChunkPool, ExceptionReachesTheCallerAndThePoolStaysUsable) {
  detail::ChunkPool pool(2);
  const long long n = 4096;
  EXPECT_THROW(pool.run(n,
                        [&](long long lo, long long) {
                          if (lo > 0) throw std::runtime_error("second chunk");
                        }),
               std::runtime_error);
  std::vector<int> seen(n, 0);
  pool.run(n, [&](long long lo, long long hi) {
    for (long long i = lo; i < hi; ++i) seen[i] = 1;
  });
  EXPECT_EQ(std::accumulate(seen.begin(), seen.end(), 0), n);
}

}  // namespace
}  // namespace curvemesh
