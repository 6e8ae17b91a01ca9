#pragma once
// The one parallel loop of the code base, on TBB. An index is handled by
// exactly one call of the body, so results do not depend on the thread count
// when the body writes only to its own indices. An exception thrown by the
// body reaches the caller (TBB cancels the other tasks and rethrows it).
// Loops nest: an inner loop runs in the arena of the outer one.
#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

namespace velum {

namespace detail {

/// Runs f in an arena of `threads` threads, or in the current one for 0.
template <class F>
void in_arena(int threads, const F& f) {
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(f);
  } else {
    f();
  }
}

}  // namespace detail

/// The threads a loop given `threads` may use: threads, or for 0 the
/// current arena's.
inline int thread_count(int threads) { return threads > 0 ? threads : tbb::this_task_arena::max_concurrency(); }

/// Runs body(begin, end) over [0, n) in contiguous blocks, one per thread:
/// up to `threads` of them (0 = the current arena's threads), each with at
/// least min_per_thread indices (fewer indices run on the calling thread
/// alone). For bodies that set up scratch space once per block.
template <class Body>
void parallel_for_blocks(int n, int threads, const Body& body, int min_per_thread = 1) {
  if (n <= 0) return;
  int t = thread_count(threads);
  t = std::clamp(t, 1, std::max(1, n / std::max(1, min_per_thread)));
  if (t == 1) {
    body(0, n);
    return;
  }
  detail::in_arena(threads > 0 ? t : 0, [&] {
    tbb::parallel_for(
        0, t,
        [&](int k) {
          const int begin = static_cast<int>(static_cast<long long>(n) * k / t);
          const int end = static_cast<int>(static_cast<long long>(n) * (k + 1) / t);
          if (begin < end) body(begin, end);
        },
        tbb::simple_partitioner());
  });
}

/// Runs body(i) for every i in [0, n) on up to `threads` threads (0 = the
/// current arena's), balanced dynamically (for work of uneven size per
/// index), in chunks of about `grain` indices; n <= grain or threads = 1
/// runs on the calling thread alone.
template <class Body>
void parallel_for(int n, int threads, const Body& body, int grain = 1) {
  if (n <= 0) return;
  grain = std::max(1, grain);
  if (threads == 1 || n <= grain) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  detail::in_arena(threads, [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, n, grain), [&](const tbb::blocked_range<int>& r) {
      for (int i = r.begin(); i < r.end(); ++i) body(i);
    });
  });
}

}  // namespace velum
