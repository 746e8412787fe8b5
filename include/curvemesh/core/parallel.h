// The one way to run threads: loops over [0, n) in contiguous chunks on a oneTBB task arena.
// Chunks depend on n and the grain only, never on the thread count, so a body that writes only
// outputs owned by its indices (or a parallel_reduce, combined in chunk order) gives the same
// result for any `threads`.
#pragma once

#include <functional>
#include <vector>

namespace curvemesh {

/// threads > 0: that many; 0: all cores (hardware concurrency).
int resolve_threads(int requested);

/// Calls body(begin, end) over contiguous chunks of [0, n) of `grain` indices (the last one
/// shorter) on at most `threads` threads (a tbb::task_arena of that size; threads = 0: all
/// cores). Runs on the calling thread alone when threads resolves to 1 or n <= grain.
/// Exceptions thrown by body propagate to the caller.
void parallel_for(long long n, int threads, const std::function<void(long long begin, long long end)>& body,
                  long long grain = 256);

/// Number of chunks parallel_for(n, threads, body, grain) calls body on.
inline long long chunk_count(long long n, long long grain) { return n <= 0 ? 0 : (n + grain - 1) / grain; }

/// Deterministic reduction: partial = chunk(begin, end) per chunk of parallel_for, then
/// combine(combine(init, partial_0), partial_1)... in chunk order (whatever the thread count).
template <class T, class Chunk, class Combine>
T parallel_reduce(long long n, int threads, T init, const Chunk& chunk, const Combine& combine,
                  long long grain = 256) {
  std::vector<T> partial(static_cast<size_t>(chunk_count(n, grain)), init);
  parallel_for(
      n, threads, [&](long long begin, long long end) { partial[static_cast<size_t>(begin / grain)] = chunk(begin, end); },
      grain);
  T result = init;
  for (const T& p : partial) result = combine(result, p);
  return result;
}

}  // namespace curvemesh
