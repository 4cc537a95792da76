// SPDX-License-Identifier: BSD-3-Clause
// The extractor's thread pool (cpp/src/thread_pool.hpp): every index once, every thread once.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "thread_pool.hpp"

using layerscan::ThreadPool;

TEST(ThreadPool, ParallelForRunsEveryIndexOnce) {
  ThreadPool pool(3);
  std::vector<std::atomic<int>> hits(100);
  for (int round = 0; round < 20; ++round)
    pool.parallel_for(100, [&](int i) { ++hits[static_cast<std::size_t>(i)]; });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 20);
}

TEST(ThreadPool, OnEachThreadRunsOnceOnEveryThread) {
  for (int threads : {1, 2, 4}) {
    ThreadPool pool(threads);
    for (int round = 0; round < 50; ++round) {
      std::mutex m;
      std::multiset<std::thread::id> seen;
      pool.on_each_thread([&](int) {
        std::lock_guard<std::mutex> lock(m);
        seen.insert(std::this_thread::get_id());
      });
      ASSERT_EQ(static_cast<int>(seen.size()), pool.size()) << threads << " threads";
      for (const auto& id : seen) EXPECT_EQ(seen.count(id), 1u);  // distinct threads
      EXPECT_EQ(seen.count(std::this_thread::get_id()), 1u);      // the caller's among them
      pool.parallel_for(7, [](int) {});  // the two kinds of call interleave
    }
  }
}

TEST(ThreadPool, ManyShortCallsOfBothKindsInterleave) {
  // More threads than cores, and calls far shorter than a time slice: a worker often wakes for
  // a call that the others have finished already and must take nothing from the next one (it
  // once ran the next on_each_thread's task as parallel_for indices, too often, and the caller
  // waited for ever). ctest's timeout turns such a hang into a failure.
  ThreadPool pool(2 * static_cast<int>(std::max(2u, std::thread::hardware_concurrency())));
  std::vector<std::atomic<int>> hits(3);
  for (int round = 0; round < 4000; ++round) {
    std::atomic<int> runs{0};
    pool.on_each_thread([&](int) { ++runs; });
    ASSERT_EQ(runs.load(), pool.size()) << "round " << round;
    pool.parallel_for(3, [&](int i) { ++hits[static_cast<std::size_t>(i)]; });
  }
  for (const auto& h : hits) EXPECT_EQ(h.load(), 4000);
}

TEST(ThreadPool, ExceptionsReachTheCaller) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.on_each_thread([](int) { throw std::runtime_error("x"); }), std::runtime_error);
  EXPECT_THROW(pool.parallel_for(10,
                                 [](int i) {
                                   if (i == 3) throw std::runtime_error("y");
                                 }),
               std::runtime_error);
  int n = 0;
  pool.parallel_for(1, [&](int) { ++n; });  // still usable
  EXPECT_EQ(n, 1);
}
