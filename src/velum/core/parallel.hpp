#pragma once
// The one parallel loop of the stages that run their own threads (field,
// distance queries, supports): contiguous blocks on plain std::threads, each
// index handled by exactly one call, so results do not depend on the thread
// count when the body writes only to its own indices. An exception thrown by
// the body reaches the caller (the first block's in index order) once every
// thread has stopped. (The physics solvers use TBB's parallel_for directly.)
#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace velum {

/// Runs body(begin, end) over [0, n) in contiguous blocks on up to `threads`
/// threads (0 = all hardware threads), each with at least min_per_thread
/// indices (fewer indices run on the calling thread alone).
template <class Body>
void parallel_for_blocks(int n, int threads, const Body& body, int min_per_thread = 1) {
  if (n <= 0) return;
  int t = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  t = std::clamp(t, 1, std::max(1, n / std::max(1, min_per_thread)));
  if (t == 1) {
    body(0, n);
    return;
  }
  std::vector<std::exception_ptr> errors(t);
  auto run = [&](int k) {
    const int begin = static_cast<int>(static_cast<long long>(n) * k / t);
    const int end = static_cast<int>(static_cast<long long>(n) * (k + 1) / t);
    try {
      if (begin < end) body(begin, end);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < t; ++k) pool.emplace_back(run, k);
  run(0);
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

/// Runs body(i) for every i in [0, n), as parallel_for_blocks.
template <class Body>
void parallel_for(int n, int threads, const Body& body, int min_per_thread = 1) {
  parallel_for_blocks(
      n, threads,
      [&body](int begin, int end) {
        for (int i = begin; i < end; ++i) body(i);
      },
      min_per_thread);
}

}  // namespace velum
