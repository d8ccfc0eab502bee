// The worker pool runs every task index exactly once, call after call, from several callers.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "felis/thread_pool.hpp"

namespace felis {
namespace {

TEST(ThreadPool, EveryIndexRunsExactlyOnceAcrossManyCalls) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.size(), 3);
  std::vector<std::atomic<int>> hits(97);
  for (int call = 0; call < 2000; ++call) {
    const int count = 1 + call % 97;
    pool.parallel_for(count, [&](int i) { hits[i].fetch_add(1); });
    for (int i = 0; i < 97; ++i) {
      ASSERT_EQ(hits[i].exchange(0), i < count ? 1 : 0) << "call " << call << " index " << i;
    }
  }
}

TEST(ThreadPool, ConcurrentCallersAreServedOneAfterAnother) {
  ThreadPool pool(2);
  std::atomic<long> sum{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 3; ++c) {
    callers.emplace_back([&] {
      for (int k = 0; k < 300; ++k) pool.parallel_for(10, [&](int i) { sum.fetch_add(i); });
    });
  }
  for (auto& t : callers) t.join();
  EXPECT_EQ(sum.load(), 3L * 300 * 45);
}

TEST(ThreadPool, ZeroAndSingleThreadPools) {
  ThreadPool single(1);
  int runs = 0;
  single.parallel_for(5, [&](int) { ++runs; });
  single.parallel_for(0, [&](int) { ++runs; });
  EXPECT_EQ(runs, 5);
  ThreadPool all(0);
  EXPECT_EQ(all.size(), resolve_threads(0));
}

}  // namespace
}  // namespace felis
