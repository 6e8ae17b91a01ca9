// core/parallel.hpp: every index exactly once whatever the thread count, and
// a worker's exception reaches the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "velum/core/parallel.hpp"

using namespace velum;

TEST(Parallel, EveryIndexExactlyOnce) {
  for (int n : {0, 1, 7, 1000, 10007})
    for (int threads : {0, 1, 2, 3, 8})
      for (int min_per_thread : {1, 64, 2048}) {
        std::vector<std::atomic<int>> hits(n);
        parallel_for(n, threads, [&](int i) { hits[i].fetch_add(1); }, min_per_thread);
        for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << n << " " << threads << " " << i;
        std::atomic<int> covered{0}, blocks{0};
        parallel_for_blocks(n, threads, [&](int b, int e) {
          EXPECT_LT(b, e);
          covered += e - b;
          ++blocks;
        }, min_per_thread);
        EXPECT_EQ(covered.load(), n);
        EXPECT_LE(blocks.load(), std::max(1, n / min_per_thread));
      }
}

TEST(Parallel, WorkerExceptionReachesTheCaller) {
  // The throw happens on a worker thread (the last block), not the caller's.
  auto body = [](int i) {
    if (i == 9999) throw std::runtime_error("index 9999");
  };
  try {
    parallel_for(10000, 4, body);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "index 9999");
  }
  EXPECT_THROW(parallel_for(10, 1, [](int) { throw std::logic_error("serial"); }), std::logic_error);
}

TEST(Parallel, NestedLoopsAndAnInnerException) {
  // An inner loop runs in the outer one's arena; every (i, j) exactly once.
  const int n = 64, m = 300;
  std::vector<std::atomic<int>> hits(n * m);
  parallel_for(n, 2, [&](int i) { parallel_for(m, 0, [&](int j) { hits[i * m + j].fetch_add(1); }, 16); });
  for (int k = 0; k < n * m; ++k) ASSERT_EQ(hits[k].load(), 1) << k;
  EXPECT_THROW(parallel_for(n, 2,
                            [&](int i) {
                              parallel_for_blocks(m, 0, [&](int b, int) {
                                if (i == 17 && b == 0) throw std::out_of_range("inner");
                              });
                            }),
               std::out_of_range);
}
