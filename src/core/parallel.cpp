#include "curvemesh/core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <thread>

namespace curvemesh {

int resolve_threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

void parallel_for(long long n, int threads, const std::function<void(long long begin, long long end)>& body,
                  long long grain) {
  if (n <= 0) return;
  grain = std::max(1LL, grain);
  const long long chunks = chunk_count(n, grain);
  const int used = static_cast<int>(std::min<long long>(resolve_threads(threads), chunks));
  if (used <= 1) {
    for (long long c = 0; c < chunks; ++c) body(c * grain, std::min(n, (c + 1) * grain));
    return;
  }
  // simple_partitioner with grain 1 over chunk indices: every chunk is exactly [c*grain, ...),
  // which TBB's auto partitioner would otherwise merge or split depending on the load.
  auto loop = [&] {
    tbb::parallel_for(
        tbb::blocked_range<long long>(0, chunks, 1),
        [&](const tbb::blocked_range<long long>& r) {
          for (long long c = r.begin(); c < r.end(); ++c) body(c * grain, std::min(n, (c + 1) * grain));
        },
        tbb::simple_partitioner());
  };
  // The calling arena (TBB's default one: all cores) when it has the requested size: starting an
  // arena costs ~30 us, which a CG solve would pay on every matrix-vector product.
  if (tbb::this_task_arena::max_concurrency() == used) {
    loop();
  } else if (used <= tbb::info::default_concurrency()) {
    tbb::task_arena arena(used);
    arena.execute(loop);
  } else {  // more threads than cores (e.g. a determinism test on a 1-core machine): TBB's pool
            // has cores - 1 workers unless allowed more
    tbb::global_control allow(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(used));
    tbb::task_arena arena(used);
    arena.execute(loop);
  }
}

}  // namespace curvemesh
